//! One zone's identification data: the measured indoor temperature and the
//! named inputs, sampled regularly. Plain vectors: reading files is the CLI's job.

use chrono::{DateTime, NaiveDateTime};
use nalgebra::DMatrix;

/// What makes data unusable for a model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DataError {
    /// The model takes an input (`Ta`, `Isol`, `Q`, ...) the data lacks.
    #[error("input `{0}` is missing: the model needs it")]
    MissingInput(String),
    /// An input is NaN or infinite at one sample: only the measured
    /// temperature may have gaps (skipped Kalman updates).
    #[error("input `{name}` is not a number at sample {index}: inputs must be complete (only measurements may have gaps)")]
    InputGap {
        /// The input's name in the model (`Ta`, `Q`, ...).
        name: String,
        /// The sample, counted from 0 in the zone's data.
        index: usize,
    },
    /// Fewer measured samples than `2 k + 2` for `k` estimated parameters.
    #[error(
        "only {got} measured samples; at least {needed} are needed to estimate {params} parameters"
    )]
    TooShort {
        /// Measured (finite) samples in the data.
        got: usize,
        /// The least the estimator accepts.
        needed: usize,
        /// Parameters to estimate.
        params: usize,
    },
    /// The Kalman filter could not run (a singular innovation covariance).
    #[error("the Kalman filter failed: {0}")]
    Filter(#[from] crate::kalman::KalmanError),
}

/// The samples of one zone, as the estimator takes them: one measured
/// temperature and its inputs on a regular grid of `ts` seconds.
#[derive(Debug, Clone, PartialEq)]
pub struct ZoneData {
    /// Sampling time, s.
    pub ts: f64,
    /// Measured indoor temperature, degC; NaN where missing.
    pub y: Vec<f64>,
    /// Inputs by name (`Ta`, `Isol`, `Q` or `Thm`), each as long as `y`.
    pub inputs: Vec<(String, Vec<f64>)>,
}

impl ZoneData {
    /// The input `name`'s samples, if the data has it.
    pub fn input(&self, name: &str) -> Option<&[f64]> {
        self.inputs
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }

    /// The inputs `names` as rows of a matrix, one column per sample.
    pub fn input_matrix(&self, names: &[String]) -> Result<DMatrix<f64>, DataError> {
        let mut u = DMatrix::zeros(names.len(), self.y.len());
        for (row, name) in names.iter().enumerate() {
            let v = self
                .input(name)
                .ok_or_else(|| DataError::MissingInput(name.clone()))?;
            if let Some(index) = v.iter().position(|x| !x.is_finite()) {
                return Err(DataError::InputGap {
                    name: name.clone(),
                    index,
                });
            }
            u.row_mut(row).copy_from_slice(v);
        }
        Ok(u)
    }

    /// The number of samples, measured or not.
    pub fn len(&self) -> usize {
        self.y.len()
    }

    /// Whether there are no samples at all.
    pub fn is_empty(&self) -> bool {
        self.y.is_empty()
    }

    /// The number of samples with a measurement.
    pub fn n_measured(&self) -> usize {
        self.y.iter().filter(|y| y.is_finite()).count()
    }

    /// The samples `range`.
    pub fn slice(&self, range: std::ops::Range<usize>) -> ZoneData {
        ZoneData {
            ts: self.ts,
            y: self.y[range.clone()].to_vec(),
            inputs: self
                .inputs
                .iter()
                .map(|(n, v)| (n.clone(), v[range.clone()].to_vec()))
                .collect(),
        }
    }

    /// The names of inputs that never change: their parameters cannot be identified.
    pub fn constant_inputs(&self) -> Vec<String> {
        self.inputs
            .iter()
            .filter(|(_, v)| {
                let first = v.iter().copied().find(|x| x.is_finite());
                first.is_some_and(|f| v.iter().all(|x| !x.is_finite() || *x == f))
            })
            .map(|(n, _)| n.clone())
            .collect()
    }
}

/// Seconds since the Unix epoch of a record's timestamp: `2021-11-22 09:00:00`,
/// `2021-11-22T09:00` (fractional seconds allowed) or RFC 3339 with an offset;
/// without an offset, UTC. `None` for anything else. The CLI's and the Python
/// package's readers both take a `time` column's text through this.
pub fn parse_timestamp(s: &str) -> Option<f64> {
    if let Ok(t) = DateTime::parse_from_rfc3339(s) {
        return Some(t.timestamp_millis() as f64 / 1e3);
    }
    const FORMATS: [&str; 4] = [
        "%Y-%m-%d %H:%M:%S%.f",
        "%Y-%m-%dT%H:%M:%S%.f",
        "%Y-%m-%d %H:%M",
        "%Y-%m-%dT%H:%M",
    ];
    FORMATS.iter().find_map(|f| {
        NaiveDateTime::parse_from_str(s, f)
            .ok()
            .map(|t| t.and_utc().timestamp_millis() as f64 / 1e3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timestamps_parse_in_the_usual_forms() {
        let t0 = parse_timestamp("2021-11-22 09:00:00").unwrap();
        assert_eq!(parse_timestamp("2021-11-22T09:15:00").unwrap() - t0, 900.0);
        assert_eq!(parse_timestamp("2021-11-22 09:30").unwrap() - t0, 1800.0);
        assert_eq!(parse_timestamp("2021-11-22T10:00:00+01:00").unwrap(), t0);
        assert_eq!(parse_timestamp("2021-11-22 09:00:00.5").unwrap() - t0, 0.5);
        assert!(parse_timestamp("22/11/2021").is_none());
    }
}
