//! Plain CSV weather, for forecasts and measurements: an optional first line
//! `#LOCATION,name,,,,,latitude,longitude,time_zone,elevation` (the EPW
//! layout), then a header with `time` (s since 1 January, local standard
//! time), `Ta` (degC), `GHI`, `DNI`, `DHI` (W/m2), `T_sky` (degC), and
//! optionally `wind_speed` (m/s) and `wind_direction` (deg; both 0 if absent).
//! Empty cells, `NaN` and the 9999-style codes of EPW and TMY (any value of
//! magnitude [`MISSING_CODE`] or more) are missing values, filled by the
//! crate's rule; so a file written by a tool that kept the codes is read as
//! the others are.

use crate::{fill_missing, period_of, Location, Sample, Weather, WeatherError};

/// Values this large are missing codes (9999, 99999, -9999), never weather.
pub(crate) const MISSING_CODE: f64 = 9999.0;

pub(crate) fn parse(file: &str, text: &str) -> Result<Weather, WeatherError> {
    let err = |line: usize, what: String| WeatherError::Format {
        file: file.to_string(),
        line,
        what,
    };
    let mut lines = text.lines().enumerate().peekable();
    let mut location = Location {
        name: String::new(),
        latitude: f64::NAN,
        longitude: f64::NAN,
        time_zone: 0.0,
        elevation: 0.0,
    };
    if let Some((_, l)) = lines.peek() {
        if let Some(rest) = l.trim().strip_prefix("#LOCATION") {
            location = crate::parse_location(file, 1, &format!("LOCATION{rest}"))?;
            lines.next();
        }
    }
    let (h, header) = lines
        .next()
        .ok_or_else(|| err(1, "no header line".into()))?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let find = |n: &str| names.iter().position(|x| *x == n);
    let need = |n: &str| {
        find(n).ok_or_else(|| {
            err(
                h + 1,
                format!("no column `{n}` (needs time, Ta, GHI, DNI, DHI, T_sky)"),
            )
        })
    };
    let cols = [
        need("time")?,
        need("Ta")?,
        need("GHI")?,
        need("DNI")?,
        need("DHI")?,
        need("T_sky")?,
    ];
    let (ws, wd) = (find("wind_speed"), find("wind_direction"));
    let mut raw: Vec<Vec<Option<f64>>> = vec![Vec::new(); 8];
    for (i, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        let cell = |k: Option<usize>, name: &str| -> Result<Option<f64>, WeatherError> {
            match k {
                None => Ok(Some(0.0)),
                Some(k) => match f.get(k).copied().unwrap_or("") {
                    "" => Ok(None),
                    s => s
                        .parse::<f64>()
                        .map(|v| {
                            (name == "time" || (v.is_finite() && v.abs() < MISSING_CODE))
                                .then_some(v)
                        })
                        .map_err(|_| err(i + 1, format!("column `{name}`: `{s}` is not a number"))),
                },
            }
        };
        let all = [
            (Some(cols[0]), "time"),
            (Some(cols[1]), "Ta"),
            (Some(cols[2]), "GHI"),
            (Some(cols[3]), "DNI"),
            (Some(cols[4]), "DHI"),
            (Some(cols[5]), "T_sky"),
            (ws, "wind_speed"),
            (wd, "wind_direction"),
        ];
        for (j, (k, name)) in all.iter().enumerate() {
            raw[j].push(cell(*k, name)?);
        }
        let t = raw[0]
            .last()
            .copied()
            .flatten()
            .filter(|t| t.is_finite())
            .ok_or_else(|| err(i + 1, "missing time".into()))?;
        let n = raw[0].len();
        if n > 1 && raw[0][n - 2].is_some_and(|prev| t <= prev) {
            return Err(err(i + 1, "time does not increase".into()));
        }
    }
    let time: Vec<f64> = raw[0].iter().map(|t| t.expect("checked")).collect();
    if time.is_empty() {
        return Err(err(h + 2, "no data rows".into()));
    }
    let period = period_of(&time);
    let names = [
        "time",
        "Ta",
        "GHI",
        "DNI",
        "DHI",
        "T_sky",
        "wind_speed",
        "wind_direction",
    ];
    let mut filled = Vec::new();
    for (j, column) in raw.into_iter().enumerate().skip(1) {
        filled.push(fill_missing(file, names[j], &time, column, period)?);
    }
    let samples = (0..time.len())
        .map(|i| Sample {
            dry_bulb: filled[0][i],
            ghi: filled[1][i],
            dni: filled[2][i],
            dhi: filled[3][i],
            sky_temperature: filled[4][i],
            wind_speed: filled[5][i],
            wind_direction: filled[6][i].rem_euclid(360.0),
        })
        .collect();
    Ok(Weather {
        location,
        time,
        samples,
        period,
    })
}
