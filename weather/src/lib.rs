//! `weather`: the climate a building sees, read from the files users have
//! (Modelica `.mos` / IDEAS `.TMY` tables, EPW, NREL TMY3 CSV, plain CSV) into
//! one [`Weather`] type, interpolated at any time and wrapping around the
//! year; and the sun ([`solar`]): its position and the irradiance on tilted
//! surfaces. The emulator and the MPC's predictor both read weather here.
//!
//! Time is in seconds since 1 January 00:00 of the file's year, in the file's
//! local standard time (as in the `.mos` tables). Hourly values stand at the
//! end of their hour, as EPW and TMY3 define them.

#![warn(missing_docs)]

pub mod solar;

mod csv;
mod epw;
mod modelica;
mod tmy3;

use std::path::Path;

/// Where a weather file was measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Location {
    /// The station's name, as the file gives it.
    pub name: String,
    /// Degrees north.
    pub latitude: f64,
    /// Degrees east.
    pub longitude: f64,
    /// Hours ahead of UTC of the file's standard time.
    pub time_zone: f64,
    /// Metres.
    pub elevation: f64,
}

/// One instant of weather.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Dry-bulb temperature, degC.
    pub dry_bulb: f64,
    /// Global horizontal irradiance, W/m2.
    pub ghi: f64,
    /// Direct normal irradiance, W/m2.
    pub dni: f64,
    /// Diffuse horizontal irradiance, W/m2.
    pub dhi: f64,
    /// m/s.
    pub wind_speed: f64,
    /// Degrees from north, clockwise, in [0, 360).
    pub wind_direction: f64,
    /// Effective sky temperature for long-wave exchange, degC.
    pub sky_temperature: f64,
}

/// A weather record: samples at increasing times, interpolated linearly.
#[derive(Debug, Clone, PartialEq)]
pub struct Weather {
    /// Where it was measured.
    pub location: Location,
    /// Seconds since 1 January 00:00, local standard time.
    pub time: Vec<f64>,
    /// The values at each `time`.
    pub samples: Vec<Sample>,
    /// The length of the year the record wraps around, s (365 days), if it covers one.
    pub period: Option<f64>,
}

/// Why a weather file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum WeatherError {
    /// The file cannot be read. The OS error is in the message, not a
    /// `source` (which anyhow would print twice).
    #[error("{file}: cannot read: {error}")]
    Io {
        /// The file's path.
        file: String,
        /// The OS error.
        error: std::io::Error,
    },
    /// A line that does not parse.
    #[error("{file}: line {line}: {what}")]
    Format {
        /// The file's path.
        file: String,
        /// The line, 1-based.
        line: usize,
        /// What is wrong with it.
        what: String,
    },
    /// A column fsid needs holds no valid value.
    #[error("{file}: column `{column}` has no valid value; fsid needs it")]
    Empty {
        /// The file's path.
        file: String,
        /// The column's name.
        column: String,
    },
}

/// 365 days: typical-year files wrap around it.
pub const YEAR: f64 = 365.0 * 86_400.0;

impl Weather {
    /// Read a weather file, by its extension: `.mos`, `.tmy` or `.txt` (Modelica
    /// tables), `.epw`, `.csv` (NREL TMY3 when its second line is the TMY3
    /// header, else plain CSV: see [`csv`]).
    pub fn read(path: &Path) -> Result<Weather, WeatherError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|error| WeatherError::Io {
            file: file.clone(),
            error,
        })?;
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        Weather::parse(&file, &ext, &text)
    }

    /// Parse weather text in the format of the file extension `ext` (as [`Weather::read`]);
    /// `file` names it in errors.
    pub fn parse(file: &str, ext: &str, text: &str) -> Result<Weather, WeatherError> {
        match ext {
            "epw" => epw::parse(file, text),
            "csv" if tmy3::looks_like(text) => tmy3::parse(file, text),
            "csv" => csv::parse(file, text),
            _ => modelica::parse(file, text),
        }
    }

    /// The weather at time `t` (s since 1 January), linearly interpolated,
    /// wrapping around the year when the record covers one.
    pub fn at(&self, t: f64) -> Sample {
        let t = match self.period {
            Some(p) => t.rem_euclid(p),
            None => t,
        };
        let n = self.time.len();
        let k = self.time.partition_point(|&x| x <= t);
        let (i, j, w) = if k == 0 || k == n {
            // Before the first or after the last sample: across the wrap, or held.
            match self.period {
                Some(p) => {
                    let (t0, t1) = (self.time[n - 1], self.time[0] + p);
                    let tt = if t < self.time[0] { t + p } else { t };
                    (n - 1, 0, (tt - t0) / (t1 - t0))
                }
                None if k == 0 => (0, 0, 0.0),
                None => (n - 1, n - 1, 0.0),
            }
        } else {
            let (t0, t1) = (self.time[k - 1], self.time[k]);
            (k - 1, k, (t - t0) / (t1 - t0))
        };
        lerp(&self.samples[i], &self.samples[j], w)
    }
}

impl Weather {
    /// The first time of `from..=to` the file does not hold, if any: a file
    /// of a whole year wraps around and holds every time; a shorter one only
    /// its own span (beyond it [`Weather::at`] would hold the last value).
    pub fn first_uncovered(&self, from: f64, to: f64) -> Option<f64> {
        if self.period.is_some() {
            return None;
        }
        let (first, last) = (*self.time.first()?, *self.time.last()?);
        if from < first {
            Some(from)
        } else if to > last {
            Some(last.max(from))
        } else {
            None
        }
    }
}

fn lerp(a: &Sample, b: &Sample, w: f64) -> Sample {
    let f = |x: f64, y: f64| x + w * (y - x);
    // Directions interpolate the short way round.
    let mut d = b.wind_direction - a.wind_direction;
    if d > 180.0 {
        d -= 360.0;
    } else if d < -180.0 {
        d += 360.0;
    }
    Sample {
        dry_bulb: f(a.dry_bulb, b.dry_bulb),
        ghi: f(a.ghi, b.ghi),
        dni: f(a.dni, b.dni),
        dhi: f(a.dhi, b.dhi),
        wind_speed: f(a.wind_speed, b.wind_speed),
        wind_direction: (a.wind_direction + w * d).rem_euclid(360.0),
        sky_temperature: f(a.sky_temperature, b.sky_temperature),
    }
}

/// Stefan-Boltzmann constant, W/(m2 K4).
pub const SIGMA: f64 = 5.670_374_419e-8;

/// The sky temperature (degC) whose black-body emission is the horizontal infrared (W/m2).
pub fn sky_from_infrared(ir: f64) -> f64 {
    (ir / SIGMA).powf(0.25) - 273.15
}

/// Without measured infrared: the sky emissivity of Walton (1983), as
/// EnergyPlus and Modelica Buildings use it, from dry bulb, dew point (degC)
/// and opaque sky cover (tenths): `T_sky = eps^(1/4) T_db`.
pub fn sky_from_cover(dry_bulb: f64, dew_point: f64, cover_tenths: f64) -> f64 {
    let n = cover_tenths.clamp(0.0, 10.0);
    let tdp = dew_point + 273.15;
    let eps = (0.787 + 0.764 * (tdp / 273.15).ln())
        * (1.0 + 0.0224 * n - 0.0035 * n * n + 0.00028 * n * n * n);
    eps.clamp(0.0, 1.0).powf(0.25) * (dry_bulb + 273.15) - 273.15
}

/// Column values with missing entries (`None`) filled by the documented rule:
/// linear interpolation in time between the nearest valid neighbours, across
/// the year's wrap. An all-missing column is an error.
fn fill_missing(
    file: &str,
    column: &str,
    time: &[f64],
    values: Vec<Option<f64>>,
    period: Option<f64>,
) -> Result<Vec<f64>, WeatherError> {
    let valid: Vec<usize> = (0..values.len()).filter(|&i| values[i].is_some()).collect();
    if valid.is_empty() {
        return Err(WeatherError::Empty {
            file: file.to_string(),
            column: column.to_string(),
        });
    }
    let n = values.len();
    let v = |i: usize| values[i].expect("valid index");
    Ok((0..n)
        .map(|i| {
            if let Some(x) = values[i] {
                return x;
            }
            let k = valid.partition_point(|&j| j < i);
            let (before, after) = match (k, period) {
                (0, None) => return v(valid[0]),
                (k, None) if k == valid.len() => return v(valid[k - 1]),
                (0, Some(_)) => (valid[valid.len() - 1], valid[0]),
                (k, Some(_)) if k == valid.len() => (valid[k - 1], valid[0]),
                (k, _) => (valid[k - 1], valid[k]),
            };
            let p = period.unwrap_or(0.0);
            let t0 = if before > i {
                time[before] - p
            } else {
                time[before]
            };
            let t1 = if after < i {
                time[after] + p
            } else {
                time[after]
            };
            if t1 == t0 {
                return v(before);
            }
            v(before) + (time[i] - t0) / (t1 - t0) * (v(after) - v(before))
        })
        .collect())
}

/// The period of a record: a year when it spans at least 364 days.
fn period_of(time: &[f64]) -> Option<f64> {
    let span = time.last().copied().unwrap_or(0.0) - time.first().copied().unwrap_or(0.0);
    (span >= 364.0 * 86_400.0).then_some(YEAR)
}

/// A `LOCATION` line (EPW and `.mos`): `LOCATION,city,state,country,source,WMO,lat,lon,tz,elevation`.
fn parse_location(file: &str, line_no: usize, line: &str) -> Result<Location, WeatherError> {
    let f: Vec<&str> = line.split(',').map(str::trim).collect();
    let number = |i: usize, what: &str| -> Result<f64, WeatherError> {
        f.get(i)
            .and_then(|s| s.parse::<f64>().ok())
            .ok_or_else(|| WeatherError::Format {
                file: file.to_string(),
                line: line_no,
                what: format!("LOCATION: field {} ({what}) is not a number", i + 1),
            })
    };
    Ok(Location {
        name: f.get(1).copied().unwrap_or_default().to_string(),
        latitude: number(6, "latitude")?,
        longitude: number(7, "longitude")?,
        time_zone: number(8, "time zone")?,
        elevation: number(9, "elevation")?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_values_interpolate_across_the_wrap() {
        let time = vec![0.0, 1.0, 2.0, 3.0];
        let v = fill_missing(
            "f",
            "c",
            &time,
            vec![None, Some(2.0), None, Some(4.0)],
            Some(4.0),
        )
        .unwrap();
        // Sample 0 lies between 3 (value 4) and 1 (value 2), one step from each.
        assert_eq!(v, [3.0, 2.0, 3.0, 4.0]);
        assert!(fill_missing("f", "c", &time, vec![None; 4], None).is_err());
    }

    #[test]
    fn sky_temperature_of_a_black_body_sky() {
        let ir = SIGMA * 263.15f64.powi(4);
        assert!((sky_from_infrared(ir) + 10.0).abs() < 1e-9);
        // An overcast sky (10 tenths) is warmer than a clear one.
        assert!(sky_from_cover(5.0, 2.0, 10.0) > sky_from_cover(5.0, 2.0, 0.0));
        assert!(sky_from_cover(5.0, 2.0, 0.0) < 5.0);
    }

    /// Plain CSV: a 9999 code, a NaN and an empty cell are all missing, filled
    /// between their neighbours (here halfway), never read as 9999 degC.
    #[test]
    fn plain_csv_missing_codes_are_missing() {
        let text = "time,Ta,GHI,DNI,DHI,T_sky\n\
                    0,2,0,0,0,-10\n\
                    3600,9999,99999,0,0,NaN\n\
                    7200,4,100,0,,-6\n";
        let w = Weather::parse("w.csv", "csv", text).unwrap();
        assert_eq!(w.samples[1].dry_bulb, 3.0);
        assert_eq!(w.samples[1].ghi, 50.0);
        assert_eq!(w.samples[1].sky_temperature, -8.0);
        assert_eq!(w.samples[2].dhi, 0.0);
    }

    /// A file of two hours covers those two hours only; a year wraps.
    #[test]
    fn a_short_file_says_where_it_stops() {
        let text = "time,Ta,GHI,DNI,DHI,T_sky\n0,2,0,0,0,-10\n7200,4,100,0,0,-6\n";
        let w = Weather::parse("w.csv", "csv", text).unwrap();
        assert_eq!(w.first_uncovered(0.0, 7200.0), None);
        assert_eq!(w.first_uncovered(0.0, 9000.0), Some(7200.0));
        assert_eq!(w.first_uncovered(-3600.0, 3600.0), Some(-3600.0));
        let year = Weather {
            period: Some(YEAR),
            ..w
        };
        assert_eq!(year.first_uncovered(-1e6, 1e9), None);
    }
}
