//! The predictor: the disturbances over the horizon, `Ta` (degC) and `Isol`
//! (global horizontal irradiance, W/m2: what `fsid excite` logs as `Isol`).
//! A perfect forecast reads the plant's own weather; a tabulated forecast
//! comes from a file. [`WithGains`] adds the model's gains inputs below them:
//! a learned profile's signals (known functions of time), and measured
//! gains `Qg_<zone>` from a table or from their own learned profile.

use identify::gains::{GainsSpec, ZoneProfile};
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
    /// The rows of [`Predictor::forecast`], by the model input each feeds.
    fn names(&self) -> Vec<String> {
        DISTURBANCES.iter().map(|d| d.to_string()).collect()
    }
}

/// Where one gains input's forecast comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum GainsSource {
    /// A signal of the learned profile ([`identify::gains`]), exact at any time.
    Signal(GainsSpec),
    /// Measured gains forecast by their learned profile (model.json's
    /// `measured_gains_profile`), W.
    Profile(GainsSpec, ZoneProfile),
    /// Nothing: a profile's signal left out of the forecast (`deploy-mpc
    /// --gains mean` keeps the profile's constant alone).
    Zero,
    /// Measured gains from a table (`--gains FILE`), W, linearly interpolated.
    Table {
        /// s, on the plant's clock, increasing.
        time: Vec<f64>,
        /// W.
        values: Vec<f64>,
    },
}

impl GainsSource {
    fn at(&self, t: f64, name: &str) -> f64 {
        match self {
            GainsSource::Signal(spec) => spec.value(name, t),
            GainsSource::Zero => 0.0,
            GainsSource::Profile(spec, p) => p.at(spec, t),
            GainsSource::Table { time, values } => {
                let i = time.partition_point(|&x| x <= t).clamp(1, time.len() - 1);
                let (t0, t1) = (time[i - 1], time[i]);
                let f = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
                values[i - 1] + f * (values[i] - values[i - 1])
            }
        }
    }
}

/// The model's gains inputs, each by name with its source: the rows a
/// [`WithGains`] predictor adds.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GainsInputs {
    /// `(model input, source)`, in the order the forecast gives them.
    pub rows: Vec<(String, GainsSource)>,
}

/// A weather predictor with the model's gains inputs below its rows.
pub struct WithGains {
    /// The weather's forecast (`Ta`, `Isol`).
    pub weather: Box<dyn Predictor>,
    /// The gains rows.
    pub gains: GainsInputs,
}

impl Predictor for WithGains {
    fn forecast(&mut self, t: f64, step: f64, n: usize) -> Result<DMatrix<f64>, PredictorError> {
        let w = self.weather.forecast(t, step, n)?;
        let rows = self.gains.rows.len();
        Ok(DMatrix::from_fn(w.nrows() + rows, n, |i, k| {
            if i < w.nrows() {
                w[(i, k)]
            } else {
                let (name, source) = &self.gains.rows[i - w.nrows()];
                source.at(t + k as f64 * step, name)
            }
        }))
    }

    fn covers(&self, from: f64, to: f64) -> Result<(), PredictorError> {
        self.weather.covers(from, to)?;
        for (name, source) in &self.gains.rows {
            if let GainsSource::Table { time, .. } = source {
                let (first, last) = (time[0], time[time.len() - 1]);
                span_covers(first, last, from, to)
                    .map_err(|e| PredictorError::Source(format!("column {name}: {e}")))?;
            }
        }
        Ok(())
    }

    fn names(&self) -> Vec<String> {
        let mut names = self.weather.names();
        names.extend(self.gains.rows.iter().map(|(n, _)| n.clone()));
        names
    }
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
