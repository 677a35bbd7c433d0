//! The measurement behind `zones::LARGEST_TABLEAU`: the bench's closed loop
//! (`benches/support/timing.rs`, with the optimizer swapped) on the decoupled house, one week of hours, each zone's block by
//! the dense simplex (limit infinite) or by the Riccati interior point
//! (limit 0), N = 24 to 192; median wall and CPU ms per step.
//! Run: `cargo run --release -p fsid-mpc --example crossover`.

use std::path::Path;

use identify::statespace::StateSpace;
use mpc::optimizer::Formulation;
use weather::Weather;

#[path = "../benches/support/house.rs"]
mod house;
#[path = "../benches/support/timing.rs"]
mod timing;

/// Median and p90 of wall and CPU ms per step over `steps` hours.
fn run(
    ss: &StateSpace,
    weather: &Weather,
    f: Formulation,
    n: usize,
    steps: usize,
    largest: usize,
) -> [f64; 5] {
    let mut mpc = house::controller(ss, weather, f, n);
    let d = ss.c2d(3600.0);
    let model = mpc::optimizer::LpModel::sampled(
        d.a.clone(),
        d.b.columns(0, 9).into_owned(),
        d.b.columns(9, 2).into_owned(),
        d.c.clone(),
    );
    let settings = mpc::optimizer::LpSettings {
        horizon: n,
        ..Default::default()
    };
    mpc.optimizer =
        Box::new(mpc::zones::ZoneSimplex::with_largest_tableau(model, settings, largest).unwrap());
    timing::closed_loop(&mut mpc, ss, weather, steps)
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let weather = Weather::read(&root.join("datasets/weather/Uccle.TMY")).unwrap();
    let ss = house::house();
    for n in [24, 48, 96, 192] {
        for largest in [usize::MAX, 0] {
            let [w50, _, c50, _, r50] =
                run(&ss, &weather, Formulation::Simplex, n, 24 * 7, largest);
            println!(
                "decoupled N={n} largest={largest} wall {w50:.3} cpu {c50:.3} readings {r50:.3}"
            );
        }
    }
}
