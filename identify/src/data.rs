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

/// A cell of a `time` column that is neither seconds nor a timestamp, whichever
/// the column's first cell is.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("row {row}: `{cell}` is not a time (expected {expected})")]
pub struct TimeCellError {
    /// The row, counted from 1 below the header.
    pub row: usize,
    /// The cell as given.
    pub cell: String,
    /// What the column's first cell made the column.
    pub expected: &'static str,
}

/// A `time` column's cells in seconds: numbers, or timestamps
/// ([`parse_timestamp`]) when the first cell is not a number; `true` with
/// timestamps. The CLI's table reader and the Python fleet reader both.
pub fn parse_time_column<'a>(
    cells: impl IntoIterator<Item = &'a str>,
) -> Result<(Vec<f64>, bool), TimeCellError> {
    let mut cells = cells.into_iter().peekable();
    // An empty column counts as timestamps, as the CLI has always read it.
    let stamps = cells.peek().is_none_or(|c| c.parse::<f64>().is_err());
    let times = cells
        .enumerate()
        .map(|(row, s)| {
            let t = if stamps {
                parse_timestamp(s)
            } else {
                s.parse::<f64>().ok()
            };
            t.filter(|t| t.is_finite()).ok_or_else(|| TimeCellError {
                row: row + 1,
                cell: s.to_string(),
                expected: if stamps {
                    "an ISO 8601 timestamp such as 2021-11-22 09:00:00"
                } else {
                    "seconds"
                },
            })
        })
        .collect::<Result<_, _>>()?;
    Ok((times, stamps))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_time_column_is_seconds_or_timestamps_by_its_first_cell() {
        assert_eq!(
            parse_time_column(["0", "900"]).unwrap(),
            (vec![0.0, 900.0], false)
        );
        let (t, stamps) = parse_time_column(["2021-11-22 09:00", "2021-11-22 09:15"]).unwrap();
        assert!(stamps);
        assert_eq!(t[1] - t[0], 900.0);
        let e = parse_time_column(["0", "2021-11-22 09:15"]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "row 2: `2021-11-22 09:15` is not a time (expected seconds)"
        );
        assert_eq!(parse_time_column(["0", "inf"]).unwrap_err().row, 2);
    }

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
