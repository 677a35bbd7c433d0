//! Days of the weather's year as users write them: `MM-DD` or a day of the
//! year, for `--start` and Python's `start=` alike (a year of 365 days, as
//! the weather files have).

/// Days in each month of the weather's year.
const MONTH_DAYS: [u32; 12] = [31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];

/// A day of the year, 1 (1 January 00:00) up to but not including 366.
pub fn day_of_year(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if (1.0..366.0).contains(&v) => Ok(v),
        _ => Err("expected a day of the year, 1 to 365".to_string()),
    }
}

/// `MM-DD` or a day of the year, as seconds after 1 January 00:00.
pub fn start_seconds(s: &str) -> Result<f64, String> {
    let bad = || "expected MM-DD (such as 12-01) or a day of the year (1 to 365)".to_string();
    let day = match s.split_once('-') {
        Some((m, d)) => {
            let m: usize = m.trim().parse().map_err(|_| bad())?;
            let d: u32 = d.trim().parse().map_err(|_| bad())?;
            if !(1..=12).contains(&m) || d == 0 || d > MONTH_DAYS[m - 1] {
                return Err(bad());
            }
            MONTH_DAYS[..m - 1].iter().sum::<u32>() as f64 + d as f64
        }
        None => day_of_year(s).map_err(|_| bad())?,
    };
    Ok((day - 1.0) * 86_400.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn start_days_are_checked_against_the_calendar() {
        assert_eq!(start_seconds("01-01"), Ok(0.0));
        assert_eq!(start_seconds("12-01"), Ok(334.0 * 86_400.0));
        assert_eq!(start_seconds("03-01"), Ok(59.0 * 86_400.0));
        assert_eq!(start_seconds("32"), Ok(31.0 * 86_400.0));
        for bad in ["13-01", "02-30", "366", "0", "x", "NaN", "inf"] {
            assert!(start_seconds(bad).is_err(), "{bad}");
        }
    }
}
