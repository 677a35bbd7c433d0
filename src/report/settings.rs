//! A run's settings as a person reads them: the start as a date, steps in
//! minutes, power in kW. `kpis.json` keeps the raw numbers (seconds, W).

use super::calendar::Clock;

/// (name, value) rows, each value in the unit a reader uses.
pub fn rows(settings: &[(String, String)], clock: &Clock) -> Vec<Vec<String>> {
    settings
        .iter()
        .map(|(k, v)| vec![k.clone(), readable(k, v, clock)])
        .collect()
}

fn readable(key: &str, value: &str, clock: &Clock) -> String {
    let Ok(x) = value.parse::<f64>() else {
        return value.to_string();
    };
    match key {
        "start" => format!("{} ({})", clock.datetime(x), clock.zone()),
        "days" => format!("{x} days"),
        "step" | "observe_every" => duration(x),
        "u_max" => format!("{} kW per zone", x / 1000.0),
        "margin" | "observer_noise" | "noise" => format!("{x} K"),
        _ => value.to_string(),
    }
}

/// Seconds as minutes or hours where whole.
fn duration(s: f64) -> String {
    if s >= 3600.0 && s % 3600.0 == 0.0 {
        format!("{} h", s / 3600.0)
    } else if s >= 60.0 && s % 60.0 == 0.0 {
        format!("{} min", s / 60.0)
    } else {
        format!("{s} s")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seconds_become_dates_and_minutes() {
        let clock = Clock::typical_year(1.0, 0);
        let s = vec![
            ("start".to_string(), "28857600".to_string()),
            ("step".to_string(), "1800".to_string()),
            ("u_max".to_string(), "2000".to_string()),
            ("formulation".to_string(), "condensed".to_string()),
        ];
        let r = rows(&s, &clock);
        assert_eq!(r[0][1], "1 Dec 00:00 (UTC+1)");
        assert_eq!(r[1][1], "30 min");
        assert_eq!(r[2][1], "2 kW per zone");
        assert_eq!(r[3][1], "condensed");
    }
}
