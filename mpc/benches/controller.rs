//! The MPC's work per step (observe, forecast, optimize) for the paper's
//! size: 9 zones, 23 states (`house.rs`), hourly steps on the Uccle TMY,
//! built by `Mpc::from_model` with `deploy-mpc`'s defaults otherwise. The
//! loop is closed on the model itself with 0.3 degC noise: the observer
//! assimilates a reading every minute, the plan keeps chance constraints
//! at 0.9. Every formulation at N = 24 and 48 on the decoupled house (three
//! weeks of hours), and on a coupled one (a 50 W/K wall between neighbouring
//! zones: one block; one week) from N = 24 to 192 where that stays cheap. Wall time and the thread's CPU time per
//! step (the machine is shared), and the CPU time of the 59 readings
//! between decisions (the observer alone).
//! Run: `cargo bench -p fsid-mpc --bench controller`; words after `--` pick rows
//! (`-- coupled riccati N=96`).

use std::path::Path;

use identify::statespace::StateSpace;
use mpc::optimizer::Formulation;
use weather::Weather;

#[path = "support/house.rs"]
mod house;
#[path = "support/timing.rs"]
mod timing;

/// Median and p90 of wall and CPU ms per step over `steps` hours.
fn run(ss: &StateSpace, weather: &Weather, f: Formulation, n: usize, steps: usize) -> [f64; 5] {
    let mut mpc = house::controller(ss, weather, f, n);
    timing::closed_loop(&mut mpc, ss, weather, steps)
}

/// The rows of the table: every formulation on the decoupled house at N = 24
/// and 48; on the coupled one the horizon doubled up to 192 for the
/// formulations whose step stays within a second (Clarabel condensed at 24 only).
fn rows() -> Vec<(usize, Formulation, usize)> {
    let mut rows = Vec::new();
    for f in Formulation::ALL {
        rows.extend([(0, f, 24), (0, f, 48)]);
    }
    for f in Formulation::ALL {
        let horizons: &[usize] = match f {
            Formulation::Condensed => &[24],
            Formulation::Sparse => &[24, 48, 96],
            Formulation::Simplex | Formulation::Riccati => &[24, 48, 96, 192],
        };
        rows.extend(horizons.iter().map(|&n| (1, f, n)));
    }
    rows
}

/// Whether a row is asked for: every word after `--` (cargo's own `--bench`
/// aside) names its house, its formulation or its horizon (`N=48`).
fn wanted(words: &[String], house: &str, f: Formulation, n: usize) -> bool {
    let horizon = format!("N={n}");
    words
        .iter()
        .all(|w| w == house || w == f.name() || *w == horizon)
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let weather = Weather::read(&root.join("datasets/weather/Uccle.TMY")).unwrap();
    let words: Vec<String> = std::env::args()
        .skip(1)
        .filter(|w| !w.starts_with("--"))
        .collect();
    // Three weeks of hours on the decoupled house, one on the (slower) coupled one.
    let houses = [
        ("decoupled", house::house(), 24 * 21),
        ("coupled", house::coupled(50.0), 24 * 7),
    ];
    println!(
        "house      formulation  N   wall median  p90      CPU median  p90   of which 59 readings [ms per step]"
    );
    for (h, formulation, n) in rows() {
        let (name, ss, steps) = &houses[h];
        if !wanted(&words, name, formulation, n) {
            continue;
        }
        let [w50, w90, c50, c90, r50] = run(ss, &weather, formulation, n, *steps);
        println!(
            "{name:<10} {:<12} {n:<3} {w50:>8.3} {w90:>8.3} {c50:>11.3} {c90:>8.3} {r50:>8.3}",
            formulation.name()
        );
    }
}
