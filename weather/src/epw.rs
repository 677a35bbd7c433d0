//! EnergyPlus weather (EPW): eight header lines (the first `LOCATION,...`),
//! then one comma-separated row per hour: year, month, day, hour (1 to 24,
//! ending the hour), minute, flags, dry bulb, dew point, ..., horizontal
//! infrared (13th field), GHI, DNI, DHI, ..., wind direction (21st), wind
//! speed, total and opaque sky cover.

use crate::{
    fill_missing, period_of, sky_from_cover, sky_from_infrared, Location, Sample, Weather,
    WeatherError,
};

/// The raw columns every format comes down to, with EPW's missing codes still in.
#[derive(Default)]
pub(crate) struct Columns {
    pub time: Vec<f64>,
    pub dry_bulb: Vec<f64>,
    pub dew_point: Vec<f64>,
    pub infrared: Vec<f64>,
    pub ghi: Vec<f64>,
    pub dni: Vec<f64>,
    pub dhi: Vec<f64>,
    pub wind_direction: Vec<f64>,
    pub wind_speed: Vec<f64>,
    pub opaque_cover: Vec<f64>,
}

impl Columns {
    /// Fill the missing values (EPW codes: temperatures from 99.9, irradiances
    /// from 9999, wind from 999, cover from 99) and make the samples. The sky
    /// temperature comes from the infrared where measured, else from the cover.
    pub(crate) fn into_weather(
        self,
        file: &str,
        location: Location,
    ) -> Result<Weather, WeatherError> {
        let period = period_of(&self.time);
        let fill = |name: &str, v: &[f64], missing: f64| {
            let opt = v
                .iter()
                .map(|&x| (x < missing && x.is_finite()).then_some(x))
                .collect();
            fill_missing(file, name, &self.time, opt, period)
        };
        let dry_bulb = fill("dry bulb", &self.dry_bulb, 99.9)?;
        let ghi = fill("global horizontal", &self.ghi, 9999.0)?;
        let dni = fill("direct normal", &self.dni, 9999.0)?;
        let dhi = fill("diffuse horizontal", &self.dhi, 9999.0)?;
        let wind_speed = fill("wind speed", &self.wind_speed, 999.0)?;
        let wind_direction = fill("wind direction", &self.wind_direction, 999.0)?;
        let sky: Vec<f64> = match fill("horizontal infrared", &self.infrared, 9999.0) {
            Ok(ir) => ir.into_iter().map(sky_from_infrared).collect(),
            Err(_) => {
                let dew = fill("dew point", &self.dew_point, 99.9)?;
                let cover = fill("opaque sky cover", &self.opaque_cover, 99.0)?;
                (0..dry_bulb.len())
                    .map(|i| sky_from_cover(dry_bulb[i], dew[i], cover[i]))
                    .collect()
            }
        };
        let samples = (0..self.time.len())
            .map(|i| Sample {
                dry_bulb: dry_bulb[i],
                ghi: ghi[i].max(0.0),
                dni: dni[i].max(0.0),
                dhi: dhi[i].max(0.0),
                wind_speed: wind_speed[i].max(0.0),
                // Some files store it unwrapped (the Chicago .mos): bring it into [0, 360).
                wind_direction: wind_direction[i].rem_euclid(360.0),
                sky_temperature: sky[i],
            })
            .collect();
        Ok(Weather {
            location,
            time: self.time,
            samples,
            period,
        })
    }
}

const DAYS_BEFORE_MONTH: [u32; 12] = [0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334];

/// Seconds since 1 January 00:00 of hour-ending `hour` (1 to 24) on `month`/`day`.
pub(crate) fn seconds(month: u32, day: u32, hour: f64) -> Option<f64> {
    let m = month.checked_sub(1).filter(|m| *m < 12)? as usize;
    (1..=31).contains(&day).then_some(())?;
    Some((DAYS_BEFORE_MONTH[m] + day - 1) as f64 * 86_400.0 + hour * 3600.0)
}

pub(crate) fn parse(file: &str, text: &str) -> Result<Weather, WeatherError> {
    let err = |line: usize, what: String| WeatherError::Format {
        file: file.to_string(),
        line,
        what,
    };
    let mut lines = text.lines().enumerate();
    let (_, first) = lines.next().ok_or_else(|| err(1, "empty file".into()))?;
    if !first.starts_with("LOCATION") {
        return Err(err(1, "an EPW file starts with a LOCATION line".into()));
    }
    let location = crate::parse_location(file, 1, first)?;
    let mut c = Columns::default();
    for (i, line) in lines.skip(7) {
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(',').collect();
        if f.len() < 24 {
            return Err(err(
                i + 1,
                format!("{} fields, expected at least 24", f.len()),
            ));
        }
        let num = |k: usize| -> Result<f64, WeatherError> {
            f[k].trim()
                .parse::<f64>()
                .map_err(|_| err(i + 1, format!("field {} `{}` is not a number", k + 1, f[k])))
        };
        let t = seconds(num(1)? as u32, num(2)? as u32, num(3)?)
            .ok_or_else(|| err(i + 1, "not a valid month, day and hour".into()))?;
        if c.time.last().is_some_and(|&last| t <= last) {
            return Err(err(i + 1, "time does not increase".into()));
        }
        c.time.push(t);
        c.dry_bulb.push(num(6)?);
        c.dew_point.push(num(7)?);
        c.infrared.push(num(12)?);
        c.ghi.push(num(13)?);
        c.dni.push(num(14)?);
        c.dhi.push(num(15)?);
        c.wind_direction.push(num(20)?);
        c.wind_speed.push(num(21)?);
        c.opaque_cover.push(num(23)?);
    }
    if c.time.is_empty() {
        return Err(err(9, "no data rows after the eight header lines".into()));
    }
    c.into_weather(file, location)
}
