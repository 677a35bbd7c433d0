//! A test case: what `select` starts. Each is one small TOML file (see
//! `testcases/house.toml`, the built-in one): the plant, its limits, the
//! baseline, the comfort schedule, the price scenarios and the time periods.
//! The point names follow BOPTEST's convention, built from the zone names.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use closed_loop::comfort::ComfortSchedule;
use closed_loop::plant::Plant;
use emulator::Building;
use plants::emulator::EmulatorPlant;
use serde::Deserialize;
use weather::Weather;

use crate::price::Prices;

/// The built-in test case's description.
pub const HOUSE: &str = include_str!("../testcases/house.toml");

/// Two weeks: BOPTEST's length of a time period.
pub const PERIOD_LENGTH: f64 = 14.0 * 86_400.0;

/// A BOPTEST time period: when the test starts and how long it runs.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimePeriod {
    /// When the period starts, s of the weather's year.
    pub start: f64,
    /// Warm-up under the baseline before it, s.
    pub warmup: f64,
    /// s; default two weeks.
    #[serde(default = "period_length")]
    pub length: f64,
}

fn period_length() -> f64 {
    PERIOD_LENGTH
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TestCaseFile {
    name: String,
    #[serde(default)]
    description: String,
    building: Option<PathBuf>,
    weather: Option<PathBuf>,
    comfort: Option<PathBuf>,
    #[serde(default = "initial")]
    initial: f64,
    #[serde(default = "heat_max")]
    heat_max: f64,
    #[serde(default = "heat_max")]
    baseline_power: f64,
    #[serde(default = "step")]
    step: f64,
    prices: Prices,
    #[serde(default)]
    time_periods: BTreeMap<String, TimePeriod>,
}

fn initial() -> f64 {
    20.0
}
fn heat_max() -> f64 {
    2000.0
}
fn step() -> f64 {
    3600.0
}

/// Makes the plant of one test at a start time, s.
pub type PlantFactory = Arc<dyn Fn(f64) -> Box<dyn Plant + Send> + Send + Sync>;

/// A test case, read and checked.
#[derive(Clone)]
pub struct TestCase {
    /// The test case's name (its `testid` prefix).
    pub name: String,
    /// What it is, for `GET /name` and the listing.
    pub description: String,
    /// The zones, in the plant's order.
    pub zones: Vec<String>,
    /// m2, for `ener_tot` and `cost_tot`.
    pub floor_area: f64,
    /// The weather the plant runs on and the forecasts come from.
    pub weather: Weather,
    /// The comfort bounds the KPIs count discomfort against.
    pub comfort: ComfortSchedule,
    /// Every node of the plant at the start of the warm-up, degC.
    pub initial: f64,
    /// W per zone.
    pub heat_max: f64,
    /// The thermostat's heat when on, W per zone.
    pub baseline_power: f64,
    /// The default step, s.
    pub step: f64,
    /// The electricity prices per scenario.
    pub prices: Prices,
    /// The time periods by name (`peak_heat_day`, ...).
    pub time_periods: BTreeMap<String, TimePeriod>,
    /// How to make the plant (a fresh one per test).
    pub plant: PlantFactory,
}

/// The building and weather a test case gets when its file names none.
pub struct Defaults {
    /// The building of a test case whose file names none.
    pub building: Building,
    /// The weather of a test case whose file names none.
    pub weather: Weather,
}

impl TestCase {
    /// Reads a test case file; relative paths in it are from its folder.
    pub fn read(path: &Path, defaults: &Defaults) -> Result<TestCase, String> {
        let file = path.display().to_string();
        let text =
            std::fs::read_to_string(path).map_err(|e| format!("{file}: cannot read it ({e})"))?;
        Self::parse(
            &file,
            &text,
            path.parent().unwrap_or(Path::new(".")),
            defaults,
        )
    }

    /// Parses a test case's TOML; `file` names it in errors.
    pub fn parse(
        file: &str,
        text: &str,
        folder: &Path,
        defaults: &Defaults,
    ) -> Result<TestCase, String> {
        let f = file_of(file, text)?;
        let near = |p: &PathBuf| folder.join(p);
        let building = match &f.building {
            Some(p) => Building::read(&near(p)).map_err(|e| format!("{file}: building: {e}"))?,
            None => defaults.building.clone(),
        };
        let weather = match &f.weather {
            Some(p) => Weather::read(&near(p)).map_err(|e| format!("{file}: weather: {e}"))?,
            None => defaults.weather.clone(),
        };
        let comfort = match &f.comfort {
            Some(p) => {
                ComfortSchedule::read(&near(p)).map_err(|e| format!("{file}: comfort: {e}"))?
            }
            None => ComfortSchedule::default(),
        };
        check(file, &f)?;
        let (initial, plant_weather, plant_building) =
            (f.initial, weather.clone(), building.clone());
        Ok(TestCase {
            name: f.name,
            description: f.description,
            zones: building.zones.iter().map(|z| z.name.clone()).collect(),
            floor_area: building.floor_area(),
            weather,
            comfort,
            initial,
            heat_max: f.heat_max,
            baseline_power: f.baseline_power,
            step: f.step,
            prices: f.prices,
            time_periods: f.time_periods,
            plant: Arc::new(move |start| {
                Box::new(EmulatorPlant::new(
                    plant_building.clone(),
                    plant_weather.clone(),
                    start,
                    initial,
                ))
            }),
        })
    }

    /// The built-in test case: the nine-zone house on the Uccle TMY.
    pub fn house(defaults: &Defaults) -> TestCase {
        Self::parse(
            "testcases/house.toml (built in)",
            HOUSE,
            Path::new("."),
            defaults,
        )
        .expect("the built-in test case is valid")
    }

    /// The control point of `zone`'s heating power, W.
    pub fn input_u(&self, zone: usize) -> String {
        format!("oveHeaZon_{}_u", self.zones[zone])
    }

    /// The point that says whether `zone`'s heating input is overridden.
    pub fn input_activate(&self, zone: usize) -> String {
        format!("oveHeaZon_{}_activate", self.zones[zone])
    }

    /// The zone's air temperature setpoint, K, as BOPTEST's test cases name theirs.
    pub fn setpoint_u(&self, zone: usize) -> String {
        format!("oveTSetZon_{}_u", self.zones[zone])
    }

    /// The activation point of [`TestCase::setpoint_u`].
    pub fn setpoint_activate(&self, zone: usize) -> String {
        format!("oveTSetZon_{}_activate", self.zones[zone])
    }
}

/// The test case's TOML, read; an error names the file, the test case
/// (its `name`, where it has one) and the key (serde's messages say which
/// field is missing but not in which table).
fn file_of(file: &str, text: &str) -> Result<TestCaseFile, String> {
    let table: toml::Table =
        toml::from_str(text).map_err(|e| format!("{file}: {}", e.message()))?;
    let case = match table.get("name").and_then(|n| n.as_str()) {
        Some(name) => format!("{file}: test case `{name}`"),
        None => {
            return Err(format!(
                "{file}: missing key `name`: expected the test case's name, as select takes it"
            ))
        }
    };
    match table.get("prices") {
        None => {
            return Err(format!(
                "{case}: missing key `prices`: expected a [prices] table with constant, dynamic and highly_dynamic"
            ))
        }
        Some(toml::Value::Table(p)) => {
            if let Some(key) = ["constant", "dynamic", "highly_dynamic"]
                .into_iter()
                .find(|k| !p.contains_key(*k))
            {
                return Err(format!(
                    "{case}: missing key `prices.{key}`: expected {}",
                    if key == "constant" {
                        "a price per kWh"
                    } else {
                        "24 hourly prices per kWh"
                    }
                ));
            }
        }
        Some(_) => {
            return Err(format!(
                "{case}: `prices` is not a table: expected [prices] with constant, dynamic and highly_dynamic"
            ))
        }
    }
    toml::Value::Table(table)
        .try_into::<TestCaseFile>()
        .map_err(|e| format!("{case}: {}", e.message()))
}

fn check(file: &str, f: &TestCaseFile) -> Result<(), String> {
    let positive = [("heat_max", f.heat_max), ("step", f.step)];
    for (key, v) in positive {
        if !(v.is_finite() && v > 0.0) {
            return Err(format!("{file}: {key} = {v}: expected a positive number"));
        }
    }
    if !(f.baseline_power.is_finite() && (0.0..=f.heat_max).contains(&f.baseline_power)) {
        return Err(format!(
            "{file}: baseline_power = {}: expected 0 to heat_max ({}) W",
            f.baseline_power, f.heat_max
        ));
    }
    f.prices
        .check()
        .map_err(|e| format!("{file}: [prices] {e}"))?;
    for (name, p) in &f.time_periods {
        if !(p.start >= 0.0 && p.warmup >= 0.0 && p.length > 0.0) {
            return Err(format!(
                "{file}: [time_periods.{name}]: expected start >= 0, warmup >= 0 and length > 0, s"
            ));
        }
    }
    Ok(())
}

/// The `*.toml` test cases of a folder, by name order of the files.
pub fn read_folder(dir: &Path, defaults: &Defaults) -> Result<Vec<TestCase>, String> {
    let entries = std::fs::read_dir(dir).map_err(|e| {
        format!(
            "--testcases {}: cannot read the folder ({e})",
            dir.display()
        )
    })?;
    let mut paths: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    paths.iter().map(|p| TestCase::read(p, defaults)).collect()
}
