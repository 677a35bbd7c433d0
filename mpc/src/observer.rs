//! The observer: the time-varying Kalman filter of `identify` run on the
//! controller model, one predict and one update per control step. It keeps
//! what the paper draws: the gain K and covariance P of every step (K
//! settles in about two days, figure 6) and the +-1 sigma band of each
//! state (figure 7).

use identify::kalman::KalmanFilter;
use nalgebra::{DMatrix, DVector};

/// The estimate after one measurement.
#[derive(Debug, Clone)]
pub struct StateEstimate {
    /// The updated state.
    pub x: DVector<f64>,
    /// Its covariance P, K^2.
    pub covariance: DMatrix<f64>,
    /// The outputs predicted one step before the measurement came.
    pub predicted: DVector<f64>,
    /// The outputs after the update.
    pub updated: DVector<f64>,
    /// The Kalman gain of this step (states x outputs).
    pub gain: DMatrix<f64>,
}

impl StateEstimate {
    /// The standard deviation of each state, sqrt(diag P), K.
    pub fn sigma(&self, state: usize) -> f64 {
        self.covariance[(state, state)].max(0.0).sqrt()
    }
}

/// An observer turns measurements into a state estimate.
pub trait Observer {
    /// The estimate after measuring `y`, given the model inputs applied over
    /// the previous interval (`None` at the first step).
    fn observe(
        &mut self,
        y: &DVector<f64>,
        previous_inputs: Option<&DVector<f64>>,
    ) -> StateEstimate;
}

/// A Kalman filter with the covariances of identification (or configured ones).
pub struct KalmanObserver {
    filter: KalmanFilter,
}

impl KalmanObserver {
    pub fn new(filter: KalmanFilter) -> Self {
        Self { filter }
    }
}

impl Observer for KalmanObserver {
    fn observe(&mut self, y: &DVector<f64>, previous: Option<&DVector<f64>>) -> StateEstimate {
        let nu = self.filter.model.b.ncols();
        let zero = DVector::zeros(nu);
        if let Some(u) = previous {
            self.filter.predict(u);
        }
        // The model is strictly proper (checked when the controller is built): D u = 0.
        let predicted = self.filter.output(&zero);
        // A step whose covariance lost definiteness is left out, as a missing
        // measurement is: the estimate runs on the model alone.
        let gain = match self.filter.update(y, &zero) {
            Ok(innovation) => innovation.gain,
            Err(e) => {
                tracing::warn!("observer: measurement left out: {e}");
                DMatrix::zeros(self.filter.x.len(), y.len())
            }
        };
        StateEstimate {
            x: self.filter.x.clone(),
            covariance: self.filter.p.clone(),
            predicted,
            updated: self.filter.output(&zero),
            gain,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use identify::statespace::DiscreteStateSpace;

    /// x+ = a x + w, y = x + v: the steady gain solves the scalar Riccati
    /// equation P = a^2 P R / (P + R) + q, a quadratic in the predicted P.
    #[test]
    fn the_gain_settles_at_the_riccati_solution() {
        let (a, q, r) = (0.9_f64, 0.05, 0.09);
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        let model = DiscreteStateSpace {
            a: m(a),
            b: m(0.0),
            c: m(1.0),
            d: m(0.0),
            ts: 3600.0,
            states: vec!["x".into()],
            inputs: vec!["u".into()],
            outputs: vec!["y".into()],
        };
        let filter = KalmanFilter::new(model, m(q), m(r), DVector::from_element(1, 20.0), m(4.0));
        let mut obs = KalmanObserver::new(filter);
        let u = DVector::zeros(1);
        let y = DVector::from_element(1, 21.0);
        let mut gain = obs.observe(&y, None).gain[(0, 0)];
        for _ in 0..200 {
            gain = obs.observe(&y, Some(&u)).gain[(0, 0)];
        }
        // P^2 + (R - a^2 R - q) P - q R = 0, positive root.
        let bq = r - a * a * r - q;
        let p = (-bq + (bq * bq + 4.0 * q * r).sqrt()) / 2.0;
        assert_relative_eq!(gain, p / (p + r), max_relative = 1e-10);
    }
}
