//! Exact discretization of `dx = (A x + B u) dt + dw`, `E[dw dw'] = Qc dt`:
//! zero-order hold through the matrix exponential of `[[A, B], [0, 0]] ts`, and
//! the discrete process-noise covariance by Van Loan's method (1978).
//!
//! Van Loan's matrix holds `exp(-A ts)`, which overflows for stiff models over
//! long steps (a heater mode of 0.05 1/s over a day is e^4320). So it is taken
//! over a step `ts / 2^k` short enough that `|A| ts / 2^k <= 1/2`, and doubled
//! back up with `Qd(2t) = Qd(t) + Ad(t) Qd(t) Ad(t)'`, which is exact.
//!
//! Also the derivatives of the discrete matrices with respect to a change of the
//! continuous ones, through the Frechet derivative of the exponential (the
//! upper-right block of `exp([[X, E], [0, X]])`), so that the likelihood's
//! gradient is exact rather than a finite difference.

use nalgebra::DMatrix;

/// The discrete matrices of one model for one sampling time.
#[derive(Debug, Clone, PartialEq)]
pub struct Discrete {
    pub ad: DMatrix<f64>,
    pub bd: DMatrix<f64>,
    pub qd: DMatrix<f64>,
}

/// `(Ad, Bd)` for a zero-order hold over `ts` seconds.
pub fn zoh(a: &DMatrix<f64>, b: &DMatrix<f64>, ts: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let (n, m) = (a.nrows(), b.ncols());
    let e = augmented_zoh(a, b, ts).exp();
    (
        e.view((0, 0), (n, n)).into_owned(),
        e.view((0, n), (n, m)).into_owned(),
    )
}

/// The discrete covariance `Qd = int_0^ts e^(A s) Qc e^(A' s) ds` (Van Loan).
pub fn process_noise(a: &DMatrix<f64>, qc: &DMatrix<f64>, ts: f64) -> DMatrix<f64> {
    let n = a.nrows();
    let (halvings, t0) = short_step(a, ts);
    let g = van_loan_matrix(a, qc, t0).exp();
    let mut ad = g.view((n, n), (n, n)).transpose();
    let mut qd = g.view((n, n), (n, n)).transpose() * g.view((0, n), (n, n));
    for _ in 0..halvings {
        qd = &qd + &ad * &qd * ad.transpose();
        ad = &ad * &ad;
    }
    symmetric(&qd)
}

/// At most this many halvings: 2^1100 exceeds every finite `|A| ts`, so only a
/// non-finite matrix reaches it, and the loop stays bounded (its result is then
/// non-finite too, which the callers check).
const MAX_HALVINGS: u32 = 1100;

/// How often `ts` must be halved for Van Loan's matrix to stay tame, and the short step.
fn short_step(a: &DMatrix<f64>, ts: f64) -> (u32, f64) {
    let size = a.norm() * ts;
    let halvings = if size > 0.5 {
        ((size / 0.5).log2().ceil() as u32).min(MAX_HALVINGS)
    } else {
        0
    };
    (halvings, ts / 2f64.powi(halvings as i32))
}

/// `Ad`, `Bd` and `Qd` together.
pub fn discretize(a: &DMatrix<f64>, b: &DMatrix<f64>, qc: &DMatrix<f64>, ts: f64) -> Discrete {
    let (ad, bd) = zoh(a, b, ts);
    Discrete {
        ad,
        bd,
        qd: process_noise(a, qc, ts),
    }
}

/// `Gamma = int_0^ts e^(A s) ds`, so that `Bd = Gamma B`: the derivative of `Bd`
/// for a parameter that only enters `B` is `Gamma dB`.
pub fn input_integral(a: &DMatrix<f64>, ts: f64) -> DMatrix<f64> {
    let n = a.nrows();
    zoh(a, &DMatrix::identity(n, n), ts).1
}

/// The change of `(Ad, Bd, Qd)` for a change `(da, db, dqc)` of the continuous
/// matrices: the exact directional derivative.
pub fn derivative(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    qc: &DMatrix<f64>,
    ts: f64,
    da: &DMatrix<f64>,
    db: &DMatrix<f64>,
    dqc: &DMatrix<f64>,
) -> Discrete {
    let (n, m) = (a.nrows(), b.ncols());
    let l = frechet(&augmented_zoh(a, b, ts), &augmented_zoh(da, db, ts));
    Discrete {
        ad: l.view((0, 0), (n, n)).into_owned(),
        bd: l.view((0, n), (n, m)).into_owned(),
        qd: process_noise_derivative(a, qc, ts, da, dqc),
    }
}

/// The derivative of [`process_noise`]: Van Loan's Frechet derivative over the
/// short step, then the product rule through every doubling.
fn process_noise_derivative(
    a: &DMatrix<f64>,
    qc: &DMatrix<f64>,
    ts: f64,
    da: &DMatrix<f64>,
    dqc: &DMatrix<f64>,
) -> DMatrix<f64> {
    let n = a.nrows();
    let (halvings, t0) = short_step(a, ts);
    let (g, dg) = exp_and_frechet(&van_loan_matrix(a, qc, t0), &van_loan_matrix(da, dqc, t0));
    let (g12, g22) = (g.view((0, n), (n, n)), g.view((n, n), (n, n)));
    let (dg12, dg22) = (dg.view((0, n), (n, n)), dg.view((n, n), (n, n)));
    let mut ad = g22.transpose();
    let mut qd = g22.transpose() * g12;
    let mut dad = dg22.transpose();
    let mut dqd = dg22.transpose() * g12 + g22.transpose() * dg12;
    for _ in 0..halvings {
        let m = &dad * &qd * ad.transpose();
        dqd = &dqd + &ad * &dqd * ad.transpose() + &m + m.transpose();
        qd = &qd + &ad * &qd * ad.transpose();
        dad = &dad * &ad + &ad * &dad;
        ad = &ad * &ad;
    }
    symmetric(&dqd)
}

fn augmented_zoh(a: &DMatrix<f64>, b: &DMatrix<f64>, ts: f64) -> DMatrix<f64> {
    let (n, m) = (a.nrows(), b.ncols());
    let mut z = DMatrix::zeros(n + m, n + m);
    z.view_mut((0, 0), (n, n)).copy_from(&(a * ts));
    z.view_mut((0, n), (n, m)).copy_from(&(b * ts));
    z
}

fn van_loan_matrix(a: &DMatrix<f64>, qc: &DMatrix<f64>, ts: f64) -> DMatrix<f64> {
    let n = a.nrows();
    let mut f = DMatrix::zeros(2 * n, 2 * n);
    f.view_mut((0, 0), (n, n)).copy_from(&(-a * ts));
    f.view_mut((0, n), (n, n)).copy_from(&(qc * ts));
    f.view_mut((n, n), (n, n)).copy_from(&(a.transpose() * ts));
    f
}

/// `exp(X)` and the Frechet derivative `L(X, E)` of the exponential at `X` in direction `E`.
pub fn exp_and_frechet(x: &DMatrix<f64>, e: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = x.nrows();
    let mut big = DMatrix::zeros(2 * n, 2 * n);
    big.view_mut((0, 0), (n, n)).copy_from(x);
    big.view_mut((0, n), (n, n)).copy_from(e);
    big.view_mut((n, n), (n, n)).copy_from(x);
    let eb = big.exp();
    (
        eb.view((0, 0), (n, n)).into_owned(),
        eb.view((0, n), (n, n)).into_owned(),
    )
}

fn frechet(x: &DMatrix<f64>, e: &DMatrix<f64>) -> DMatrix<f64> {
    exp_and_frechet(x, e).1
}

fn symmetric(m: &DMatrix<f64>) -> DMatrix<f64> {
    (m + m.transpose()) * 0.5
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// One state `dx = -x/tau + u/C`: `Ad = e^(-ts/tau)`, `Bd = tau/C (1 - Ad)`,
    /// `Qd = q tau/2 (1 - Ad^2)`.
    #[test]
    fn one_state_matches_the_analytic_solution() {
        let (tau, cap, q, ts) = (3600.0 * 20.0, 1e7, 1e-5, 900.0);
        let a = DMatrix::from_element(1, 1, -1.0 / tau);
        let b = DMatrix::from_element(1, 1, 1.0 / cap);
        let qc = DMatrix::from_element(1, 1, q);
        let d = discretize(&a, &b, &qc, ts);
        let ad = (-ts / tau).exp();
        assert_relative_eq!(d.ad[0], ad, max_relative = 1e-14);
        assert_relative_eq!(d.bd[0], tau / cap * (1.0 - ad), max_relative = 1e-12);
        assert_relative_eq!(
            d.qd[0],
            q * tau / 2.0 * (1.0 - ad * ad),
            max_relative = 1e-12
        );
    }

    /// The Frechet derivative against a central difference of the discretization.
    #[test]
    fn derivative_matches_a_central_difference() {
        let a = DMatrix::from_row_slice(2, 2, &[-2e-4, 1e-4, 5e-5, -1.5e-4]);
        let b = DMatrix::from_row_slice(2, 2, &[1e-4, 1e-7, 5e-5, 0.0]);
        let qc = DMatrix::from_row_slice(2, 2, &[1e-6, 0.0, 0.0, 4e-6]);
        let da = DMatrix::from_row_slice(2, 2, &[-1e-5, 1e-5, 0.0, 3e-6]);
        let db = DMatrix::from_row_slice(2, 2, &[2e-6, 0.0, 0.0, 1e-9]);
        let dqc = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, 1e-6]);
        let ts = 1800.0;
        let d = derivative(&a, &b, &qc, ts, &da, &db, &dqc);
        let h = 1e-3;
        let plus = discretize(&(&a + &da * h), &(&b + &db * h), &(&qc + &dqc * h), ts);
        let minus = discretize(&(&a - &da * h), &(&b - &db * h), &(&qc - &dqc * h), ts);
        let fd = |p: &DMatrix<f64>, m: &DMatrix<f64>| (p - m) / (2.0 * h);
        assert_relative_eq!(d.ad, fd(&plus.ad, &minus.ad), max_relative = 1e-6);
        assert_relative_eq!(d.bd, fd(&plus.bd, &minus.bd), max_relative = 1e-6);
        assert_relative_eq!(d.qd, fd(&plus.qd, &minus.qd), max_relative = 1e-6);
    }

    /// An absurd entry (a damaged model file) costs a bounded number of
    /// halvings instead of the four billion of a saturated count.
    #[test]
    fn a_huge_matrix_has_a_bounded_cost() {
        let a = DMatrix::from_element(1, 1, -1e308);
        let qc = DMatrix::from_element(1, 1, 1e-6);
        let (halvings, _) = short_step(&a, 3600.0);
        assert_eq!(halvings, MAX_HALVINGS);
        let _ = process_noise(&a, &qc, 3600.0);
    }
}
