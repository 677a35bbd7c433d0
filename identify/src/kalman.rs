//! The time-varying Kalman filter on a discrete linear model, written for any
//! number of states and outputs so that the MPC's observer reuses it.
//!
//! One interval: [`KalmanFilter::update`] with the measurements at `k`
//! (`K = P C' (C P C' + R)^-1`, innovation `y - C x - D u`), then
//! [`KalmanFilter::predict`] with the input held over the interval
//! (`x = A x + B u`, `P = A P A' + Q`). A measurement that is NaN is left out
//! of the update; when all are, the update is skipped. A covariance that is
//! not positive definite (a damaged model, a diverging filter) is an error,
//! returned to the caller, never a panic.

use nalgebra::{DMatrix, DVector};

use crate::statespace::DiscreteStateSpace;

/// What one update saw: the innovation and its covariance over the measured
/// outputs (NaN where an output was missing), and the gain it applied.
#[derive(Debug, Clone, PartialEq)]
pub struct Innovation {
    /// The innovation `e = y - C x[k|k-1] - D u`, K, per measured output.
    pub e: DVector<f64>,
    /// Its covariance `S = C P C' + R`, K^2.
    pub s: DMatrix<f64>,
    /// The Kalman gain `K = P C' S^-1` applied.
    pub gain: DMatrix<f64>,
    /// The term `ln det S + e' S^-1 e + n ln 2 pi` of `-2 ln L`; 0 when nothing was measured.
    pub neg2_log_likelihood: f64,
}

/// Why an update could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KalmanError {
    /// `C P C' + R` is not positive definite, or holds non-finite numbers.
    #[error("the innovation covariance is not positive definite (check the model's noise covariances: they must be positive)")]
    NotPositiveDefinite,
    /// The estimate left the finite numbers.
    #[error("the state estimate is no longer finite (the model diverges)")]
    NonFinite,
}

/// A Kalman filter with its state estimate, covariance and, when asked, the
/// history of gains and covariances.
#[derive(Debug, Clone)]
pub struct KalmanFilter {
    /// The discrete model the filter predicts with.
    pub model: DiscreteStateSpace,
    /// Discrete process-noise covariance `Qd`, K^2 per step.
    pub q: DMatrix<f64>,
    /// Measurement-noise covariance `R`, K^2.
    pub r: DMatrix<f64>,
    /// The state estimate, degC.
    pub x: DVector<f64>,
    /// Its covariance, K^2.
    pub p: DMatrix<f64>,
    /// `(K, P)` after every update, kept when [`KalmanFilter::keep_history`] was called.
    pub history: Option<Vec<(DMatrix<f64>, DMatrix<f64>)>>,
}

impl KalmanFilter {
    /// A filter at `x0` with covariance `p0`, no history kept.
    pub fn new(
        model: DiscreteStateSpace,
        q: DMatrix<f64>,
        r: DMatrix<f64>,
        x0: DVector<f64>,
        p0: DMatrix<f64>,
    ) -> Self {
        Self {
            model,
            q,
            r,
            x: x0,
            p: p0,
            history: None,
        }
    }

    /// Keep `K` and `P` of every update from now on.
    pub fn keep_history(mut self) -> Self {
        self.history = Some(Vec::new());
        self
    }

    /// Predict over one interval with the input `u` held.
    pub fn predict(&mut self, u: &DVector<f64>) {
        let a = &self.model.a;
        self.x = a * &self.x + &self.model.b * u;
        self.p = a * &self.p * a.transpose() + &self.q;
        symmetrize(&mut self.p);
    }

    /// Correct the estimate with measurements `y` (NaN: missing) taken with input `u`.
    pub fn update(
        &mut self,
        y: &DVector<f64>,
        u: &DVector<f64>,
    ) -> Result<Innovation, KalmanError> {
        let ny = y.len();
        let rows: Vec<usize> = (0..ny).filter(|&i| y[i].is_finite()).collect();
        let n = self.x.len();
        let mut full_e = DVector::from_element(ny, f64::NAN);
        let mut full_s = DMatrix::from_element(ny, ny, f64::NAN);
        let mut full_k = DMatrix::zeros(n, ny);
        let mut neg2 = 0.0;
        if !rows.is_empty() {
            let c = self.model.c.select_rows(&rows);
            let d = self.model.d.select_rows(&rows);
            let r = self.r.select_rows(&rows).select_columns(&rows);
            let ym = DVector::from_iterator(rows.len(), rows.iter().map(|&i| y[i]));
            let e = ym - &c * &self.x - d * u;
            let pct = &self.p * c.transpose();
            let s = &c * &pct + r;
            if s.iter().any(|v| !v.is_finite()) {
                return Err(KalmanError::NotPositiveDefinite);
            }
            let chol =
                nalgebra::Cholesky::new(s.clone()).ok_or(KalmanError::NotPositiveDefinite)?;
            let gain = chol.solve(&pct.transpose()).transpose();
            let ln_det: f64 = chol.l().diagonal().iter().map(|l| 2.0 * l.ln()).sum();
            neg2 = ln_det
                + e.dot(&chol.solve(&e))
                + rows.len() as f64 * (2.0 * std::f64::consts::PI).ln();
            let x = &self.x + &gain * &e;
            if x.iter().any(|v| !v.is_finite()) || !neg2.is_finite() {
                return Err(KalmanError::NonFinite);
            }
            self.x = x;
            self.p -= &gain * s.clone() * gain.transpose();
            symmetrize(&mut self.p);
            for (a, &i) in rows.iter().enumerate() {
                full_e[i] = e[a];
                full_k.set_column(i, &gain.column(a));
                for (b, &j) in rows.iter().enumerate() {
                    full_s[(i, j)] = s[(a, b)];
                }
            }
        }
        if let Some(h) = &mut self.history {
            h.push((full_k.clone(), self.p.clone()));
        }
        Ok(Innovation {
            e: full_e,
            s: full_s,
            gain: full_k,
            neg2_log_likelihood: neg2,
        })
    }

    /// The output the model expects now, `C x + D u`.
    pub fn output(&self, u: &DVector<f64>) -> DVector<f64> {
        &self.model.c * &self.x + &self.model.d * u
    }
}

fn symmetrize(p: &mut DMatrix<f64>) {
    let t = p.transpose();
    *p = (&*p + t) * 0.5;
}

/// The filter run over a whole record: the one-step predictions, the
/// updated (filtered) outputs and the negative log-likelihood.
#[derive(Debug, Clone, PartialEq)]
pub struct FilterRun {
    /// `C x[k|k-1] + D u[k]` for every sample (outputs x samples).
    pub predicted: DMatrix<f64>,
    /// `C x[k|k] + D u[k]`.
    pub updated: DMatrix<f64>,
    /// `y - predicted`, NaN where not measured.
    pub innovations: DMatrix<f64>,
    /// The innovation variance of every output at every sample.
    pub variances: DMatrix<f64>,
    /// `-ln L` of the whole run, the 2 pi constant included.
    pub neg_log_likelihood: f64,
}

/// Run `filter` over inputs `u` and measurements `y` (one column per sample).
pub fn run(
    mut filter: KalmanFilter,
    u: &DMatrix<f64>,
    y: &DMatrix<f64>,
) -> Result<FilterRun, KalmanError> {
    let (ny, t) = (y.nrows(), y.ncols());
    let mut out = FilterRun {
        predicted: DMatrix::zeros(ny, t),
        updated: DMatrix::zeros(ny, t),
        innovations: DMatrix::zeros(ny, t),
        variances: DMatrix::zeros(ny, t),
        neg_log_likelihood: 0.0,
    };
    for k in 0..t {
        let uk = u.column(k).into_owned();
        out.predicted.set_column(k, &filter.output(&uk));
        let inn = filter.update(&y.column(k).into_owned(), &uk)?;
        out.updated.set_column(k, &filter.output(&uk));
        out.innovations.set_column(k, &inn.e);
        out.variances.set_column(k, &inn.s.diagonal());
        out.neg_log_likelihood += 0.5 * inn.neg2_log_likelihood;
        filter.predict(&uk);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn scalar_model(a: f64) -> DiscreteStateSpace {
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        DiscreteStateSpace {
            a: m(a),
            b: m(0.0),
            c: m(1.0),
            d: m(0.0),
            ts: 1.0,
            states: vec!["x".into()],
            inputs: vec!["u".into()],
            outputs: vec!["y".into()],
        }
    }

    /// A random walk observed in noise converges to the gain that the scalar
    /// Riccati equation gives in closed form: P = (q + sqrt(q^2 + 4 q r)) / 2, K = P / (P + r).
    #[test]
    fn gain_converges_to_the_riccati_solution() {
        let (q, r) = (0.04, 0.09);
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        let mut kf = KalmanFilter::new(scalar_model(1.0), m(q), m(r), DVector::zeros(1), m(10.0))
            .keep_history();
        let u = DVector::zeros(1);
        for _ in 0..200 {
            kf.update(&DVector::from_element(1, 0.3), &u).unwrap();
            kf.predict(&u);
        }
        let p = (q + (q * q + 4.0 * q * r).sqrt()) / 2.0;
        let (k, _) = kf.history.as_ref().unwrap().last().unwrap();
        assert_relative_eq!(k[(0, 0)], p / (p + r), max_relative = 1e-12);
        assert_relative_eq!(kf.p[(0, 0)], p, max_relative = 1e-12);
    }

    #[test]
    fn a_missing_measurement_skips_the_update() {
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        let mut kf = KalmanFilter::new(
            scalar_model(0.9),
            m(0.1),
            m(0.1),
            DVector::from_element(1, 1.0),
            m(1.0),
        );
        let inn = kf
            .update(&DVector::from_element(1, f64::NAN), &DVector::zeros(1))
            .unwrap();
        assert_eq!(kf.x[0], 1.0);
        assert_eq!(kf.p[(0, 0)], 1.0);
        assert_eq!(inn.neg2_log_likelihood, 0.0);
        assert!(inn.e[0].is_nan());
    }

    /// For one scalar measurement the term is ln S + e^2 / S + ln 2 pi.
    #[test]
    fn likelihood_term_is_the_gaussian_density() {
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        let mut kf = KalmanFilter::new(
            scalar_model(1.0),
            m(0.0),
            m(0.5),
            DVector::from_element(1, 2.0),
            m(1.5),
        );
        let inn = kf
            .update(&DVector::from_element(1, 3.0), &DVector::zeros(1))
            .unwrap();
        let s: f64 = 2.0;
        let expected = s.ln() + 1.0 / s + (2.0 * std::f64::consts::PI).ln();
        assert_relative_eq!(inn.neg2_log_likelihood, expected, max_relative = 1e-14);
        assert_relative_eq!(kf.x[0], 2.0 + 1.5 / 2.0, max_relative = 1e-14);
    }

    /// A negative measurement variance with a small state covariance makes
    /// `S = P + R` negative: an error, and the estimate is left as it was.
    #[test]
    fn a_covariance_that_is_not_positive_is_an_error() {
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        let mut kf = KalmanFilter::new(
            scalar_model(1.0),
            m(0.0),
            m(-1.0),
            DVector::from_element(1, 2.0),
            m(0.5),
        );
        let y = DVector::from_element(1, 3.0);
        let got = kf.update(&y, &DVector::zeros(1));
        assert_eq!(got, Err(KalmanError::NotPositiveDefinite));
        assert_eq!(kf.x[0], 2.0);
        kf.r = m(f64::NAN);
        assert!(kf.update(&y, &DVector::zeros(1)).is_err());
    }
}
