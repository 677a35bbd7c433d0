//! The whole identification of a nine-zone house, the paper's case: every
//! structure with 5 starts for each of nine zones, two weeks of training data
//! at 15-minute steps, each attempt scored on two further weeks, zones and
//! structures in parallel. Synthetic zones stand in for the emulator's data
//! until `fsid excite` exists. Run: `cargo bench -p identify --bench house`.

#[path = "../tests/common/mod.rs"]
mod common;

use std::time::Instant;

use identify::scales::Scales;
use identify::structures::{self, Options};
use identify::validation;
use identify::{fit, Settings, ZoneModel};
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
    let mut times = Vec::new();
    for _ in 0..3 {
        let clock = Instant::now();
        let tasks: Vec<(usize, &dyn structures::Structure)> = (0..zones.len())
            .flat_map(|z| structures::all().into_iter().map(move |s| (z, s)))
            .collect();
        let scores: Vec<f64> = tasks
            .par_iter()
            .map(|&(z, s)| {
                let record = &zones[z];
                let train = record.slice(0..TWO_WEEKS);
                let model = ZoneModel::new(s, Options::default(), &Scales::from_data(&train));
                let est = fit(&model, &train, &settings).expect("valid data");
                let u = record.input_matrix(model.network.inputs()).unwrap();
                validation::scores(
                    &model.state_space(&est.theta),
                    &model.noise(&est.theta),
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
            .collect();
        assert!(scores.iter().all(|s| s.is_finite()));
        times.push(clock.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    println!(
        "nine zones x {} structures x {} starts, {TWO_WEEKS} training samples: median {:.2} s (of {:?})",
        structures::all().len(),
        settings.starts,
        times[1],
        times
    );
}
