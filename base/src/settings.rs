//! What every settings struct of fsid answers when a value is out of its
//! range: [`SettingsError`], naming the field (never a command-line flag:
//! the front ends map field names to their own flags and keywords), and the
//! range checks they share, so that a non-finite number or a size that
//! would exceed memory or a day of work is refused up front, by field.

/// The longest run any stage makes, days (ten years): excitation, the
/// closed loop. Longer is past memory for the records and past a day of work.
pub const MAX_DAYS: f64 = 3660.0;

/// The largest heat per zone, W (ten megawatts: a district, not a room).
pub const MAX_U: f64 = 1e7;

/// The largest standard deviation of a temperature that a stage is told of
/// (a sensor's noise, the observer's, its initial spread, a margin), K: past
/// it a filter's variances overflow and it discards every reading.
pub const MAX_SPREAD: f64 = 100.0;

/// A setting out of its range, named by its field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} = {value}: expected {expected}")]
pub struct SettingsError {
    /// The field's name, as the struct spells it (`starts`, `x0_sigma`).
    pub field: &'static str,
    /// The value given.
    pub value: String,
    /// What it should be.
    pub expected: String,
}

impl SettingsError {
    /// The error of `field` holding `value`, which should be `expected`.
    pub fn new(field: &'static str, value: impl ToString, expected: impl Into<String>) -> Self {
        Self {
            field,
            value: value.to_string(),
            expected: expected.into(),
        }
    }

    /// The message with `name` (a flag, a keyword) in place of the field.
    pub fn named(&self, name: &str) -> String {
        format!("{name} {}: expected {}", self.value, self.expected)
    }
}

/// A number as a message shows it: as written for everyday sizes, in
/// exponent form past them (`1e308`, not its 309 digits).
pub fn show(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && a.is_finite() && !(1e-4..1e15).contains(&a) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

/// `value` finite and within `low..=high` (`unit` after the bounds).
pub fn within(
    field: &'static str,
    value: f64,
    low: f64,
    high: f64,
    unit: &str,
) -> Result<(), SettingsError> {
    if value.is_finite() && (low..=high).contains(&value) {
        Ok(())
    } else {
        Err(SettingsError::new(
            field,
            show(value),
            format!("a finite number from {} to {}{unit}", show(low), show(high)),
        ))
    }
}

/// `value` finite, above 0 and at most `high`.
pub fn positive_to(
    field: &'static str,
    value: f64,
    high: f64,
    unit: &str,
) -> Result<(), SettingsError> {
    if value.is_finite() && value > 0.0 && value <= high {
        Ok(())
    } else {
        Err(SettingsError::new(
            field,
            show(value),
            format!("a finite number above 0, at most {}{unit}", show(high)),
        ))
    }
}

/// A count within `low..=high` (`what` names the unit counted).
pub fn count(
    field: &'static str,
    value: usize,
    low: usize,
    high: usize,
    what: &str,
) -> Result<(), SettingsError> {
    if (low..=high).contains(&value) {
        Ok(())
    } else {
        Err(SettingsError::new(
            field,
            value,
            format!("{low} to {high} {what}"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_non_finite_number_and_every_value_past_a_bound_is_refused() {
        for bad in [f64::NAN, f64::INFINITY, -f64::INFINITY, 1e308, -1.0] {
            assert!(within("x", bad, 0.0, 10.0, "").is_err(), "{bad}");
            assert!(positive_to("x", bad, 10.0, " K").is_err(), "{bad}");
        }
        assert!(positive_to("x", 0.0, 10.0, "").is_err());
        assert!(within("x", 0.0, 0.0, 10.0, "").is_ok());
        assert!(count("starts", 0, 1, 10, "starts").is_err());
        let e = count("starts", 11, 1, 10, "starts").unwrap_err();
        assert_eq!(e.to_string(), "starts = 11: expected 1 to 10 starts");
        assert_eq!(e.named("--starts"), "--starts 11: expected 1 to 10 starts");
        let e = positive_to("days", 1e308, 3660.0, " days").unwrap_err();
        assert_eq!(
            e.named("--days"),
            "--days 1e308: expected a finite number above 0, at most 3660 days"
        );
        assert_eq!(show(1e-9), "1e-9");
    }
}
