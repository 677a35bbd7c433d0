//! Sampling the stochastic model: exact discrete process noise and white
//! measurement noise, seeded. Synthetic data with known truth is how the
//! estimator is tested, and how a user can check a model's spread.

use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::discretize;
use crate::statespace::StateSpace;

/// Measurements `y_k = C x_k + e_k` of `dx = (A x + B u) dt + dw`,
/// `E[dw dw'] = qc dt`, `e ~ N(0, r I)`, from `x0`, for inputs `u` held over
/// each interval of `ts` seconds (one column per sample).
pub fn measurements(
    ss: &StateSpace,
    qc: &DMatrix<f64>,
    r: f64,
    x0: &[f64],
    u: &DMatrix<f64>,
    ts: f64,
    seed: u64,
) -> DMatrix<f64> {
    let d = discretize::discretize(&ss.a, &ss.b, qc, ts);
    let n = ss.n_states();
    // Qd can be singular (no noise on a state): a tiny jitter keeps Cholesky defined.
    let jitter = DMatrix::identity(n, n) * (1e-300_f64).max(d.qd.amax() * 1e-14);
    let l = (d.qd.clone() + jitter)
        .cholesky()
        .expect("a covariance is positive semidefinite")
        .l();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut normal =
        |k: usize| DVector::from_iterator(k, (0..k).map(|_| StandardNormal.sample(&mut rng)));
    let mut x = DVector::from_column_slice(x0);
    let mut y = DMatrix::zeros(ss.n_outputs(), u.ncols());
    for k in 0..u.ncols() {
        let uk = u.column(k);
        let e = normal(ss.n_outputs()) * r.sqrt();
        y.set_column(k, &(&ss.c * &x + &ss.d * uk + e));
        x = &d.ad * &x + &d.bd * uk + &l * normal(n);
    }
    y
}

/// Inputs of a winter period sampled every `ts` seconds: ambient temperature
/// with a daily and a slower swing (degC), a clear-sky-like global irradiance
/// (W/m2), and a 3 kW heater switched at random every 2 to 15 samples, a rich,
/// PRBS-like excitation. Named `Ta`, `Isol`, `Q`.
pub fn winter_inputs(n: usize, ts: f64, seed: u64) -> Vec<(String, Vec<f64>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let day = |k: usize| (k as f64 * ts / 86_400.0) * std::f64::consts::TAU;
    let ta = (0..n)
        .map(|k| 3.0 + 4.0 * (day(k) - 2.0).sin() + 2.0 * (day(k) / 5.3).sin())
        .collect();
    let isol = (0..n)
        .map(|k| (600.0 * (day(k) - std::f64::consts::FRAC_PI_2).sin()).max(0.0))
        .collect();
    let mut q = Vec::with_capacity(n);
    let mut on = false;
    while q.len() < n {
        on = !on;
        let hold = rng.random_range(2..16);
        q.extend(std::iter::repeat_n(if on { 3000.0 } else { 0.0 }, hold));
    }
    q.truncate(n);
    vec![("Ta".into(), ta), ("Isol".into(), isol), ("Q".into(), q)]
}
