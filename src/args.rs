//! The command line's values, checked by clap value parsers so that a
//! mistake exits 2 with a line saying what is valid, before any work starts;
//! and the panic hook that turns an internal error into one line and exit 70.

use clap::builder::RangedU64ValueParser;

/// The exit code of an internal error (a panic): BSD's `EX_SOFTWARE`.
pub const INTERNAL_ERROR: i32 = 70;

/// Any panic left in fsid: one line asking for a report and exit 70, never a
/// backtrace dump to a user.
pub fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| {
        let what = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic".into());
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        eprintln!("internal error, please report: {what}{at}");
        crate::outputs::remove_temporaries();
        std::process::exit(INTERNAL_ERROR);
    }));
}

/// A command-line mistake found after parsing (values that do not fit
/// together): exit 2, as clap's own.
#[derive(Debug)]
pub struct Usage(pub String);

impl std::fmt::Display for Usage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Usage {}

/// The command line's flag for a settings field of the library crates
/// (their errors name fields, `x0_sigma`; the user typed `--x0-sigma`).
pub fn flag(field: &str) -> String {
    match field {
        "zones" => "--zone".into(),
        "structures" => "--structure".into(),
        "networks" => "--structure-file".into(),
        "holds" => "--hold".into(),
        "gain_columns" => "--gain".into(),
        "start_day" => "--start".into(),
        other => format!("--{}", other.replace('_', "-")),
    }
}

/// A settings error as a command-line mistake naming the flag: exit 2.
pub fn setting(e: &identify::SettingsError) -> Usage {
    Usage(e.named(&flag(e.field)))
}

/// A list of values that each name one run: no value twice.
pub fn check_distinct(option: &str, values: &[f64]) -> Result<(), Usage> {
    for (i, v) in values.iter().enumerate() {
        if values[..i].contains(v) {
            return Err(Usage(format!(
                "{option}: {v} is given twice; each value names one run"
            )));
        }
    }
    Ok(())
}

/// At least one step of `step` seconds in `days`.
pub fn check_steps(days: f64, step: f64) -> Result<(), Usage> {
    if (days * 86_400.0 / step).round() < 1.0 {
        return Err(Usage(format!(
            "--step {step} s is longer than the run (--days {days}): not one step would run"
        )));
    }
    Ok(())
}

fn number(s: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .map_err(|_| "not a number".to_string())
}

/// Any finite number.
pub fn finite(s: &str) -> Result<f64, String> {
    let v = number(s)?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err("expected a finite number".to_string())
    }
}

/// A finite number above zero.
pub fn positive(s: &str) -> Result<f64, String> {
    let v = number(s)?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err("expected a finite number above 0".to_string())
    }
}

/// A finite number, zero or above.
pub fn non_negative(s: &str) -> Result<f64, String> {
    let v = number(s)?;
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err("expected a finite number, 0 or above".to_string())
    }
}

/// A count of at least 1.
pub fn count() -> RangedU64ValueParser<usize> {
    RangedU64ValueParser::<usize>::new().range(1..)
}

/// A day of the year, 1 (1 January 00:00) up to but not including 366.
pub fn day_of_year(s: &str) -> Result<f64, String> {
    number(s)?;
    fsid_app::days::day_of_year(s)
}

/// `MM-DD` or a day of the year, as seconds after 1 January 00:00.
pub fn start_day(s: &str) -> Result<f64, String> {
    fsid_app::days::start_seconds(s)
}

/// `LOW..HIGH` in degC, LOW below HIGH.
pub fn band(s: &str) -> Result<(f64, f64), String> {
    let bad = || "expected LOW..HIGH in degC with LOW below HIGH, such as 21..23".to_string();
    let (lo, hi) = s.split_once("..").ok_or_else(bad)?;
    let (lo, hi) = (
        finite(lo).map_err(|_| bad())?,
        finite(hi).map_err(|_| bad())?,
    );
    if lo < hi {
        Ok((lo, hi))
    } else {
        Err(bad())
    }
}

/// `NAME=VALUE` of a repeatable option, both sides non-empty.
fn name_value(s: &str) -> Result<(String, String), String> {
    match s.split_once('=') {
        Some((a, b)) if !a.trim().is_empty() && !b.trim().is_empty() => {
            Ok((a.trim().to_string(), b.trim().to_string()))
        }
        _ => Err("expected NAME=VALUE".to_string()),
    }
}

/// `OLD=NEW` column renames.
pub fn rename(s: &str) -> Result<(String, String), String> {
    name_value(s).map_err(|_| "expected OLD=NEW, such as yTi=T_house".to_string())
}

/// `NAME=NUMBER`, the number finite.
pub fn name_number(s: &str) -> Result<(String, f64), String> {
    let (name, v) = name_value(s)?;
    let v = finite(&v).map_err(|_| format!("`{v}` is not a finite number"))?;
    Ok((name, v))
}

/// One ASCII character, or the word `tab`.
pub fn delimiter(s: &str) -> Result<u8, String> {
    if s.eq_ignore_ascii_case("tab") || s == "\\t" {
        return Ok(b'\t');
    }
    let mut chars = s.chars();
    match (chars.next(), chars.next()) {
        (Some(c), None) if c.is_ascii() && c != '"' && c != '\n' && c != '\r' => Ok(c as u8),
        _ => Err("expected one ASCII character (such as , or ;) or `tab`".to_string()),
    }
}

/// A structure name that `identify` knows.
pub fn structure(s: &str) -> Result<String, String> {
    match identify::structures::by_name(s.trim()) {
        Some(_) => Ok(s.trim().to_string()),
        None => Err(format!(
            "unknown structure; known: {}",
            identify::structures::names().join(", ")
        )),
    }
}

/// A time as `--from`/`--to` take it: seconds, a timestamp or a date. Which of
/// them fits the file is checked when the file is read.
pub fn time(s: &str) -> Result<String, String> {
    let t = s.trim();
    if crate::table::parse_time(t, false).is_some() || crate::table::parse_time(t, true).is_some() {
        Ok(t.to_string())
    } else {
        Err("expected seconds (such as 1209600) or a timestamp (such as 2021-11-22 or 2021-11-22T09:00)".to_string())
    }
}

/// A window `FROM..TO`, either end open (`none` passes as the word: no window).
pub fn window(s: &str) -> Result<String, String> {
    if s.trim() == "none" {
        return Ok(s.trim().to_string());
    }
    let bad = || {
        "expected FROM..TO in seconds or timestamps, either end may be open, such as 0..1209600 or 2021-11-22..2021-12-06".to_string()
    };
    let (from, to) = s.split_once("..").ok_or_else(bad)?;
    for end in [from, to] {
        if !end.trim().is_empty() {
            time(end).map_err(|_| bad())?;
        }
    }
    Ok(s.to_string())
}

/// A plant: `emulator`, `dymola`, `fmu:PATH`, `boptest:URL/TESTCASE` or `energyplus:MODEL.idf`.
pub fn plant(s: &str) -> Result<String, String> {
    let given = |prefix: &str| s.strip_prefix(prefix).is_some_and(|p| !p.is_empty());
    match s {
        "emulator" | "dymola" => Ok(s.to_string()),
        _ if given("fmu:") || given("boptest:") || given("energyplus:") => Ok(s.to_string()),
        _ => Err(
            "expected `emulator`, `fmu:PATH.fmu`, `dymola`, `boptest:http://HOST:PORT/TESTCASE` or `energyplus:MODEL.idf`"
                .to_string(),
        ),
    }
}

/// A forecast: `perfect` or `csv:FILE`.
pub fn forecast(s: &str) -> Result<String, String> {
    match s {
        "perfect" => Ok(s.to_string()),
        _ if s.strip_prefix("csv:").is_some_and(|p| !p.is_empty()) => Ok(s.to_string()),
        _ => Err("expected `perfect` or `csv:FILE`".to_string()),
    }
}

/// A value of a closed set (a `clap::ValueEnum`), its mistake answered on
/// the error's first line with every valid value, as the other parsers here
/// say what they expected (clap's own list comes on a later line).
pub fn one_of<E: clap::ValueEnum>(s: &str) -> Result<E, String> {
    E::from_str(s.trim(), false).map_err(|_| {
        let names: Vec<String> = E::value_variants()
            .iter()
            .filter_map(|v| v.to_possible_value())
            .map(|p| p.get_name().to_string())
            .collect();
        format!("expected one of {}", names.join(", "))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The CLI's default `--start` is the deployment's default run.
    #[test]
    fn the_default_start_is_the_runs() {
        assert_eq!(
            start_day("12-01"),
            Ok(mpc::deploy::RunSettings::default().start)
        );
    }

    #[test]
    fn numbers_must_be_finite() {
        for bad in ["inf", "NaN", "-inf", "x", ""] {
            assert!(finite(bad).is_err() && positive(bad).is_err(), "{bad}");
            assert!(non_negative(bad).is_err(), "{bad}");
        }
        assert!(positive("0").is_err() && non_negative("0") == Ok(0.0));
        assert!(non_negative("-1").is_err());
        assert_eq!(band("21..23"), Ok((21.0, 23.0)));
        assert!(band("23..21").is_err() && band("21..NaN").is_err());
    }

    #[test]
    fn windows_and_times_have_their_syntax() {
        for good in ["0..100", "..100", "0..", "2021-11-22..2021-12-06", "none"] {
            assert!(window(good).is_ok(), "{good}");
        }
        for bad in ["abc", "0..x", "NaN..", "inf..0"] {
            assert!(window(bad).is_err(), "{bad}");
        }
        assert!(time("abc").is_err() && time("2021-11-22T09:00").is_ok());
    }
}
