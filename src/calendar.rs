//! Calendar time for the figures and tables: a run's seconds turned into the
//! dates and hours of day a person reads, in the time of the file they came
//! from. Weather files (and so deploy-mpc's record and the demo's data) count
//! seconds from 1 January 00:00 of a typical year in the file's local
//! standard time (Uccle: UTC+1); a data file with timestamps counts from the
//! Unix epoch in the time its timestamps were written in. Figures put days on
//! their x axis (`t / 86 400`), so that the ticks fall on midnights.

use chrono::{Datelike, Duration, NaiveDate, NaiveDateTime, Timelike};

const MONTHS: [&str; 12] = [
    "Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec",
];
const WEEKDAYS: [&str; 7] = ["Mon", "Tue", "Wed", "Thu", "Fri", "Sat", "Sun"];

/// Where a time of zero is, and how to name the times after it.
#[derive(Debug, Clone, PartialEq)]
pub struct Clock {
    origin: Origin,
    /// Hours ahead of UTC of the times, where known.
    utc_offset: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Origin {
    /// 1 January 00:00 of a 365-day typical year whose first day is this
    /// weekday (0 = Monday; none: not known, no weekday named); no year is named.
    TypicalYear { first_weekday: Option<u32> },
    /// 1970-01-01 00:00 of the data file's own time.
    Epoch,
}

impl Clock {
    /// Seconds of a typical weather year, in local standard time `utc_offset` hours ahead of UTC.
    pub fn typical_year(utc_offset: f64, first_weekday: u32) -> Self {
        Self {
            origin: Origin::TypicalYear {
                first_weekday: Some(first_weekday % 7),
            },
            utc_offset: utc_offset.is_finite().then_some(utc_offset),
        }
    }

    /// Seconds of a data file's numeric time column, read as seconds since
    /// 1 January 00:00 of its year (as the weather files and `fsid excite`
    /// count them), with neither time zone nor weekday known.
    pub fn year_seconds() -> Self {
        Self {
            origin: Origin::TypicalYear {
                first_weekday: None,
            },
            utc_offset: None,
        }
    }

    /// Seconds since the Unix epoch, as a data file's timestamps gave them.
    pub fn epoch() -> Self {
        Self {
            origin: Origin::Epoch,
            utc_offset: None,
        }
    }

    /// The time in the file's time zone, as `UTC+1` or what the file wrote.
    pub fn zone(&self) -> String {
        match self.utc_offset {
            Some(0.0) => "UTC".into(),
            Some(h) => format!("UTC{h:+}"),
            None => "the data file's time".into(),
        }
    }

    /// What a time axis is labelled with.
    pub fn axis_label(&self) -> String {
        match self.origin {
            Origin::TypicalYear {
                first_weekday: Some(_),
            } => format!("date, typical weather year ({} standard time)", self.zone()),
            Origin::TypicalYear {
                first_weekday: None,
            } => "date (the time column's seconds from 1 January 00:00)".into(),
            Origin::Epoch => format!("date ({})", self.zone()),
        }
    }

    fn naive(&self, t: f64) -> Option<NaiveDateTime> {
        if !t.is_finite() || t.abs() > 1e12 {
            return None;
        }
        let start = match self.origin {
            // 2001 has 365 days, as the typical years do.
            Origin::TypicalYear { .. } => NaiveDate::from_ymd_opt(2001, 1, 1)?,
            Origin::Epoch => NaiveDate::from_ymd_opt(1970, 1, 1)?,
        };
        let millis = (t * 1000.0).round() as i64;
        start
            .and_hms_opt(0, 0, 0)?
            .checked_add_signed(Duration::milliseconds(millis))
    }

    /// A typical year's weekdays run on past 31 December, as the comfort
    /// schedule's do (365 days later is one weekday on).
    fn weekday(&self, t: f64, d: &NaiveDateTime) -> Option<&'static str> {
        let i = match self.origin {
            Origin::TypicalYear { first_weekday } => {
                ((t / 86_400.0).floor() as i64 + first_weekday? as i64).rem_euclid(7) as u32
            }
            Origin::Epoch => d.weekday().num_days_from_monday(),
        };
        Some(WEEKDAYS[i as usize])
    }

    fn day_month(&self, d: &NaiveDateTime) -> String {
        let month = MONTHS[d.month0() as usize];
        match self.origin {
            Origin::TypicalYear { .. } => format!("{} {month}", d.day()),
            Origin::Epoch => format!("{} {month} {}", d.day(), d.year()),
        }
    }

    /// The date of time `t` (s): `Tue 1 Dec` (and the year for timestamps).
    pub fn date(&self, t: f64) -> String {
        match self.naive(t) {
            Some(d) => match self.weekday(t, &d) {
                Some(w) => format!("{w} {}", self.day_month(&d)),
                None => self.day_month(&d),
            },
            None => "-".into(),
        }
    }

    /// Date and hour of day: `1 Dec 06:00`.
    pub fn datetime(&self, t: f64) -> String {
        match self.naive(t) {
            Some(d) => format!("{} {:02}:{:02}", self.day_month(&d), d.hour(), d.minute()),
            None => "-".into(),
        }
    }

    /// A tick of a time axis in days: the date at a midnight, else the hour of day.
    pub fn tick(&self, days: f64) -> String {
        let t = days * 86_400.0;
        let Some(d) = self.naive(t) else {
            return String::new();
        };
        if d.hour() == 0 && d.minute() == 0 {
            self.date(t)
        } else {
            format!("{:02}:{:02}", d.hour(), d.minute())
        }
    }

    /// What the browser's charts need to name times as this clock does:
    /// the origin in milliseconds of a UTC date, the weekday shift, and
    /// whether to name the year (JSON).
    pub fn to_json(&self) -> String {
        let (origin_ms, shift, year) = match self.origin {
            // Date.UTC(2001, 0, 1); 1 January 2001 was a Monday.
            Origin::TypicalYear { first_weekday } => (
                978_307_200_000.0,
                first_weekday.map_or("null".to_string(), |w| w.to_string()),
                false,
            ),
            Origin::Epoch => (0.0, "0".to_string(), true),
        };
        format!(
            "{{\"origin_ms\":{origin_ms},\"weekday_shift\":{shift},\"year\":{year},\"zone\":{}}}",
            serde_json::to_string(&self.zone()).expect("a string serializes")
        )
    }
}

/// The comfort schedule's first weekday as a number, Monday 0.
pub fn weekday_number(w: mpc::comfort::Weekday) -> u32 {
    use mpc::comfort::Weekday::*;
    match w {
        Monday => 0,
        Tuesday => 1,
        Wednesday => 2,
        Thursday => 3,
        Friday => 4,
        Saturday => 5,
        Sunday => 6,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn typical_year_seconds_are_dates_of_a_365_day_year() {
        let c = Clock::typical_year(1.0, 0);
        // The deploy-mpc default start, 12-01, is day 334.
        assert_eq!(c.datetime(334.0 * 86_400.0), "1 Dec 00:00");
        assert_eq!(c.datetime(334.0 * 86_400.0 + 6.5 * 3600.0), "1 Dec 06:30");
        // No 29 February: day 59 is 1 March.
        assert_eq!(c.datetime(59.0 * 86_400.0), "1 Mar 00:00");
        assert_eq!(c.zone(), "UTC+1");
    }

    #[test]
    fn weekdays_follow_the_first_weekday_of_the_year() {
        assert_eq!(Clock::typical_year(0.0, 0).date(0.0), "Mon 1 Jan");
        assert_eq!(Clock::typical_year(0.0, 3).date(0.0), "Thu 1 Jan");
        assert_eq!(
            Clock::typical_year(0.0, 3).date(4.0 * 86_400.0),
            "Mon 5 Jan"
        );
        // A run from December into the next year: 365 days on is one weekday on.
        assert_eq!(
            Clock::typical_year(0.0, 0).date(365.0 * 86_400.0),
            "Tue 1 Jan"
        );
    }

    #[test]
    fn epoch_seconds_are_dates_with_their_year() {
        let c = Clock::epoch();
        // 2021-11-22 00:00 UTC, a Monday.
        assert_eq!(c.date(1_637_539_200.0), "Mon 22 Nov 2021");
        assert_eq!(c.tick(1_637_539_200.0 / 86_400.0 + 0.5), "12:00");
    }

    #[test]
    fn plain_seconds_name_no_weekday() {
        assert_eq!(Clock::year_seconds().date(86_400.0), "2 Jan");
        assert_eq!(Clock::year_seconds().zone(), "the data file's time");
    }

    #[test]
    fn no_date_for_times_that_are_none() {
        assert_eq!(Clock::epoch().date(f64::NAN), "-");
        assert_eq!(Clock::epoch().tick(f64::INFINITY), "");
    }
}
