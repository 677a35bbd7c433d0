//! Synthetic zone data with known truth, shared by the integration tests.
#![allow(dead_code)]

pub mod houses;

use identify::scales::Scales;
use identify::structures::{self, Options};
use identify::{simulate, ZoneData, ZoneModel};
use nalgebra::DMatrix;

pub const TS: f64 = 900.0;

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
        // A sensor with a half-hour lag: slow enough for 15-minute samples to see.
        "Cs" => 2.0e5,
        "Ris" => 9.0e-3,
        "Aw" => 3.0,
        "Ae" => 6.0,
        other => panic!("no truth for {other}"),
    }
}

/// A model of `structure` with its true parameter vector and data sampled from it.
pub fn synthetic(structure: &str, n: usize, seed: u64) -> (ZoneModel, Vec<f64>, ZoneData) {
    synthetic_of(structures::by_name(structure).unwrap(), n, seed)
}

/// The same for any structure, a user network included.
pub fn synthetic_of(
    s: &dyn structures::Structure,
    n: usize,
    seed: u64,
) -> (ZoneModel, Vec<f64>, ZoneData) {
    let inputs = simulate::winter_inputs(n, TS, seed);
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

/// `tests/data/...` in the repository, where the third-party data lives.
pub fn third_party(path: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/data")
        .join(path)
}

/// The rows of a Modelica text table (`#1`, `double name(rows,cols)`, then numbers).
pub fn modelica_table(path: &std::path::Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .filter(|l| {
            let t = l.trim_start();
            !(t.is_empty() || t.starts_with('#') || t.starts_with("double"))
        })
        .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
        .collect()
}
