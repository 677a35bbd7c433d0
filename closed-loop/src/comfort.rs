//! The comfort schedule: the bounds the MPC keeps each zone within, tighter
//! when people are in and looser at night and at weekends (the paper's
//! example). The defaults below; a TOML file changes any of them:
//!
//! ```toml
//! first_weekday = "monday"   # the weekday of day 0 (1 January of the weather year)
//! [weekday]                  # Monday to Friday, from..to hours of the day
//! from = 7.0
//! to = 22.0
//! low = 21.0
//! high = 24.0
//! [weekend]                  # Saturday and Sunday
//! from = 9.0
//! to = 23.0
//! low = 20.0
//! high = 25.0
//! [night]                    # every other hour
//! low = 17.0
//! high = 26.0
//! ```
//!
//! Or a CSV file (`.csv`) of bounds over time, each row's in force from its
//! time to the next row's, the last row's time the end of what the file
//! covers, such as `fsid energyplus comfort` makes
//! from a model's own thermostat schedule, holidays included:
//!
//! ```text
//! time,low,high          # s of the weather's year, degC, degC
//! 3715200,15.6,26.7
//! 3736800,21.0,24.0
//! ```

use serde::Deserialize;
use std::path::Path;

/// A period of the day with its own bounds (the weekday's or the weekend's occupied hours).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Period {
    /// Hours of the day the period starts and ends (0 to 24).
    pub from: f64,
    /// The hour it ends.
    pub to: f64,
    /// Bounds, degC.
    pub low: f64,
    /// The upper bound, degC.
    pub high: f64,
}

/// Bounds outside the periods (the night), degC.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bounds {
    /// The lower bound, degC.
    pub low: f64,
    /// The upper bound, degC.
    pub high: f64,
}

/// The bounds by time of the week; see the module's defaults.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ComfortSchedule {
    /// The weekday of day 0 (1 January of the weather's year).
    pub first_weekday: Weekday,
    /// Monday to Friday's occupied hours.
    pub weekday: Period,
    /// Saturday and Sunday's occupied hours.
    pub weekend: Period,
    /// Every other hour.
    pub night: Bounds,
    /// Bounds over time (a CSV comfort file): where set, the only bounds.
    #[serde(skip)]
    pub series: Option<std::sync::Arc<ComfortSeries>>,
}

/// Bounds over time: row `k`'s from `time[k]` to `time[k + 1]`.
#[derive(Debug, Clone, PartialEq)]
pub struct ComfortSeries {
    /// Each row's start, s, increasing.
    pub time: Vec<f64>,
    /// Lower bounds, degC.
    pub low: Vec<f64>,
    /// Upper bounds, degC.
    pub high: Vec<f64>,
}

impl ComfortSeries {
    /// The end of what the rows cover: the last row's time.
    pub fn end(&self) -> f64 {
        self.time[self.time.len() - 1]
    }

    /// The row in force at `t` (the first before the series, the last after it).
    fn row(&self, t: f64) -> usize {
        self.time.partition_point(|&s| s <= t).saturating_sub(1)
    }

    /// Parses a CSV comfort file's `text` (from `file`).
    fn parse(file: &str, text: &str) -> Result<Self, ComfortError> {
        let invalid = |line: usize, message: String| ComfortError::Invalid {
            file: file.into(),
            message: format!("line {line}: {message}"),
        };
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let header: Vec<String> = lines
            .next()
            .map(|(_, l)| l.split(',').map(|c| c.trim().to_lowercase()).collect())
            .unwrap_or_default();
        if header != ["time", "low", "high"] {
            return Err(invalid(
                1,
                "expected the header `time,low,high` (s, degC, degC)".into(),
            ));
        }
        let mut series = Self {
            time: vec![],
            low: vec![],
            high: vec![],
        };
        for (i, line) in lines {
            let values: Vec<f64> = line
                .split(',')
                .map(|v| v.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| {
                    invalid(
                        i + 1,
                        format!("`{line}`: expected three numbers, time,low,high"),
                    )
                })?;
            let [t, low, high] = values[..] else {
                return Err(invalid(
                    i + 1,
                    format!("`{line}`: expected three numbers, time,low,high"),
                ));
            };
            let room = MIN_COMFORT..=MAX_COMFORT;
            if !(t.is_finite() && room.contains(&low) && room.contains(&high) && low <= high) {
                return Err(invalid(
                    i + 1,
                    format!("`{line}`: expected a finite time and {MIN_COMFORT} <= low <= high <= {MAX_COMFORT} degC"),
                ));
            }
            if series.time.last().is_some_and(|&last| t <= last) {
                return Err(invalid(
                    i + 1,
                    format!("time {t}: expected times that increase"),
                ));
            }
            series.time.push(t);
            series.low.push(low);
            series.high.push(high);
        }
        if series.time.is_empty() {
            return Err(invalid(2, "no rows: expected time,low,high rows".into()));
        }
        Ok(series)
    }
}

/// A day of the week.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Weekday {
    /// Monday.
    Monday,
    /// Tuesday.
    Tuesday,
    /// Wednesday.
    Wednesday,
    /// Thursday.
    Thursday,
    /// Friday.
    Friday,
    /// Saturday.
    Saturday,
    /// Sunday.
    Sunday,
}

impl Default for ComfortSchedule {
    fn default() -> Self {
        Self {
            first_weekday: Weekday::Monday,
            weekday: Period {
                from: 7.0,
                to: 22.0,
                low: 21.0,
                high: 24.0,
            },
            weekend: Period {
                from: 9.0,
                to: 23.0,
                low: 20.0,
                high: 25.0,
            },
            night: Bounds {
                low: 17.0,
                high: 26.0,
            },
            series: None,
        }
    }
}

/// The coldest comfort bound, degC: below it no room is comfortable (nor a
/// number a thermometer shows: -300 degC is below absolute zero).
pub const MIN_COMFORT: f64 = -50.0;
/// The warmest comfort bound, degC.
pub const MAX_COMFORT: f64 = 100.0;

/// A comfort file as written: every key optional, each missing one the default's.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ComfortFile {
    first_weekday: Option<Weekday>,
    weekday: Option<PeriodFile>,
    weekend: Option<PeriodFile>,
    night: Option<BoundsFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PeriodFile {
    from: Option<f64>,
    to: Option<f64>,
    low: Option<f64>,
    high: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BoundsFile {
    low: Option<f64>,
    high: Option<f64>,
}

impl ComfortFile {
    /// The schedule with the file's keys over `d`'s.
    fn over(self, d: ComfortSchedule) -> ComfortSchedule {
        let period = |f: Option<PeriodFile>, d: Period| match f {
            None => d,
            Some(f) => Period {
                from: f.from.unwrap_or(d.from),
                to: f.to.unwrap_or(d.to),
                low: f.low.unwrap_or(d.low),
                high: f.high.unwrap_or(d.high),
            },
        };
        let night = match self.night {
            None => d.night,
            Some(f) => Bounds {
                low: f.low.unwrap_or(d.night.low),
                high: f.high.unwrap_or(d.night.high),
            },
        };
        ComfortSchedule {
            first_weekday: self.first_weekday.unwrap_or(d.first_weekday),
            weekday: period(self.weekday, d.weekday),
            weekend: period(self.weekend, d.weekend),
            night,
            series: None,
        }
    }
}

/// A TOML error as one line: the line number and the line it is on (which
/// names the key), then what was wrong.
fn located(text: &str, e: &toml::de::Error) -> String {
    let message = e.message().replace("f64", "a number");
    let Some(span) = e.span() else {
        return message;
    };
    let start = span.start.min(text.len());
    let line = text[..start].matches('\n').count() + 1;
    let content = text.lines().nth(line - 1).unwrap_or("").trim();
    format!("line {line} (`{content}`): {message}")
}

/// A comfort file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ComfortError {
    /// The file cannot be read.
    #[error("{file}: cannot read it ({source})")]
    Read {
        /// The file's path.
        file: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// Not TOML, or not the tables above.
    #[error("{file}: {message}")]
    Invalid {
        /// The file's path.
        file: String,
        /// What the TOML parser says.
        message: String,
    },
    /// A lower bound above its upper bound.
    #[error("{file}: [{key}] low = {low} is above high = {high}: expected low <= high, in degC")]
    Bounds {
        /// The file's path.
        file: String,
        /// The table (`weekday`, `weekend`, `night`).
        key: &'static str,
        /// Its lower bound, degC.
        low: f64,
        /// Its upper bound, degC.
        high: f64,
    },
    /// A bound past any room's temperature (or not a number).
    #[error("{file}: [{key}] low = {low}, high = {high}: expected both from {MIN_COMFORT} to {MAX_COMFORT} degC")]
    OutOfRange {
        /// The file's path.
        file: String,
        /// The table (`weekday`, `weekend`, `night`).
        key: &'static str,
        /// Its lower bound, degC.
        low: f64,
        /// Its upper bound, degC.
        high: f64,
    },
    /// A period's hours outside 0 <= from <= to <= 24.
    #[error("{file}: [{key}] from = {from} to = {to}: expected hours with 0 <= from <= to <= 24")]
    Hours {
        /// The file's path.
        file: String,
        /// The table (`weekday`, `weekend`).
        key: &'static str,
        /// The hour it starts.
        from: f64,
        /// The hour it ends.
        to: f64,
    },
}

impl ComfortSchedule {
    /// Reads and checks the comfort file at `path`.
    pub fn read(path: &Path) -> Result<Self, ComfortError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ComfortError::Read {
            file: file.clone(),
            source,
        })?;
        if path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
        {
            let series = ComfortSeries::parse(&file, &text)?;
            return Ok(Self {
                series: Some(std::sync::Arc::new(series)),
                ..Self::default()
            });
        }
        Self::parse(&file, &text)
    }

    /// Whether the bounds are known over `from..to` (a CSV file's rows
    /// cover it; a weekly schedule covers every time); else what is not.
    pub fn covers(&self, from: f64, to: f64) -> Result<(), String> {
        let Some(s) = &self.series else {
            return Ok(());
        };
        if s.time[0] > from || s.end() < to {
            return Err(format!(
                "the comfort bounds run from t = {} s to t = {} s, but the run and its horizon need them from t = {from} s to t = {to} s",
                s.time[0],
                s.end()
            ));
        }
        Ok(())
    }

    /// Parses and checks `text` (from `file`); every bound within
    /// [`MIN_COMFORT`]..=[`MAX_COMFORT`] degC.
    pub fn parse(file: &str, text: &str) -> Result<Self, ComfortError> {
        let invalid = |message: String| ComfortError::Invalid {
            file: file.into(),
            message,
        };
        let f: ComfortFile = toml::from_str(text).map_err(|e| invalid(located(text, &e)))?;
        let s = f.over(Self::default());
        s.check(file)?;
        Ok(s)
    }

    fn check(&self, file: &str) -> Result<(), ComfortError> {
        let bounds = [
            ("weekday", self.weekday.low, self.weekday.high),
            ("weekend", self.weekend.low, self.weekend.high),
            ("night", self.night.low, self.night.high),
        ];
        for (key, low, high) in bounds {
            let room = MIN_COMFORT..=MAX_COMFORT;
            if !(room.contains(&low) && room.contains(&high)) {
                return Err(ComfortError::OutOfRange {
                    file: file.into(),
                    key,
                    low,
                    high,
                });
            }
            if low > high {
                return Err(ComfortError::Bounds {
                    file: file.into(),
                    key,
                    low,
                    high,
                });
            }
        }
        for (key, p) in [("weekday", &self.weekday), ("weekend", &self.weekend)] {
            if !(0.0 <= p.from && p.from <= p.to && p.to <= 24.0) {
                return Err(ComfortError::Hours {
                    file: file.into(),
                    key,
                    from: p.from,
                    to: p.to,
                });
            }
        }
        Ok(())
    }

    /// The bounds outside occupied hours: the night's, or a CSV file's
    /// loosest (its lowest low and highest high), for a report that tells
    /// occupied hours from the others.
    pub fn unoccupied(&self) -> (f64, f64) {
        match &self.series {
            Some(s) => (
                s.low.iter().copied().fold(f64::INFINITY, f64::min),
                s.high.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            ),
            None => (self.night.low, self.night.high),
        }
    }

    /// The (low, high) bounds at time `t`, s after midnight of day 0.
    pub fn at(&self, t: f64) -> (f64, f64) {
        if let Some(s) = &self.series {
            let k = s.row(t);
            return (s.low[k], s.high[k]);
        }
        let day = (t / 86_400.0).floor();
        let hour = (t - day * 86_400.0) / 3600.0;
        let period = self.period(day);
        if period.from <= hour && hour < period.to {
            (period.low, period.high)
        } else {
            (self.night.low, self.night.high)
        }
    }

    /// The occupied period of day `day` (0 = 1 January of the weather year).
    fn period(&self, day: f64) -> &Period {
        let weekday = (day as i64 + self.first_weekday as i64).rem_euclid(7);
        if weekday >= 5 {
            &self.weekend
        } else {
            &self.weekday
        }
    }

    /// The most restrictive bounds over `(t0, t1]`: the highest lower bound
    /// and the lowest upper bound in force at any time of it. A state at
    /// `t1` that keeps these kept the bound that came into force during the
    /// interval, such as 21 degC from 7:00 for the hour 6:00-7:00.
    pub fn strictest(&self, t0: f64, t1: f64) -> (f64, f64) {
        let (mut low, mut high) = self.at(t0);
        if let Some(s) = &self.series {
            for k in s.row(t0)..s.time.len() {
                if s.time[k] > t1 {
                    break;
                }
                low = low.max(s.low[k]);
                high = high.min(s.high[k]);
            }
            return (low, high);
        }
        let (first, last) = ((t0 / 86_400.0).floor(), (t1 / 86_400.0).floor());
        let mut day = first;
        while day <= last {
            let p = self.period(day);
            for hour in [0.0, p.from, p.to] {
                let b = day * 86_400.0 + hour * 3600.0;
                if t0 < b && b <= t1 {
                    let (l, h) = self.at(b);
                    low = low.max(l);
                    high = high.min(h);
                }
            }
            day += 1.0;
        }
        // The value at t1 itself when it is no breakpoint is that of (t0, t1) already.
        (low, high)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_is_optional_and_a_bad_value_names_its_line() {
        let s = ComfortSchedule::parse("c.toml", "[weekday]\nlow = 19\n").unwrap();
        let d = ComfortSchedule::default();
        assert_eq!(s.weekday.low, 19.0);
        assert_eq!(
            (s.weekday.from, s.weekday.high),
            (d.weekday.from, d.weekday.high)
        );
        assert_eq!((s.weekend.clone(), s.night.clone()), (d.weekend, d.night));
        let e = ComfortSchedule::parse("c.toml", "[night]\nhigh = 27\n\n[weekday]\nlow = \"x\"\n")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("c.toml: line 5 (`low = \"x\"`): "), "{e}");
        assert!(e.contains("expected a number") && !e.contains('\n'), "{e}");
        let e = ComfortSchedule::parse("c.toml", "[weekday]\nlo = 19\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("line 2") && e.contains("unknown field `lo`"),
            "{e}"
        );
    }

    #[test]
    fn weekdays_weekends_and_nights() {
        let s = ComfortSchedule::default();
        let h = 3600.0;
        assert_eq!(s.at(8.0 * h), (21.0, 24.0), "Monday 8:00");
        assert_eq!(s.at(6.5 * h), (17.0, 26.0), "Monday 6:30");
        assert_eq!(s.at(22.0 * h), (17.0, 26.0), "Monday 22:00");
        assert_eq!(
            s.at(5.0 * 86_400.0 + 8.0 * h),
            (17.0, 26.0),
            "Saturday 8:00"
        );
        assert_eq!(
            s.at(6.0 * 86_400.0 + 10.0 * h),
            (20.0, 25.0),
            "Sunday 10:00"
        );
        assert_eq!(s.at(7.0 * 86_400.0 + 8.0 * h), (21.0, 24.0), "Monday again");
    }

    /// By hand from the default schedule: the step before 7:00 must reach
    /// the day's 21 degC; the last occupied hour keeps it to its end, not
    /// the 17 degC night bound that starts at 22:00.
    #[test]
    fn the_strictest_bound_over_an_interval() {
        let s = ComfortSchedule::default();
        let h = 3600.0;
        assert_eq!(s.strictest(6.0 * h, 7.0 * h), (21.0, 24.0), "Monday 6-7");
        assert_eq!(
            s.strictest(21.0 * h, 22.0 * h),
            (21.0, 24.0),
            "Monday 21-22"
        );
        assert_eq!(
            s.strictest(22.0 * h, 23.0 * h),
            (17.0, 26.0),
            "Monday 22-23"
        );
        assert_eq!(s.strictest(2.0 * h, 3.0 * h), (17.0, 26.0), "Monday 2-3");
        assert_eq!(
            s.strictest(6.0 * h, 6.5 * h),
            (17.0, 26.0),
            "Monday 6:00-6:30"
        );
        // Friday 23:00 to Saturday 10:00 crosses midnight and the weekend's 9:00.
        let friday = 4.0 * 86_400.0;
        assert_eq!(
            s.strictest(friday + 23.0 * h, friday + 34.0 * h),
            (20.0, 25.0)
        );
        // Sunday 22:30-23:30: the weekend's 20-25 until 23:00, then the night.
        let sunday = 6.0 * 86_400.0;
        assert_eq!(
            s.strictest(sunday + 22.5 * h, sunday + 23.5 * h),
            (20.0, 25.0)
        );
    }

    #[test]
    fn a_file_changes_what_it_names() {
        let s = ComfortSchedule::parse(
            "c.toml",
            "first_weekday = \"saturday\"\n[night]\nlow = 15.0\nhigh = 28.0\n",
        )
        .unwrap();
        assert_eq!(s.at(8.0 * 3600.0), (15.0, 28.0), "day 0 is a Saturday");
        assert_eq!(s.at(2.0 * 86_400.0 + 8.0 * 3600.0), (21.0, 24.0), "Monday");
    }

    /// Rows by hand: each in force from its time to the next's.
    #[test]
    fn a_csv_file_gives_bounds_over_time() {
        let text = "time,low,high\n0,15.6,30\n600,21,24\n1200,15.6,30\n";
        let s = ComfortSchedule {
            series: Some(std::sync::Arc::new(
                ComfortSeries::parse("c.csv", text).unwrap(),
            )),
            ..Default::default()
        };
        assert_eq!(s.at(599.0), (15.6, 30.0));
        assert_eq!(s.at(600.0), (21.0, 24.0));
        assert_eq!(s.at(1700.0), (15.6, 30.0));
        // 0..600 must reach the 21 degC that comes into force at 600.
        assert_eq!(s.strictest(0.0, 600.0), (21.0, 24.0));
        assert_eq!(s.strictest(1200.0, 1800.0), (15.6, 30.0));
        assert_eq!(s.unoccupied(), (15.6, 30.0));
        assert!(s.covers(0.0, 1200.0).is_ok());
        assert!(s.covers(0.0, 1201.0).unwrap_err().contains("to t = 1200 s"));
        let e = ComfortSeries::parse("c.csv", "time,low,high\n0,15,30\n0,21,24\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "c.csv: line 3: time 0: expected times that increase"
        );
        let e = ComfortSeries::parse("c.csv", "time,lo,high\n").unwrap_err();
        assert!(
            e.to_string()
                .starts_with("c.csv: line 1: expected the header"),
            "{e}"
        );
        let e = ComfortSeries::parse("c.csv", "time,low,high\n0,25,20\n").unwrap_err();
        assert!(e.to_string().contains("line 2: `0,25,20`"), "{e}");
    }

    #[test]
    fn bad_files_name_the_key() {
        let e = ComfortSchedule::parse("c.toml", "[night]\nlow = 22.0\nhigh = 18.0\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "c.toml: [night] low = 22 is above high = 18: expected low <= high, in degC"
        );
        let e = ComfortSchedule::parse("c.toml", "[nite]\nlow = 1.0\n").unwrap_err();
        assert!(
            e.to_string()
                .starts_with("c.toml: line 1 (`[nite]`): unknown field `nite`"),
            "{e}"
        );
    }
}
