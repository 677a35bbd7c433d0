//! The whole identification of a nine-zone house, the paper's case: every
//! structure with 5 starts for each of nine zones, two weeks of training data
//! at 15-minute steps, each attempt scored on two further weeks, zones in
//! parallel, the structures of a zone in nesting order with warm starts (as `fsid fit`). Synthetic zones stand in for the emulator's data
//! until `fsid excite` exists. Run: `cargo bench -p identify --bench house`.

#[path = "../tests/common/mod.rs"]
mod common;

use std::time::Instant;

use identify::scales::Scales;
use identify::structures::{self, Options};
use identify::{fit, Settings, ZoneData, ZoneModel};
use identify::{nesting, validation};
use rayon::prelude::*;

const TRUTHS: [&str; 9] = [
    "Ti", "TiTe", "TiTeTh", "TiTh", "TiTm", "TiTmTe", "TiTe", "TiTeTh", "Ti",
];
const TWO_WEEKS: usize = 1344;

fn main() {
    let zones: Vec<_> = TRUTHS
        .iter()
        .enumerate()
        .map(|(i, s)| common::synthetic(s, 2 * TWO_WEEKS, 100 + i as u64).2)
        .collect();
    let settings = Settings::default().starts(5);
    // Independent fits (no warm starts, no nesting guarantee) first, for comparison on the same machine state.
    for nested in [false, true] {
        house(&zones, &settings, nested);
    }
}

fn house(zones: &[ZoneData], settings: &Settings, nested: bool) {
    let (mut times, mut cpu) = (Vec::new(), Vec::new());
    for _ in 0..3 {
        let (clock, used) = (Instant::now(), cpu_seconds());
        let scores: Vec<f64> = zones
            .par_iter()
            .flat_map(|record| {
                let train = record.slice(0..TWO_WEEKS);
                let scales = Scales::from_data(&train);
                let models: Vec<ZoneModel> = structures::all()
                    .into_iter()
                    .map(|s| ZoneModel::new(s, Options::default(), &scales))
                    .collect();
                let estimates: Vec<_> = if nested {
                    nesting::fit_nested(&models, &train, settings)
                } else {
                    models
                        .par_iter()
                        .map(|m| fit(m, &train, settings))
                        .collect()
                };
                models
                    .iter()
                    .zip(estimates)
                    .map(|(model, est)| {
                        let est = est.expect("valid data");
                        let u = record.input_matrix(model.network.inputs()).unwrap();
                        validation::scores(
                            &model.state_space(&est.theta),
                            &model.noise(&est.theta),
                            model.holds(),
                            record.ts,
                            &u,
                            &record.y,
                            0..TWO_WEEKS,
                            TWO_WEEKS..2 * TWO_WEEKS,
                        )
                        .expect("the fitted model filters")
                        .scores
                        .rmse_sim_validation
                    })
                    .collect::<Vec<f64>>()
            })
            .collect();
        assert!(scores.iter().all(|s| s.is_finite()));
        times.push(clock.elapsed().as_secs_f64());
        cpu.push(cpu_seconds() - used);
    }
    times.sort_by(f64::total_cmp);
    cpu.sort_by(f64::total_cmp);
    println!(
        "nine zones x {} structures x {} starts, {TWO_WEEKS} training samples, {}: median {:.2} s wall (of {:?}), {:.2} CPU-s",
        structures::all().len(),
        settings.starts,
        if nested { "in nesting order with warm starts" } else { "independent fits" },
        times[1],
        times,
        cpu[1]
    );
}

#[repr(C)]
struct Rusage {
    utime: [i64; 2],
    stime: [i64; 2],
    rest: [i64; 14],
}

extern "C" {
    fn getrusage(who: i32, usage: *mut Rusage) -> i32;
}

/// User plus system time of this process so far, s: the figure a loaded machine distorts least.
fn cpu_seconds() -> f64 {
    let mut r = Rusage {
        utime: [0; 2],
        stime: [0; 2],
        rest: [0; 14],
    };
    // SAFETY: getrusage(RUSAGE_SELF = 0) fills the struct it is given, which
    // has the layout of Linux's `struct rusage` on 64-bit targets.
    unsafe { getrusage(0, &mut r) };
    let t = |tv: [i64; 2]| tv[0] as f64 + tv[1] as f64 * 1e-6;
    t(r.utime) + t(r.stime)
}
