//! A run's settings as a person reads them: the start as a date, steps in
//! minutes, power in kW. `kpis.json` keeps the raw numbers (seconds, W).

use crate::calendar::Clock;

/// (name, value) rows, each value in the unit a reader uses.
pub fn rows(settings: &[(String, String)], clock: &Clock) -> Vec<Vec<String>> {
    let step = settings
        .iter()
        .find(|(k, _)| k == "step")
        .and_then(|(_, v)| v.parse::<f64>().ok());
    settings
        .iter()
        .map(|(k, v)| {
            let value = match (k.as_str(), step, v.parse::<f64>()) {
                ("horizon", Some(step), Ok(n)) => format!("{n} steps ({})", duration(n * step)),
                _ => readable(k, v, clock),
            };
            vec![k.clone(), value]
        })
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
        "price" => format!("{x} per kWh"),
        "margin" | "observer_noise" | "noise" => format!("{x} K"),
        "disturbance_noise" => format!("{x} W per sqrt(h)"),
        "disturbance_sigma0" => format!("{x} W"),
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
            ("horizon".to_string(), "48".to_string()),
        ];
        let r = rows(&s, &clock);
        assert_eq!(r[0][1], "1 Dec 00:00 (UTC+1)");
        assert_eq!(r[1][1], "30 min");
        assert_eq!(r[2][1], "2 kW per zone");
        assert_eq!(r[3][1], "condensed");
        assert_eq!(r[4][1], "48 steps (24 h)");
    }
}
