//! Modelica text tables as Modelica Buildings (`.mos`) and IDEAS (`.TMY`) write
//! weather: `#1`, `double name(rows,30)`, a `#LOCATION,...` line, comment lines,
//! then whitespace-separated rows: C1 time (s), C2 dry bulb, C3 dew point,
//! C8 horizontal infrared, C9 GHI, C10 DNI, C11 DHI, C16 wind direction,
//! C17 wind speed, C19 opaque sky cover. Missing values are EPW's codes
//! (9999 and the like) and are filled by the crate's rule.

use crate::{Weather, WeatherError};

pub(crate) fn parse(file: &str, text: &str) -> Result<Weather, WeatherError> {
    let mut location = None;
    let mut rows: Vec<(usize, Vec<f64>)> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if let Some(rest) = t.strip_prefix("#LOCATION") {
            location = Some(crate::parse_location(
                file,
                i + 1,
                &format!("LOCATION{rest}"),
            )?);
            continue;
        }
        if t.is_empty() || t.starts_with('#') || t.starts_with("double") {
            continue;
        }
        let v: Result<Vec<f64>, _> = t.split_whitespace().map(str::parse::<f64>).collect();
        let v = v.map_err(|_| {
            format_error(file, i + 1, "expected numbers separated by spaces or tabs")
        })?;
        if v.len() < 19 {
            return Err(format_error(
                file,
                i + 1,
                &format!(
                    "{} columns, expected at least 19 (the 30-column weather layout)",
                    v.len()
                ),
            ));
        }
        rows.push((i + 1, v));
    }
    let location = location.ok_or_else(|| {
        format_error(
            file,
            1,
            "no #LOCATION line: fsid needs the latitude and longitude",
        )
    })?;
    let columns = super::epw::Columns {
        time: rows.iter().map(|(_, r)| r[0]).collect(),
        dry_bulb: rows.iter().map(|(_, r)| r[1]).collect(),
        dew_point: rows.iter().map(|(_, r)| r[2]).collect(),
        infrared: rows.iter().map(|(_, r)| r[7]).collect(),
        ghi: rows.iter().map(|(_, r)| r[8]).collect(),
        dni: rows.iter().map(|(_, r)| r[9]).collect(),
        dhi: rows.iter().map(|(_, r)| r[10]).collect(),
        wind_direction: rows.iter().map(|(_, r)| r[15]).collect(),
        wind_speed: rows.iter().map(|(_, r)| r[16]).collect(),
        opaque_cover: rows.iter().map(|(_, r)| r[18]).collect(),
    };
    if let Some(w) = columns.time.windows(2).position(|w| w[1] <= w[0]) {
        return Err(format_error(file, rows[w + 1].0, "time does not increase"));
    }
    columns.into_weather(file, location)
}

fn format_error(file: &str, line: usize, what: &str) -> WeatherError {
    WeatherError::Format {
        file: file.to_string(),
        line,
        what: what.to_string(),
    }
}
