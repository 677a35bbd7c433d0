//! NREL TMY3 CSV: line 1 the station (id, name, state, time zone, latitude,
//! longitude, elevation), line 2 the 71 column headers, then hourly rows
//! dated `MM/DD/YYYY` and `HH:MM` ending the hour. TMY3 has no infrared
//! column: the sky temperature comes from dry bulb, dew point and opaque cover.

use crate::epw::{seconds, Columns};
use crate::{Location, Weather, WeatherError};

/// Whether the text is TMY3: its second line holds the TMY3 headers.
pub(crate) fn looks_like(text: &str) -> bool {
    text.lines()
        .nth(1)
        .is_some_and(|l| l.starts_with("Date (MM/DD/YYYY)"))
}

/// Comma-separated fields, double quotes protecting commas.
fn fields(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quoted) = (Vec::new(), String::new(), false);
    for ch in line.chars() {
        match ch {
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut cur)),
            c => cur.push(c),
        }
    }
    out.push(cur);
    out
}

pub(crate) fn parse(file: &str, text: &str) -> Result<Weather, WeatherError> {
    let err = |line: usize, what: String| WeatherError::Format {
        file: file.to_string(),
        line,
        what,
    };
    let mut lines = text.lines();
    let station = fields(lines.next().unwrap_or_default());
    let num = |f: &[String], k: usize, line: usize, what: &str| -> Result<f64, WeatherError> {
        f.get(k)
            .and_then(|s| s.trim().parse::<f64>().ok())
            .ok_or_else(|| err(line, format!("field {} ({what}) is not a number", k + 1)))
    };
    let location = Location {
        name: station.get(1).cloned().unwrap_or_default(),
        time_zone: num(&station, 3, 1, "time zone")?,
        latitude: num(&station, 4, 1, "latitude")?,
        longitude: num(&station, 5, 1, "longitude")?,
        elevation: num(&station, 6, 1, "elevation")?,
    };
    let header = fields(lines.next().unwrap_or_default());
    let col = |name: &str| -> Result<usize, WeatherError> {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| err(2, format!("no column `{name}`")))
    };
    let idx = [
        col("Date (MM/DD/YYYY)")?,
        col("Time (HH:MM)")?,
        col("Dry-bulb (C)")?,
        col("Dew-point (C)")?,
        col("GHI (W/m^2)")?,
        col("DNI (W/m^2)")?,
        col("DHI (W/m^2)")?,
        col("Wdir (degrees)")?,
        col("Wspd (m/s)")?,
        col("OpqCld (tenths)")?,
    ];
    let mut c = Columns::default();
    for (i, line) in lines.enumerate() {
        let line_no = i + 3;
        if line.trim().is_empty() {
            continue;
        }
        let f = fields(line);
        let date: Vec<u32> = f.get(idx[0]).map_or(vec![], |d| {
            d.split('/').filter_map(|x| x.parse().ok()).collect()
        });
        let hour = f
            .get(idx[1])
            .and_then(|t| t.split(':').next())
            .and_then(|h| h.parse::<f64>().ok());
        let t = match (date.as_slice(), hour) {
            ([m, d, _], Some(h)) => seconds(*m, *d, h),
            _ => None,
        }
        .ok_or_else(|| {
            err(
                line_no,
                "expected a date MM/DD/YYYY and a time HH:MM".into(),
            )
        })?;
        c.time.push(t);
        c.dry_bulb.push(num(&f, idx[2], line_no, "dry bulb")?);
        c.dew_point.push(num(&f, idx[3], line_no, "dew point")?);
        c.infrared.push(f64::INFINITY);
        c.ghi.push(num(&f, idx[4], line_no, "GHI")?);
        c.dni.push(num(&f, idx[5], line_no, "DNI")?);
        c.dhi.push(num(&f, idx[6], line_no, "DHI")?);
        c.wind_direction
            .push(num(&f, idx[7], line_no, "wind direction")?);
        c.wind_speed.push(num(&f, idx[8], line_no, "wind speed")?);
        c.opaque_cover
            .push(num(&f, idx[9], line_no, "opaque sky cover")?);
    }
    c.into_weather(file, location)
}
