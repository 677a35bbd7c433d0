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

use serde::Deserialize;
use std::path::Path;

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Period {
    /// Hours of the day the period starts and ends (0 to 24).
    pub from: f64,
    pub to: f64,
    /// Bounds, degC.
    pub low: f64,
    pub high: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bounds {
    pub low: f64,
    pub high: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ComfortSchedule {
    pub first_weekday: Weekday,
    pub weekday: Period,
    pub weekend: Period,
    pub night: Bounds,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Weekday {
    Monday,
    Tuesday,
    Wednesday,
    Thursday,
    Friday,
    Saturday,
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
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ComfortError {
    #[error("{file}: {message}")]
    Invalid { file: String, message: String },
}

impl ComfortSchedule {
    pub fn read(path: &Path) -> Result<Self, ComfortError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ComfortError::Invalid {
            file: file.clone(),
            message: format!("cannot read it ({e})"),
        })?;
        Self::parse(&file, &text)
    }

    pub fn parse(file: &str, text: &str) -> Result<Self, ComfortError> {
        let invalid = |message: String| ComfortError::Invalid {
            file: file.into(),
            message,
        };
        let s: ComfortSchedule =
            toml::from_str(text).map_err(|e| invalid(e.message().to_string()))?;
        s.check().map_err(invalid)?;
        Ok(s)
    }

    fn check(&self) -> Result<(), String> {
        let bounds = [
            ("weekday", self.weekday.low, self.weekday.high),
            ("weekend", self.weekend.low, self.weekend.high),
            ("night", self.night.low, self.night.high),
        ];
        for (key, low, high) in bounds {
            if !(low.is_finite() && high.is_finite() && low <= high) {
                return Err(format!(
                    "[{key}] low = {low} is above high = {high}: expected low <= high, in degC"
                ));
            }
        }
        for (key, p) in [("weekday", &self.weekday), ("weekend", &self.weekend)] {
            if !(0.0 <= p.from && p.from <= p.to && p.to <= 24.0) {
                return Err(format!(
                    "[{key}] from = {} to = {}: expected hours with 0 <= from <= to <= 24",
                    p.from, p.to
                ));
            }
        }
        Ok(())
    }

    /// The (low, high) bounds at time `t`, s after midnight of day 0.
    pub fn at(&self, t: f64) -> (f64, f64) {
        let day = (t / 86_400.0).floor();
        let hour = (t - day * 86_400.0) / 3600.0;
        let weekday = (day as i64 + self.first_weekday as i64).rem_euclid(7);
        let period = if weekday >= 5 {
            &self.weekend
        } else {
            &self.weekday
        };
        if period.from <= hour && hour < period.to {
            (period.low, period.high)
        } else {
            (self.night.low, self.night.high)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn bad_files_name_the_key() {
        let e = ComfortSchedule::parse("c.toml", "[night]\nlow = 22.0\nhigh = 18.0\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "c.toml: [night] low = 22 is above high = 18: expected low <= high, in degC"
        );
        let e = ComfortSchedule::parse("c.toml", "[nite]\nlow = 1.0\n").unwrap_err();
        assert!(
            e.to_string().starts_with("c.toml: unknown field `nite`"),
            "{e}"
        );
    }
}
