//! Synthetic zone data with known truth, shared by the integration tests.
#![allow(dead_code)]

use identify::scales::Scales;
use identify::structures::{self, Options};
use identify::{simulate, ZoneData, ZoneModel};
use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub const TS: f64 = 900.0;

/// Inputs of a winter fortnight: ambient with a daily swing, a clear-sky-like
/// irradiance, and a heater switched at random (a rich, PRBS-like excitation).
pub fn inputs(n: usize, seed: u64) -> Vec<(String, Vec<f64>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let day = |k: usize| (k as f64 * TS / 86_400.0) * std::f64::consts::TAU;
    let ta: Vec<f64> = (0..n)
        .map(|k| 3.0 + 4.0 * (day(k) - 2.0).sin() + 2.0 * (day(k) / 5.3).sin())
        .collect();
    let isol: Vec<f64> = (0..n)
        .map(|k| (600.0 * (day(k) - std::f64::consts::FRAC_PI_2).sin()).max(0.0))
        .collect();
    let mut q = Vec::with_capacity(n);
    let mut on = false;
    while q.len() < n {
        on = !on;
        let hold = rng.random_range(2..16);
        for _ in 0..hold {
            q.push(if on { 3000.0 } else { 0.0 });
        }
    }
    q.truncate(n);
    vec![("Ta".into(), ta), ("Isol".into(), isol), ("Q".into(), q)]
}

/// Plausible true values of every network parameter of the structures. The
/// heater and the interior mass get time constants of an hour or more, so that
/// 15-minute samples can see them.
pub fn truth(name: &str) -> f64 {
    match name {
        "Ci" => 2.0e6,
        "Ce" => 1.5e7,
        "Ch" => 1.0e6,
        "Cm" => 3.0e6,
        "Ria" => 8.0e-3,
        "Rie" => 2.0e-3,
        "Rea" => 7.0e-3,
        "Rih" => 4.0e-3,
        "Rim" => 1.0e-3,
        "Aw" => 3.0,
        "Ae" => 6.0,
        other => panic!("no truth for {other}"),
    }
}

/// A model of `structure` with its true parameter vector and data sampled from it.
pub fn synthetic(structure: &str, n: usize, seed: u64) -> (ZoneModel, Vec<f64>, ZoneData) {
    let s = structures::by_name(structure).unwrap();
    let inputs = inputs(n, seed);
    let placeholder = ZoneData {
        ts: TS,
        y: vec![20.0; n],
        inputs: inputs.clone(),
    };
    let model = ZoneModel::new(s, Options::default(), &Scales::from_data(&placeholder));
    let mut theta = Vec::new();
    for name in model.names() {
        let v = if let Some(state) = name.strip_prefix("sigma_T") {
            // Process noise: 0.05 K per sample on the air, less on the slow states.
            let per_step = if state == "i" { 0.05 } else { 0.02 };
            per_step / TS.sqrt()
        } else if name == "sigma_y" {
            0.1
        } else if name.starts_with("x0_") {
            19.0
        } else {
            truth(&name)
        };
        theta.push(v);
    }
    let ss = model.state_space(&theta);
    let noise = model.noise(&theta);
    let u = placeholder.input_matrix(model.network.inputs()).unwrap();
    let y = simulate::measurements(&ss, &noise.qc, noise.r, &noise.x0, &u, TS, seed + 1);
    let data = ZoneData {
        ts: TS,
        y: y.row(0).iter().copied().collect(),
        inputs,
    };
    // Estimate as a user would: bounds and starts scaled to the measured data.
    let model = ZoneModel::new(s, Options::default(), &Scales::from_data(&data));
    (model, theta, data)
}

pub fn input_matrix(model: &ZoneModel, data: &ZoneData) -> DMatrix<f64> {
    data.input_matrix(model.network.inputs()).unwrap()
}
