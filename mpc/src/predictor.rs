//! The predictor: the disturbances over the horizon, `Ta` (degC) and `Isol`
//! (global horizontal irradiance, W/m2: what `fsid excite` logs as `Isol`).
//! A perfect forecast reads the plant's own weather; a tabulated forecast
//! comes from a file.

use nalgebra::DMatrix;
use weather::Weather;

/// The disturbances every predictor gives, in this order.
pub const DISTURBANCES: [&str; 2] = ["Ta", "Isol"];

/// A forecast that cannot be given.
#[derive(Debug, thiserror::Error)]
pub enum PredictorError {
    /// A time outside the forecast's span.
    #[error("the forecast covers {from} s to {to} s, but {wanted} s was asked: give a forecast that covers the run plus its horizon")]
    OutOfRange {
        /// The forecast's first time, s.
        from: f64,
        /// Its last time, s.
        to: f64,
        /// The time asked for, s.
        wanted: f64,
    },
    /// The forecast's source failed.
    #[error("{0}")]
    Source(String),
}

/// A predictor forecasts the disturbances ([`DISTURBANCES`]) at `t + k step`,
/// k = 0..n, one column per step.
pub trait Predictor {
    /// The disturbances at `t + k step`, k = 0..n: rows [`DISTURBANCES`], one column per step.
    fn forecast(&mut self, t: f64, step: f64, n: usize) -> Result<DMatrix<f64>, PredictorError>;
    /// Whether it can forecast every time in `from..=to`.
    fn covers(&self, from: f64, to: f64) -> Result<(), PredictorError>;
}

/// The plant's own weather: a perfect forecast (the paper's).
pub struct PerfectForecast {
    /// The weather the plant runs on.
    pub weather: Weather,
}

impl Predictor for PerfectForecast {
    fn forecast(&mut self, t: f64, step: f64, n: usize) -> Result<DMatrix<f64>, PredictorError> {
        Ok(DMatrix::from_fn(2, n, |i, k| {
            let s = self.weather.at(t + k as f64 * step);
            if i == 0 {
                s.dry_bulb
            } else {
                s.ghi
            }
        }))
    }

    fn covers(&self, from: f64, to: f64) -> Result<(), PredictorError> {
        let w = &self.weather;
        if w.period.is_some() {
            return Ok(());
        }
        span_covers(w.time[0], w.time[w.time.len() - 1], from, to)
    }
}

/// A forecast given as a table: `time` (s, on the plant's clock), `Ta`,
/// `Isol`, linearly interpolated.
#[derive(Debug, Clone, PartialEq)]
pub struct Tabulated {
    /// s, on the plant's clock, increasing.
    pub time: Vec<f64>,
    /// Outdoor temperature, degC.
    pub ta: Vec<f64>,
    /// Global horizontal irradiance, W/m2.
    pub isol: Vec<f64>,
}

impl Tabulated {
    fn at(&self, t: f64) -> Result<(f64, f64), PredictorError> {
        self.covers(t, t)?;
        let i = self
            .time
            .partition_point(|&x| x <= t)
            .clamp(1, self.time.len() - 1);
        let (t0, t1) = (self.time[i - 1], self.time[i]);
        let f = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
        let lerp = |v: &[f64]| v[i - 1] + f * (v[i] - v[i - 1]);
        Ok((lerp(&self.ta), lerp(&self.isol)))
    }
}

impl Predictor for Tabulated {
    fn forecast(&mut self, t: f64, step: f64, n: usize) -> Result<DMatrix<f64>, PredictorError> {
        let mut d = DMatrix::zeros(2, n);
        for k in 0..n {
            let (ta, isol) = self.at(t + k as f64 * step)?;
            d[(0, k)] = ta;
            d[(1, k)] = isol;
        }
        Ok(d)
    }

    fn covers(&self, from: f64, to: f64) -> Result<(), PredictorError> {
        let (first, last) = match (self.time.first(), self.time.last()) {
            (Some(&a), Some(&b)) if self.time.len() >= 2 => (a, b),
            _ => {
                return Err(PredictorError::Source(
                    "the forecast has fewer than two rows".into(),
                ))
            }
        };
        span_covers(first, last, from, to)
    }
}

/// Whether a record from `first` to `last` holds `from..=to`.
fn span_covers(first: f64, last: f64, from: f64, to: f64) -> Result<(), PredictorError> {
    if first <= from && to <= last {
        Ok(())
    } else {
        Err(PredictorError::OutOfRange {
            from: first,
            to: last,
            wanted: if from < first { from } else { to },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_interpolates_and_refuses_what_it_does_not_cover() {
        let mut t = Tabulated {
            time: vec![0.0, 3600.0, 7200.0],
            ta: vec![0.0, 2.0, 4.0],
            isol: vec![0.0, 100.0, 0.0],
        };
        let d = t.forecast(1800.0, 1800.0, 3).unwrap();
        assert_eq!(
            d.row(0).iter().copied().collect::<Vec<_>>(),
            [1.0, 2.0, 3.0]
        );
        assert_eq!(
            d.row(1).iter().copied().collect::<Vec<_>>(),
            [50.0, 100.0, 50.0]
        );
        let e = t.forecast(3600.0, 3600.0, 3).unwrap_err();
        assert!(matches!(e, PredictorError::OutOfRange { wanted, .. } if wanted == 10_800.0));
    }
}
