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
//! Run: `cargo bench -p mpc --bench controller`; words after `--` pick rows
//! (`-- coupled riccati N=96`).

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

#[path = "support/house.rs"]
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
fn run(ss: &StateSpace, weather: &Weather, f: Formulation, n: usize, steps: usize) -> [f64; 5] {
    let formulation = f;
    let mut mpc = controller(ss, weather, formulation, n);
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
