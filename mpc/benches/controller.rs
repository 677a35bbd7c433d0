//! The MPC's work per step (observe, forecast, optimize) for the paper's
//! size: 9 zones, 23 states, a 24-step horizon of one hour, on the Uccle
//! TMY. The model is a plausible RC chain per zone (five of three states,
//! four of two); the loop is closed on the model itself with 0.3 degC noise,
//! as `deploy-mpc` runs it by default: the observer assimilates a reading
//! every minute, the plan keeps chance constraints at 0.9. Run:
//! `cargo bench -p mpc --bench controller`.

use std::path::Path;
use std::time::Instant;

use identify::kalman::KalmanFilter;
use identify::statespace::StateSpace;
use mpc::comfort::ComfortSchedule;
use mpc::controller::Controller;
use mpc::controllers::mpc::{Blocks, Mpc, Names, Wiring};
use mpc::margin::{ChanceConstraint, Margin};
use mpc::observer::KalmanObserver;
use mpc::optimizer::{Formulation, LinearMpc, LpModel, LpSettings};
use mpc::predictor::PerfectForecast;
use mpc::price::Price;
use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use weather::Weather;

/// Nine zones: air, mass and (for the first five) envelope, with inputs
/// Q_z for every zone, then Ta and Isol.
fn house() -> StateSpace {
    let sizes = [3, 3, 3, 3, 3, 2, 2, 2, 2];
    let n: usize = sizes.iter().sum();
    let (mut a, mut b) = (DMatrix::zeros(n, n), DMatrix::zeros(n, 11));
    let (mut states, mut outputs) = (vec![], vec![]);
    let mut i = 0;
    for (z, &s) in sizes.iter().enumerate() {
        let f = 1.0 + 0.1 * z as f64;
        let (ci, cm, ce) = (2e6 * f, 2e7 * f, 1e7 * f);
        let (rim, rie, rea) = (2e-3, 5e-3 * f, 8e-3);
        // Air: to mass, to envelope (or straight outside), heat and sun.
        let rout = if s == 3 { rie } else { rie + rea };
        a[(i, i)] = -(1.0 / rim + 1.0 / rout) / ci;
        a[(i, i + 1)] = 1.0 / (rim * ci);
        a[(i + 1, i)] = 1.0 / (rim * cm);
        a[(i + 1, i + 1)] = -1.0 / (rim * cm);
        b[(i, z)] = 1.0 / ci;
        b[(i, 10)] = 3.0 / ci;
        if s == 3 {
            a[(i, i + 2)] = 1.0 / (rie * ci);
            a[(i + 2, i)] = 1.0 / (rie * ce);
            a[(i + 2, i + 2)] = -(1.0 / rie + 1.0 / rea) / ce;
            b[(i + 2, 9)] = 1.0 / (rea * ce);
        } else {
            b[(i, 9)] = 1.0 / (rout * ci);
        }
        states.extend((0..s).map(|k| format!("x{k}_z{z}")));
        outputs.push(format!("T_z{z}"));
        i += s;
    }
    let mut c = DMatrix::zeros(9, n);
    let mut i = 0;
    for (z, &s) in sizes.iter().enumerate() {
        c[(z, i)] = 1.0;
        i += s;
    }
    let mut inputs: Vec<String> = (0..9).map(|z| format!("Q_z{z}")).collect();
    inputs.extend(["Ta".into(), "Isol".into()]);
    StateSpace::new(a, b, c, DMatrix::zeros(9, 11), states, inputs, outputs).unwrap()
}

fn controller(ss: &StateSpace, weather: &Weather, formulation: Formulation) -> Mpc {
    let n = ss.n_states();
    let plant_inputs: Vec<String> = ss.inputs[..9].to_vec();
    let wiring = Wiring::new(&ss.inputs, &ss.outputs, &plant_inputs, &ss.outputs).unwrap();
    let qc = DMatrix::identity(n, n) * 1e-6;
    let (d, qd) = ss.c2d_with_noise(&qc, 3600.0);
    let (bu, bd) = wiring.split(&d.b);
    let lp = LinearMpc::new(
        LpModel::sampled(d.a.clone(), bu, bd, d.c.clone()),
        LpSettings {
            formulation,
            ..LpSettings::default()
        },
    )
    .unwrap();
    let r = DMatrix::identity(9, 9) * 0.09;
    let margin = Margin::Chance(ChanceConstraint::new(0.9, &d.a, &d.c, &qd, 24));
    let (minute, q_minute) = ss.c2d_with_noise(&qc, 60.0);
    let filter = KalmanFilter::new(
        minute,
        q_minute,
        r,
        DVector::from_element(n, 20.0),
        DMatrix::identity(n, n) * 4.0,
    );
    let mut mpc = Mpc::new(
        Blocks {
            predictor: Box::new(PerfectForecast {
                weather: weather.clone(),
            }),
            observer: Box::new(KalmanObserver::new(filter)),
            optimizer: Box::new(lp),
        },
        wiring,
        Names {
            states: ss.states.clone(),
            outputs: ss.outputs.clone(),
        },
        ss.inputs.len(),
        ComfortSchedule::default(),
        Price::default(),
        3600.0,
        24,
        2000.0,
    );
    mpc.margin = margin;
    mpc
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let weather = Weather::read(&root.join("datasets/weather/Uccle.TMY")).unwrap();
    let ss = house();
    let truth = ss.c2d(60.0);
    for formulation in [Formulation::Condensed, Formulation::Sparse] {
        let mut mpc = controller(&ss, &weather, formulation);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let noise = Normal::new(0.0, 0.3).unwrap();
        let mut x = DVector::from_element(ss.n_states(), 19.0);
        let mut times = Vec::new();
        let steps = 24 * 21;
        for k in 0..steps {
            let t = 10.0 * 86_400.0 + k as f64 * 3600.0;
            let mut read = |x: &DVector<f64>| -> Vec<f64> {
                (&truth.c * x)
                    .iter()
                    .map(|v| v + noise.sample(&mut rng))
                    .collect()
            };
            let y = read(&x);
            let clock = Instant::now();
            let u = mpc.control(t, &y).unwrap();
            let mut seconds = clock.elapsed().as_secs_f64();
            let w = weather.at(t);
            let full = DVector::from_vec(u).push(w.dry_bulb).push(w.ghi);
            // The minute readings of the hour, the last being the next step's.
            for minute in 1..=60 {
                x = &truth.a * &x + &truth.b * &full;
                if minute < 60 {
                    let y = read(&x);
                    let clock = Instant::now();
                    mpc.measure(t + 60.0 * minute as f64, &y);
                    seconds += clock.elapsed().as_secs_f64();
                }
            }
            times.push(seconds * 1e3);
        }
        times.sort_by(f64::total_cmp);
        println!(
            "{formulation:?}: {} states, 9 zones, 24 steps: per step median {:.2} ms, p90 {:.2} ms, max {:.2} ms ({steps} steps, {} fallbacks)",
            ss.n_states(),
            times[steps / 2],
            times[steps * 9 / 10],
            times[steps - 1],
            mpc.fallbacks()
        );
    }
}
