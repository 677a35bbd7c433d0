//! Loading what the runs share: the building and the weather (the shipped
//! ones built in, so that fsid works from any folder), and the check that a
//! weather file covers a run. `excite`, `deploy-mpc`, `serve` and the plant
//! choice (`plant.rs`) all load through here.

use std::path::PathBuf;

use anyhow::{bail, Result};
use emulator::Building;
use weather::Weather;

/// The shipped defaults live in `plants::defaults` (the Python package loads them too).
pub use plants::defaults::{DEFAULT_BUILDING, DEFAULT_WEATHER};

pub fn load_building(path: &Option<PathBuf>) -> Result<Building> {
    Ok(plants::defaults::load_building(path.as_deref())?)
}

pub fn load_weather(path: &Option<PathBuf>) -> Result<Weather> {
    Ok(plants::defaults::load_weather(path.as_deref())?)
}

/// Refuse a weather file that stops before the run does: holding its last
/// value for the missing days would be made-up weather, so it takes
/// `--weather-hold` (`hold`), and then a warning says from when.
pub fn check_covers(
    weather: &Weather,
    path: &Option<PathBuf>,
    (from, to): (f64, f64),
    hold: bool,
) -> Result<()> {
    if let Some(t) = weather.first_uncovered(from, to) {
        let name = path
            .as_ref()
            .map_or("the weather".into(), |p| p.display().to_string());
        if hold {
            tracing::warn!(
                "{name}: no weather from t = {t} s on: its last values are held (--weather-hold)"
            );
            return Ok(());
        }
        bail!(
            "{name}: does not cover the run: no weather at t = {t} s (day {:.2}); the file runs from {} s to {} s, the run (warm-up included) from {from} s to {to} s (--weather-hold holds its last values)",
            t / 86_400.0 + 1.0,
            weather.time[0],
            weather.time[weather.time.len() - 1]
        );
    }
    Ok(())
}
