//! The predictor: the disturbances over the horizon, `Ta` (degC) and `Isol`
//! (global horizontal irradiance, W/m2: what `fsid excite` logs as `Isol`).
//! A perfect forecast reads the plant's own weather; a tabulated forecast
//! comes from a file; [`OpenMeteo`] fetches a web forecast for a latitude
//! and longitude.

use nalgebra::DMatrix;
use weather::Weather;

/// The disturbances every predictor gives, in this order.
pub const DISTURBANCES: [&str; 2] = ["Ta", "Isol"];

#[derive(Debug, thiserror::Error)]
pub enum PredictorError {
    #[error("the forecast covers {from} s to {to} s, but {wanted} s was asked: give a forecast that covers the run plus its horizon")]
    OutOfRange { from: f64, to: f64, wanted: f64 },
    #[error("{0}")]
    Source(String),
}

/// A predictor forecasts the disturbances ([`DISTURBANCES`]) at `t + k step`,
/// k = 0..n, one column per step.
pub trait Predictor {
    fn forecast(&mut self, t: f64, step: f64, n: usize) -> Result<DMatrix<f64>, PredictorError>;
    /// Whether it can forecast every time in `from..=to`.
    fn covers(&self, from: f64, to: f64) -> Result<(), PredictorError>;
}

/// The plant's own weather: a perfect forecast (the paper's).
pub struct PerfectForecast {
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
    pub time: Vec<f64>,
    pub ta: Vec<f64>,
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

/// A web forecast from an Open-Meteo-style API: hourly `temperature_2m`
/// and `shortwave_radiation` on Unix time (`timeformat=unixtime`), so it
/// serves plants whose clock is Unix time (a real building).
pub struct OpenMeteo {
    pub url: String,
    table: Tabulated,
}

/// Open-Meteo's public forecast endpoint.
pub const OPEN_METEO: &str = "https://api.open-meteo.com/v1/forecast";

impl OpenMeteo {
    pub fn url(base: &str, latitude: f64, longitude: f64) -> String {
        format!(
            "{base}?latitude={latitude}&longitude={longitude}\
             &hourly=temperature_2m,shortwave_radiation&timeformat=unixtime&forecast_days=3"
        )
    }

    /// Fetches the forecast now. Through the system's `curl`: one request an
    /// hour does not earn an HTTP and TLS stack in fsid's build.
    pub fn fetch(latitude: f64, longitude: f64) -> Result<Self, PredictorError> {
        if !(-90.0..=90.0).contains(&latitude) || !(-180.0..=180.0).contains(&longitude) {
            return Err(PredictorError::Source(format!(
                "latitude {latitude}, longitude {longitude}: expected degrees within +-90 and +-180"
            )));
        }
        let url = Self::url(OPEN_METEO, latitude, longitude);
        let out = std::process::Command::new("curl")
            .args(["--silent", "--show-error", "--fail", "--max-time", "20", &url])
            .output()
            .map_err(|e| PredictorError::Source(format!("cannot run curl to fetch the web forecast ({e}): install curl, or use a forecast file")))?;
        if !out.status.success() {
            let why = String::from_utf8_lossy(&out.stderr).trim().to_string();
            return Err(PredictorError::Source(format!(
                "cannot fetch the web forecast from {OPEN_METEO} ({why}): check the network, or use a forecast file"
            )));
        }
        let text = String::from_utf8_lossy(&out.stdout);
        Ok(Self {
            table: Self::parse(&text)?,
            url,
        })
    }

    /// Reads an API response.
    pub fn parse(json: &str) -> Result<Tabulated, PredictorError> {
        #[derive(serde::Deserialize)]
        struct Response {
            hourly: Hourly,
        }
        #[derive(serde::Deserialize)]
        struct Hourly {
            time: Vec<f64>,
            temperature_2m: Vec<Option<f64>>,
            shortwave_radiation: Vec<Option<f64>>,
        }
        let bad = |m: String| PredictorError::Source(format!("the web forecast: {m}"));
        let r: Response = serde_json::from_str(json).map_err(|e| bad(e.to_string()))?;
        let h = r.hourly;
        if h.temperature_2m.len() != h.time.len() || h.shortwave_radiation.len() != h.time.len() {
            return Err(bad("hourly columns of different lengths".into()));
        }
        // Radiation is the mean of the hour before its stamp: the mean of two
        // neighbouring hours is the value at the stamp between them.
        let n = h.time.len();
        let at_stamp = |i: usize| match (
            h.shortwave_radiation[i],
            h.shortwave_radiation.get(i + 1).copied().flatten(),
        ) {
            (Some(a), Some(b)) => Some(0.5 * (a + b)),
            (a, _) => a,
        };
        let (mut time, mut ta, mut isol) = (vec![], vec![], vec![]);
        for i in 0..n {
            // Missing hours (null) are left out and interpolated over.
            if let (Some(t), Some(s)) = (h.temperature_2m[i], at_stamp(i)) {
                time.push(h.time[i]);
                ta.push(t);
                isol.push(s);
            }
        }
        Ok(Tabulated { time, ta, isol })
    }
}

impl Predictor for OpenMeteo {
    fn forecast(&mut self, t: f64, step: f64, n: usize) -> Result<DMatrix<f64>, PredictorError> {
        self.table.forecast(t, step, n)
    }

    fn covers(&self, from: f64, to: f64) -> Result<(), PredictorError> {
        self.table.covers(from, to)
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

    /// A response recorded in the API's documented shape (tests/fixtures/open-meteo.json).
    #[test]
    fn a_recorded_web_forecast_is_read() {
        let json = include_str!("../tests/fixtures/open-meteo.json");
        let mut t = OpenMeteo::parse(json).unwrap();
        assert_eq!(t.time.len(), 71, "72 hours, one with a null left out");
        let d = t.forecast(t.time[0], 9.0 * 3600.0, 2).unwrap();
        assert_eq!(d[(0, 0)], 1.7);
        // At 9:00, between the hours ending at 9:00 (68.9) and at 10:00 (127.3).
        assert!((d[(1, 1)] - 98.1).abs() < 1e-9, "{}", d[(1, 1)]);
        // Hour 30 is null: interpolated between its neighbours.
        let t30 = t.forecast(t.time[0] + 30.0 * 3600.0, 3600.0, 1).unwrap()[(0, 0)];
        assert!((t30 - 0.5 * (1.4 + 2.1)).abs() < 1e-9, "{t30}");
    }

    #[test]
    fn a_broken_response_says_so() {
        let e = OpenMeteo::parse("{\"hourly\": {\"time\": [1]}}").unwrap_err();
        assert!(
            e.to_string().starts_with("the web forecast: missing field"),
            "{e}"
        );
    }
}
