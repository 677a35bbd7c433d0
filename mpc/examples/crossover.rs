//! The measurement behind `zones::LARGEST_TABLEAU`: the bench's closed loop
//! (`benches/controller.rs`, its `run` copied here with the optimizer
//! swapped) on the decoupled house, one week of hours, each zone's block by
//! the dense simplex (limit infinite) or by the Riccati interior point
//! (limit 0), N = 24 to 192; median wall and CPU ms per step.
//! Run: `cargo run --release -p mpc --example crossover`.

use std::path::Path;
use std::time::Instant;

use identify::statespace::StateSpace;
use mpc::controller::Controller;
use mpc::controllers::from_model::Identified;
use mpc::controllers::mpc::Mpc;
use mpc::optimizer::Formulation;
use mpc::predictor::PerfectForecast;
use mpc::settings::MpcSettings;
use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use weather::Weather;

#[path = "../benches/support/house.rs"]
mod house;

fn controller(ss: &StateSpace, weather: &Weather, formulation: Formulation, n: usize) -> Mpc {
    let nx = ss.n_states();
    let qc = DMatrix::identity(nx, nx) * 1e-6;
    let r = DMatrix::identity(9, 9) * 0.09;
    let model = Identified {
        state_space: ss,
        process_covariance: &qc,
        measurement_covariance: &r,
    };
    let settings = MpcSettings::builder()
        .formulation(formulation)
        .horizon(n)
        .observer_noise(0.0)
        .build()
        .unwrap();
    let forecast = Box::new(PerfectForecast {
        weather: weather.clone(),
    });
    Mpc::from_model(model, &ss.inputs[..9], &ss.outputs, forecast, settings).unwrap()
}

/// The CPU time of this thread, s.
fn cpu() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec, which `t` is.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

/// Median and p90 of wall and CPU ms per step over `steps` hours.
fn run(
    ss: &StateSpace,
    weather: &Weather,
    f: Formulation,
    n: usize,
    steps: usize,
    largest: usize,
) -> [f64; 5] {
    let formulation = f;
    let mut mpc = controller(ss, weather, formulation, n);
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
    let truth = ss.c2d(60.0);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let noise = Normal::new(0.0, 0.3).unwrap();
    let mut x = DVector::from_element(ss.n_states(), 19.0);
    let (mut wall, mut busy, mut readings) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..steps {
        let t = 10.0 * 86_400.0 + k as f64 * 3600.0;
        let mut read = |x: &DVector<f64>| -> Vec<f64> {
            (&truth.c * x)
                .iter()
                .map(|v| v + noise.sample(&mut rng))
                .collect()
        };
        let y = read(&x);
        let (clock, c0) = (Instant::now(), cpu());
        let u = mpc.control(t, &y).unwrap();
        let (mut seconds, mut cpu_s) = (clock.elapsed().as_secs_f64(), cpu() - c0);
        let mut between = 0.0;
        let w = weather.at(t);
        let full = DVector::from_vec(u).push(w.dry_bulb).push(w.ghi);
        // The minute readings of the hour, the last being the next step's.
        for minute in 1..=60 {
            x = &truth.a * &x + &truth.b * &full;
            if minute < 60 {
                let y = read(&x);
                let (clock, c0) = (Instant::now(), cpu());
                mpc.measure(t + 60.0 * minute as f64, &y);
                seconds += clock.elapsed().as_secs_f64();
                between += cpu() - c0;
            }
        }
        cpu_s += between;
        wall.push(seconds * 1e3);
        busy.push(cpu_s * 1e3);
        readings.push(between * 1e3);
    }
    assert_eq!(mpc.fallbacks(), 0, "{formulation:?}: no fallback");
    wall.sort_by(f64::total_cmp);
    busy.sort_by(f64::total_cmp);
    readings.sort_by(f64::total_cmp);
    let at = |v: &[f64], q: usize| v[steps * q / 10];
    [
        at(&wall, 5),
        at(&wall, 9),
        at(&busy, 5),
        at(&busy, 9),
        at(&readings, 5),
    ]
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
