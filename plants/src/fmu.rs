//! An FMI 2.0 FMU as the plant, through fsid's importer (co-simulation, or
//! model exchange integrated by fsid). A plant map (TOML) names which FMU
//! variable is each fsid signal:
//!
//! ```toml
//! floor_area = 140.0          # m2, for the KPIs per floor area
//! zone_areas = { living = 40.0, hall = 100.0 }  # optional, m2: how excite splits its heat
//! interface = "model-exchange" # optional; default co-simulation where the FMU has it
//! in_process = true           # optional; default false: the FMU runs in a worker process
//! [outputs]                   # fsid name = FMU variable (unit K or degC)
//! T_living = "living.TAir"
//! [inputs]                    # fsid name = FMU variable (W)
//! Q_living = "living.QHeat"
//! [parameters]                # FMU variable = value, set before initialization
//! "T_start" = 293.15
//! [weather]                   # optional: FMU input = weather signal, in the FMU's unit
//! "weaBus.TDryBul" = "Ta"     # Ta, T_sky (degC or K), Isol (global), Idir (direct
//! "weaBus.HGloHor" = "Isol"   # normal), Idif (diffuse) W/m2, wind_speed m/s, wind_direction
//! ```
//!
//! and, among the top-level keys, `weather_interpolation = "hold"` to hold
//! the weather over each step instead of the default `"linear"`.
//!
//! The `[weather]` inputs come from the same weather the run writes as
//! `Ta` and `Isol`: set in initialization mode at the start, then at every
//! step, linear between communication points by default (as the weather
//! file is read: model exchange follows the line inside the step,
//! co-simulation holds its start) or held.

use std::collections::BTreeMap;
use std::path::Path;

use fmi::{Fmu, Interpolation, Isolation, Kind, Simulator, VariableType};
use serde::Deserialize;
use weather::{Sample, Weather};

use closed_loop::plant::{Plant, PlantError};

/// Which FMU (or Modelica) variable is each fsid signal, and the floor areas for the KPIs.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantMap {
    /// The heated floor area, m2.
    pub floor_area: f64,
    /// Floor area per zone, m2; without it `excite` splits its heat equally.
    #[serde(default)]
    pub zone_areas: BTreeMap<String, f64>,
    /// The interface to run; default co-simulation where the FMU has it.
    #[serde(default)]
    pub interface: Option<MapInterface>,
    /// Run the FMU inside fsid: faster, but a crash in it ends fsid.
    #[serde(default)]
    pub in_process: bool,
    /// fsid output `T_<zone>` = FMU variable (K or degC).
    pub outputs: BTreeMap<String, String>,
    /// fsid input `Q_<zone>` = FMU variable (W).
    pub inputs: BTreeMap<String, String>,
    /// For a BOPTEST plant driven by setpoints (`--mpc-output setpoint`):
    /// the measurement of the heat each `Q_<zone>` input delivers, W.
    #[serde(default)]
    pub heat: BTreeMap<String, String>,
    /// FMU variable = value, set before initialization.
    #[serde(default)]
    pub parameters: BTreeMap<String, f64>,
    /// FMU input = weather signal ([`WeatherSignal`]).
    #[serde(default)]
    pub weather: BTreeMap<String, WeatherSignal>,
    /// How the `[weather]` inputs move between communication points (default linear).
    #[serde(default)]
    pub weather_interpolation: MapInterpolation,
}

/// A plant map that cannot be read, or says something impossible.
#[derive(Debug, thiserror::Error)]
pub enum PlantMapError {
    /// The file cannot be read.
    #[error("{file}: cannot read ({source})")]
    Read {
        /// The plant map's path.
        file: String,
        /// Why.
        source: std::io::Error,
    },
    /// Not TOML, or not the keys and types above.
    #[error("{file}: {message}")]
    Parse {
        /// The plant map's path.
        file: String,
        /// What the TOML parser says.
        message: String,
    },
    /// A number out of its range.
    #[error("{file}: {key} = {value}: expected {expected}")]
    Value {
        /// The plant map's path.
        file: String,
        /// The key, as the map writes it.
        key: String,
        /// Its value.
        value: f64,
        /// What it should be.
        expected: &'static str,
    },
    /// The zones' floor areas do not add up to the whole.
    #[error("{file}: zone_areas add up to {sum} m2, floor_area is {floor_area}: expected the same total")]
    ZoneAreas {
        /// The plant map's path.
        file: String,
        /// The sum of `zone_areas`, m2.
        sum: f64,
        /// `floor_area`, m2.
        floor_area: f64,
    },
    /// No `[outputs]` or no `[inputs]`.
    #[error("{file}: expected [outputs] (T_<zone> = FMU variable) and [inputs] (Q_<zone> = FMU variable)")]
    NoSignals {
        /// The plant map's path.
        file: String,
    },
    /// A table a plant needs (a Dymola plant: `[dymola]`) is missing.
    #[error("{file}: the plant map has no [{table}] table ({expected})")]
    NoTable {
        /// The plant map's path.
        file: String,
        /// The table's name.
        table: &'static str,
        /// The keys it should hold.
        expected: &'static str,
    },
}

/// An FMU that does not fit its plant map, or fails to start.
#[derive(Debug, thiserror::Error)]
pub enum FmuPlantError {
    /// A variable the map names is not in the FMU.
    #[error("{file}: no variable `{name}` ({role} in the plant map)")]
    NoVariable {
        /// The FMU's path.
        file: String,
        /// The variable's name in the FMU.
        name: String,
        /// What the map makes of it (an fsid signal, or "a parameter").
        role: String,
    },
    /// A variable the map names is not a Real.
    #[error("{file}: `{name}` is not a Real ({role} in the plant map)")]
    NotReal {
        /// The FMU's path.
        file: String,
        /// The variable's name in the FMU.
        name: String,
        /// What the map makes of it (an fsid signal, or "a parameter").
        role: String,
    },
    /// A `[weather]` entry that is no Real input of the FMU.
    #[error("{file}: no Real input `{name}` ([weather] in the plant map)")]
    NoWeatherInput {
        /// The FMU's path.
        file: String,
        /// The variable's name in the FMU.
        name: String,
    },
    /// A variable in a unit fsid cannot convert (`what`: the fsid signal it stands for).
    #[error("{file}: `{name}` is in {unit}: expected {expected} for {what}")]
    Unit {
        /// The FMU's path.
        file: String,
        /// The variable's name in the FMU.
        name: String,
        /// Its unit, as the FMU declares it.
        unit: String,
        /// The units fsid can convert from.
        expected: &'static str,
        /// The fsid signal it stands for.
        what: String,
    },
    /// The importer's error with the FMU's path, once: file errors name it
    /// already (and come from a worker as their text).
    #[error("{}", in_fmu(.file, .source))]
    Fmi {
        /// The FMU's path.
        file: String,
        /// The importer's error.
        source: fmi::FmiError,
    },
    /// The FMU cannot be opened (the error names the file).
    #[error(transparent)]
    Open(fmi::FmiError),
    /// Initialization failed.
    #[error("{file}: {source}")]
    Initialize {
        /// The FMU's path.
        file: String,
        /// The importer's error.
        source: fmi::FmiError,
    },
    /// A parameter of the map cannot be set.
    #[error("{file}: {name}: {source}")]
    Parameter {
        /// The FMU's path.
        file: String,
        /// The parameter's name in the FMU.
        name: String,
        /// The importer's error.
        source: fmi::FmiError,
    },
}

/// A signal of the weather file, for an FMU input.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
pub enum WeatherSignal {
    /// Dry-bulb temperature.
    Ta,
    /// Global horizontal irradiance.
    Isol,
    /// Direct normal irradiance.
    Idir,
    /// Diffuse horizontal irradiance.
    Idif,
    /// Wind speed.
    #[serde(rename = "wind_speed")]
    WindSpeed,
    /// Wind direction.
    #[serde(rename = "wind_direction")]
    WindDirection,
    /// Effective sky temperature.
    #[serde(rename = "T_sky")]
    TSky,
}

/// How the `[weather]` inputs move between communication points.
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MapInterpolation {
    /// Each step's start value, held over the step.
    Hold,
    /// Linear from each step's start to its end (the default).
    #[default]
    Linear,
}

/// Which of the FMU's interfaces to run.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MapInterface {
    /// FMI co-simulation: the FMU integrates itself.
    CoSimulation,
    /// FMI model exchange: fsid integrates the FMU's equations.
    ModelExchange,
}

/// A plant map's TOML, read and parsed but not yet checked: a plant that
/// adds its own table (Dymola's `[dymola]`) takes it out before
/// [`PlantMap::from_table`] sees the rest.
pub fn read_table(path: &Path) -> Result<toml::Table, PlantMapError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| PlantMapError::Read {
        file: file.clone(),
        source,
    })?;
    toml::from_str(&text).map_err(|e| PlantMapError::Parse {
        file,
        message: e.message().to_string(),
    })
}

impl PlantMap {
    /// Reads and checks the plant map at `path`.
    pub fn read(path: &Path) -> Result<Self, PlantMapError> {
        Self::from_table(read_table(path)?, &path.display().to_string())
    }

    /// The map in `table` (read from `file`), checked.
    pub fn from_table(table: toml::Table, file: &str) -> Result<Self, PlantMapError> {
        let map: PlantMap =
            toml::Value::Table(table)
                .try_into()
                .map_err(|e: toml::de::Error| PlantMapError::Parse {
                    file: file.to_string(),
                    message: e.message().to_string(),
                })?;
        map.check(file)?;
        Ok(map)
    }

    fn check(&self, file: &str) -> Result<(), PlantMapError> {
        let value = |key: String, value: f64, expected| PlantMapError::Value {
            file: file.to_string(),
            key,
            value,
            expected,
        };
        if self.floor_area.is_nan() || self.floor_area <= 0.0 {
            return Err(value(
                "floor_area".into(),
                self.floor_area,
                "the heated floor area in m2",
            ));
        }
        if let Some((zone, a)) = self
            .zone_areas
            .iter()
            .find(|(_, a)| a.is_nan() || **a <= 0.0)
        {
            return Err(value(
                format!("zone_areas.{zone}"),
                *a,
                "a floor area in m2",
            ));
        }
        let sum: f64 = self.zone_areas.values().sum();
        if !self.zone_areas.is_empty() && (sum - self.floor_area).abs() > 0.01 * self.floor_area {
            return Err(PlantMapError::ZoneAreas {
                file: file.to_string(),
                sum,
                floor_area: self.floor_area,
            });
        }
        if self.outputs.is_empty() || self.inputs.is_empty() {
            return Err(PlantMapError::NoSignals {
                file: file.to_string(),
            });
        }
        Ok(())
    }
}

/// An FMI 2.0 FMU as the plant.
pub struct FmuPlant {
    instance: Box<dyn Simulator>,
    outputs: Vec<String>,
    inputs: Vec<String>,
    output_refs: Vec<u32>,
    input_refs: Vec<u32>,
    /// Added to each output to give degC (-273.15 for kelvin).
    offsets: Vec<f64>,
    weather: Option<WeatherInputs>,
    /// Communication points are `origin + steps interval` (never a sum of
    /// steps, which drifts); a new interval starts a new origin.
    origin: f64,
    interval: f64,
    steps: u64,
    // After the instance: the unpacked folder outlives it.
    _fmu: Fmu,
}

impl FmuPlant {
    /// Opens the FMU, sets the map's parameters and initializes it at `start`.
    pub fn new(
        path: &Path,
        map: &PlantMap,
        start: f64,
        isolation: &Isolation,
        weather: &Weather,
    ) -> Result<Self, FmuPlantError> {
        let file = path.display().to_string();
        let fmi_error = |source| FmuPlantError::Fmi {
            file: file.clone(),
            source,
        };
        let fmu = Fmu::open(path).map_err(FmuPlantError::Open)?;
        let initialize = |source| FmuPlantError::Initialize {
            file: file.clone(),
            source,
        };
        let real = |name: &str, role: &str| -> Result<(u32, Option<String>), FmuPlantError> {
            let v = fmu
                .description
                .variable(name)
                .ok_or_else(|| FmuPlantError::NoVariable {
                    file: file.clone(),
                    name: name.to_string(),
                    role: role.to_string(),
                })?;
            if v.kind != VariableType::Real {
                return Err(FmuPlantError::NotReal {
                    file: file.clone(),
                    name: name.to_string(),
                    role: role.to_string(),
                });
            }
            Ok((v.value_reference, v.unit.clone()))
        };
        let (mut output_refs, mut offsets) = (vec![], vec![]);
        for (ours, theirs) in &map.outputs {
            let (r, unit) = real(theirs, ours)?;
            output_refs.push(r);
            offsets.push(match unit.as_deref() {
                Some("K") => -273.15,
                Some("degC") | None => 0.0,
                Some(u) => {
                    return Err(FmuPlantError::Unit {
                        file: file.clone(),
                        name: theirs.clone(),
                        unit: u.to_string(),
                        expected: "K or degC",
                        what: ours.clone(),
                    })
                }
            });
        }
        let input_refs = map
            .inputs
            .iter()
            .map(|(ours, theirs)| real(theirs, ours).map(|r| r.0))
            .collect::<Result<_, _>>()?;
        let weather = WeatherInputs::new(&fmu, map, weather)?;
        let kind = map.interface.map(|i| match i {
            MapInterface::CoSimulation => Kind::CoSimulation,
            MapInterface::ModelExchange => Kind::ModelExchange,
        });
        let mut instance = fmi::start(&fmu, kind, "fsid", isolation).map_err(fmi_error)?;
        for (name, value) in &map.parameters {
            let (r, _) = real(name, "a parameter")?;
            instance
                .set_real(&[r], &[*value])
                .map_err(|source| FmuPlantError::Parameter {
                    file: file.clone(),
                    name: name.clone(),
                    source,
                })?;
        }
        instance
            .enter_initialization(start, None, None)
            .map_err(initialize)?;
        // The weather at the start takes part in the initialization.
        if let Some(w) = &weather {
            w.apply(instance.as_mut(), start, None)
                .map_err(initialize)?;
        }
        instance.exit_initialization().map_err(initialize)?;
        Ok(Self {
            instance,
            outputs: map.outputs.keys().cloned().collect(),
            inputs: map.inputs.keys().cloned().collect(),
            output_refs,
            input_refs,
            offsets,
            weather,
            origin: start,
            interval: 0.0,
            steps: 0,
            _fmu: fmu,
        })
    }
}

impl Plant for FmuPlant {
    fn outputs(&self) -> &[String] {
        &self.outputs
    }

    fn inputs(&self) -> &[String] {
        &self.inputs
    }

    fn time(&self) -> f64 {
        self.origin + self.steps as f64 * self.interval
    }

    fn read(&mut self) -> Result<Vec<f64>, PlantError> {
        let mut y = vec![0.0; self.output_refs.len()];
        self.instance
            .get_real(&self.output_refs, &mut y)
            .map_err(|e| PlantError(e.to_string()))?;
        Ok(y.iter().zip(&self.offsets).map(|(v, o)| v + o).collect())
    }

    fn advance(&mut self, interval: f64, inputs: &[f64]) -> Result<(), PlantError> {
        if interval != self.interval {
            self.origin = self.time();
            (self.interval, self.steps) = (interval, 0);
        }
        let t = self.time();
        self.instance
            .set_real(&self.input_refs, inputs)
            .map_err(|e| PlantError(e.to_string()))?;
        if let Some(w) = &self.weather {
            w.apply(self.instance.as_mut(), t, Some(t + interval))
                .map_err(|e| PlantError(e.to_string()))?;
        }
        self.instance
            .do_step(t, interval)
            .map_err(|e| PlantError(e.to_string()))?;
        self.steps += 1;
        Ok(())
    }
}

/// An importer's error with the FMU's path, once: file errors name it
/// already (and come from a worker as their text).
fn in_fmu(file: &str, e: &fmi::FmiError) -> String {
    let text = e.to_string();
    if matches!(e, fmi::FmiError::File { .. }) || text.starts_with(file) {
        text
    } else {
        format!("{file}: {text}")
    }
}

impl Drop for FmuPlant {
    /// The FMU's log lines, on stderr through tracing: its warnings and
    /// errors as warnings, the rest only when asked (--verbose).
    fn drop(&mut self) {
        for line in self.instance.take_log() {
            if line.contains(" fmi2OK ") {
                tracing::info!("{line}");
            } else {
                tracing::warn!("{line}");
            }
        }
    }
}

/// The FMU inputs that take the weather: which signal, in the FMU's unit.
struct WeatherInputs {
    refs: Vec<u32>,
    signals: Vec<(WeatherSignal, Conversion)>,
    weather: Weather,
    interpolation: Interpolation,
}

/// From the weather's unit to the FMU's: value * scale + offset.
#[derive(Debug, Clone, Copy)]
struct Conversion {
    scale: f64,
    offset: f64,
}

impl WeatherSignal {
    fn of(self, w: &Sample) -> f64 {
        match self {
            WeatherSignal::Ta => w.dry_bulb,
            WeatherSignal::Isol => w.ghi,
            WeatherSignal::Idir => w.dni,
            WeatherSignal::Idif => w.dhi,
            WeatherSignal::WindSpeed => w.wind_speed,
            WeatherSignal::WindDirection => w.wind_direction,
            WeatherSignal::TSky => w.sky_temperature,
        }
    }

    /// From `a` to `b` in the FMU's unit: a direction the short way round.
    fn change(self, a: f64, b: f64, c: &Conversion) -> f64 {
        let d = b - a;
        if self != WeatherSignal::WindDirection {
            return d;
        }
        let turn = 360.0 * c.scale;
        d - turn * (d / turn).round()
    }

    /// The conversion into `unit` (None: the weather's own), or what was expected.
    fn into_unit(self, unit: Option<&str>) -> Result<Conversion, &'static str> {
        let same = Conversion {
            scale: 1.0,
            offset: 0.0,
        };
        match (self, unit) {
            (_, None) => Ok(same),
            (WeatherSignal::Ta | WeatherSignal::TSky, Some(u)) => match u {
                "degC" => Ok(same),
                "K" => Ok(Conversion {
                    scale: 1.0,
                    offset: 273.15,
                }),
                _ => Err("K or degC"),
            },
            (WeatherSignal::Isol | WeatherSignal::Idir | WeatherSignal::Idif, Some(u)) => match u {
                "W/m2" | "W.m-2" | "W/(m2)" => Ok(same),
                _ => Err("W/m2"),
            },
            (WeatherSignal::WindSpeed, Some(u)) => match u {
                "m/s" | "m.s-1" => Ok(same),
                _ => Err("m/s"),
            },
            (WeatherSignal::WindDirection, Some(u)) => match u {
                "deg" => Ok(same),
                "rad" => Ok(Conversion {
                    scale: std::f64::consts::PI / 180.0,
                    offset: 0.0,
                }),
                _ => Err("deg or rad"),
            },
        }
    }
}

impl WeatherInputs {
    /// The map's `[weather]`, checked against the FMU's inputs; None without one.
    fn new(fmu: &Fmu, map: &PlantMap, weather: &Weather) -> Result<Option<Self>, FmuPlantError> {
        if map.weather.is_empty() {
            return Ok(None);
        }
        let file = fmu.path.display().to_string();
        let (mut refs, mut signals) = (vec![], vec![]);
        for (name, signal) in &map.weather {
            let v = fmu
                .description
                .variable(name)
                .filter(|v| v.causality == "input" && v.kind == VariableType::Real)
                .ok_or_else(|| FmuPlantError::NoWeatherInput {
                    file: file.clone(),
                    name: name.clone(),
                })?;
            let conversion =
                signal
                    .into_unit(v.unit.as_deref())
                    .map_err(|expected| FmuPlantError::Unit {
                        file: file.clone(),
                        name: name.clone(),
                        unit: v.unit.clone().unwrap_or_default(),
                        expected,
                        what: format!("the weather's {signal:?}"),
                    })?;
            refs.push(v.value_reference);
            signals.push((*signal, conversion));
        }
        Ok(Some(Self {
            refs,
            signals,
            weather: weather.clone(),
            interpolation: match map.weather_interpolation {
                MapInterpolation::Hold => Interpolation::Hold,
                MapInterpolation::Linear => Interpolation::Linear,
            },
        }))
    }

    fn values(&self, t: f64) -> Vec<f64> {
        let w = self.weather.at(t);
        self.signals
            .iter()
            .map(|(s, c)| s.of(&w) * c.scale + c.offset)
            .collect()
    }

    /// The values at `t` and, linear, their rates to those at `next`.
    fn apply(
        &self,
        fmu: &mut dyn Simulator,
        t: f64,
        next: Option<f64>,
    ) -> Result<(), fmi::FmiError> {
        let now = self.values(t);
        fmu.set_real(&self.refs, &now)?;
        match (self.interpolation, next) {
            (Interpolation::Linear, Some(next)) => {
                let rates: Vec<f64> = self
                    .values(next)
                    .iter()
                    .zip(&now)
                    .zip(&self.signals)
                    .map(|((b, a), (signal, c))| signal.change(*a, *b, c) / (next - t))
                    .collect();
                fmu.set_real_input_derivatives(&self.refs, &rates)
            }
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weather_signals_go_into_the_fmus_units() {
        let ta = WeatherSignal::Ta.into_unit(Some("K")).unwrap();
        assert_eq!(20.0 * ta.scale + ta.offset, 293.15);
        let same = WeatherSignal::Ta.into_unit(Some("degC")).unwrap();
        assert_eq!(20.0 * same.scale + same.offset, 20.0);
        let rad = WeatherSignal::WindDirection.into_unit(Some("rad")).unwrap();
        assert!((180.0 * rad.scale - std::f64::consts::PI).abs() < 1e-15);
        assert_eq!(
            WeatherSignal::Isol.into_unit(Some("K")).unwrap_err(),
            "W/m2"
        );
        assert_eq!(
            WeatherSignal::Ta.into_unit(Some("W/m2")).unwrap_err(),
            "K or degC"
        );
    }

    #[test]
    fn a_wind_direction_changes_the_short_way_round() {
        let deg = WeatherSignal::WindDirection.into_unit(Some("deg")).unwrap();
        // From 350 to 10 degrees is +20, not -340.
        assert_eq!(WeatherSignal::WindDirection.change(350.0, 10.0, &deg), 20.0);
        assert_eq!(
            WeatherSignal::WindDirection.change(10.0, 350.0, &deg),
            -20.0
        );
        let rad = WeatherSignal::WindDirection.into_unit(Some("rad")).unwrap();
        let (a, b) = (350.0 * rad.scale, 10.0 * rad.scale);
        let d = WeatherSignal::WindDirection.change(a, b, &rad);
        assert!((d - 20.0 * rad.scale).abs() < 1e-12, "{d}");
        // Other signals change as they do.
        assert_eq!(WeatherSignal::Ta.change(350.0, 10.0, &deg), -340.0);
    }
}
