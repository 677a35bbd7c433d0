//! The house and the weather a run gets when none is named: the shipped
//! `datasets/house.toml` and Uccle's TMY, built in so that fsid works from
//! any folder (moved here from the binary's `src/loaders.rs` so that the
//! Python package loads the very same ones).

use std::path::Path;

use emulator::{Building, BuildingError};
use weather::{Weather, WeatherError};

/// The shipped house.
pub const DEFAULT_BUILDING: &str = include_str!("../../datasets/house.toml");
/// The shipped weather (Uccle, Belgium, a typical meteorological year).
pub const DEFAULT_WEATHER: &str = include_str!("../../datasets/weather/Uccle.TMY");

/// What stops a building or weather from loading.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The building file.
    #[error(transparent)]
    Building(#[from] BuildingError),
    /// The weather file.
    #[error(transparent)]
    Weather(#[from] WeatherError),
    /// A weather file without a location.
    #[error("the weather file has no location (a #LOCATION line): the sun cannot be placed")]
    NoLocation,
}

/// The building at `path`, or the shipped house.
pub fn load_building(path: Option<&Path>) -> Result<Building, LoadError> {
    Ok(match path {
        Some(p) => Building::read(p)?,
        None => Building::parse("datasets/house.toml (built in)", DEFAULT_BUILDING)?,
    })
}

/// The weather at `path`, or the shipped one; it must place the sun.
pub fn load_weather(path: Option<&Path>) -> Result<Weather, LoadError> {
    let w = match path {
        Some(p) => Weather::read(p)?,
        None => Weather::parse(
            "datasets/weather/Uccle.TMY (built in)",
            "tmy",
            DEFAULT_WEATHER,
        )?,
    };
    if !(w.location.latitude.is_finite() && w.location.longitude.is_finite()) {
        return Err(LoadError::NoLocation);
    }
    Ok(w)
}
