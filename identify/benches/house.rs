//! The whole identification of a nine-zone house, the paper's case: every
//! structure with 5 starts for each of nine zones, two weeks of training data
//! at 15-minute steps, each attempt scored on two further weeks, zones in
//! parallel, the structures of a zone in nesting order with warm starts (as `fsid fit`). Synthetic zones stand in for the emulator's data
//! until `fsid excite` exists. Run: `cargo bench -p fsid-identify --bench house`.

#[path = "../tests/common/mod.rs"]
mod common;
#[path = "support/cpu.rs"]
mod cpu;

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
        let (clock, used) = (Instant::now(), cpu::cpu_time().as_secs_f64());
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
        cpu.push(cpu::cpu_time().as_secs_f64() - used);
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
