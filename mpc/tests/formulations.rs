//! Every formulation solves the bench's LPs alike: the closed loop of the
//! bench (`benches/controller.rs`: nine zones, 23 states, hourly, 0.3 degC
//! noise, a reading a minute, chance constraints) runs two days on each
//! horizon, and at every step the zone simplex, Clarabel condensed,
//! Clarabel sparse and the Riccati interior point are handed the same LP.
//! Their objectives agree to 1e-6 relative and their first moves to half a
//! watt; the decoupled house is split into its nine zones, the coupled one
//! stays whole (N = 48 without Clarabel condensed, 0.3 s a step there).

use identify::statespace::StateSpace;
use mpc::controller::Controller;
use mpc::optimizer::{Formulation, Horizon, Optimizer, OptimizerError, Plan};
use mpc::zones::blocks;
use nalgebra::DVector;
use weather::Weather;

#[path = "../benches/support/house.rs"]
mod house;

/// Hands each LP to every formulation and checks that they agree.
struct Compare {
    optimizers: Vec<(Formulation, Box<dyn Optimizer>)>,
    steps: usize,
}

impl Optimizer for Compare {
    fn plan(&mut self, h: &Horizon) -> Result<Plan, OptimizerError> {
        let plans: Vec<(Formulation, Plan)> = self
            .optimizers
            .iter_mut()
            .map(|(f, o)| (*f, o.plan(h).unwrap()))
            .collect();
        // Every pair, so that each formulation is checked against Clarabel itself.
        for (i, (e, reference)) in plans.iter().enumerate() {
            for (f, p) in &plans[i + 1..] {
                let (a, b) = (reference.objective, p.objective);
                assert!(
                    (a - b).abs() <= 1e-6 * a.abs().max(b.abs()),
                    "step {}: objective {a} ({e:?}) against {b} ({f:?})",
                    self.steps
                );
                for (i, (x, y)) in reference
                    .u
                    .column(0)
                    .iter()
                    .zip(p.u.column(0).iter())
                    .enumerate()
                {
                    assert!(
                        (x - y).abs() <= 0.5,
                        "step {}: first move of input {i}: {x} W ({e:?}) against {y} W ({f:?})",
                        self.steps
                    );
                }
            }
        }
        self.steps += 1;
        Ok(plans.into_iter().next().unwrap().1)
    }
}

fn agree(ss: &StateSpace, n: usize, formulations: &[Formulation]) -> usize {
    let weather = Weather::read(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../datasets/weather/Uccle.TMY"
    )))
    .unwrap();
    let mut mpc = house::controller(ss, &weather, Formulation::Simplex, n);
    let optimizers = formulations
        .iter()
        .map(|&f| (f, house::controller(ss, &weather, f, n).optimizer))
        .collect();
    mpc.optimizer = Box::new(Compare {
        optimizers,
        steps: 0,
    });
    let mut plant = house::MinutePlant::new(ss);
    let steps = 48;
    for k in 0..steps {
        let t = 10.0 * 86_400.0 + k as f64 * 3600.0;
        let y = plant.read();
        let u = mpc.control(t, &y).unwrap();
        let w = weather.at(t);
        let full = DVector::from_vec(u).push(w.dry_bulb).push(w.ghi);
        for minute in 1..=60 {
            plant.step(&full);
            if minute < 60 {
                mpc.measure(t + 60.0 * minute as f64, &plant.read());
            }
        }
    }
    assert_eq!(mpc.fallbacks(), 0);
    steps
}

#[test]
fn every_formulation_solves_the_decoupled_bench_alike() {
    let ss = house::house();
    let d = ss.c2d(3600.0);
    let model = mpc::optimizer::LpModel::sampled(
        d.a.clone(),
        d.b.columns(0, 9).into_owned(),
        d.b.columns(9, 2).into_owned(),
        d.c.clone(),
    );
    assert_eq!(blocks(&model).len(), 9, "one LP per zone");
    for n in [24, 48] {
        assert_eq!(agree(&ss, n, &Formulation::ALL), 48);
    }
}

/// The coupled house is one block, past the dense tableau's limit: the
/// simplex formulation hands it to the interior point.
#[test]
fn every_formulation_solves_the_coupled_bench_alike() {
    let ss = house::coupled(50.0);
    assert_eq!(agree(&ss, 24, &Formulation::ALL), 48);
    let fast = [
        Formulation::Simplex,
        Formulation::Sparse,
        Formulation::Riccati,
    ];
    assert_eq!(agree(&ss, 48, &fast), 48);
}
