//! A test case: what `select` starts. Each is one small TOML file (see
//! `testcases/house.toml`, the built-in one): the plant, its limits, the
//! baseline, the comfort schedule, the price scenarios and the time periods.
//! The point names follow BOPTEST's convention, built from the zone names.
//!
//! The plant is fsid's emulator (the file's `building`, else the built-in
//! house) or one that a `[plant]` table names by its `kind`: this crate
//! knows only the emulator, the program that serves hands it the other
//! kinds ([`PlantKind`], in [`Defaults::kinds`]; `fsid serve` wires
//! EnergyPlus in), so that the server does not depend on them.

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
    /// A plant of another kind than the emulator: `kind` and its own keys.
    plant: Option<toml::Table>,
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

/// Makes the plant of one test at a start time, s. A plant may begin
/// earlier than asked (an EnergyPlus model begins at a midnight): the test
/// warms it up under the baseline from its own time on.
pub type PlantFactory = Arc<dyn Fn(f64) -> Result<Box<dyn Plant + Send>, String> + Send + Sync>;

/// A plant that a test case's `[plant]` table names by its `kind`, as the
/// program that serves makes it.
pub trait PlantKind: Send + Sync {
    /// The `kind` it answers to (`energyplus`).
    fn kind(&self) -> &str;
    /// The plant of test case `case` from its `[plant]` table (less
    /// `kind`; paths relative to `folder`), on `weather`, the test case's
    /// weather file where it names one. An error names the key, not the
    /// file (the caller adds the file and the test case).
    fn read(
        &self,
        case: &str,
        table: &toml::Table,
        folder: &Path,
        weather: Option<&Path>,
    ) -> Result<ServedPlant, String>;
}

/// What a test case needs to know of a plant of another kind.
pub struct ServedPlant {
    /// Its zones, in its inputs' and outputs' order.
    pub zones: Vec<String>,
    /// The floor area the KPIs count per, m2.
    pub floor_area: f64,
    /// Its own step, s, where it moves only in whole ones.
    pub timestep: Option<f64>,
    /// How to make it, once per test.
    pub plant: PlantFactory,
}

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
    /// The plant's own step, s, where it moves only in whole ones (the
    /// test's internal step then, and every step and warm-up a whole
    /// number of it); `None`: any, run in steps of at most a minute.
    pub timestep: Option<f64>,
}

/// The building and weather a test case gets when its file names none.
pub struct Defaults {
    /// The building of a test case whose file names none.
    pub building: Building,
    /// The weather of a test case whose file names none.
    pub weather: Weather,
    /// The plant kinds a `[plant]` table may name besides the emulator.
    pub kinds: Vec<Arc<dyn PlantKind>>,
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
        let served = match &f.plant {
            Some(table) => other_kind(file, &f, table, folder, defaults)?,
            None => emulator(file, &f, folder, defaults, &weather)?,
        };
        Ok(TestCase {
            name: f.name,
            description: f.description,
            zones: served.zones,
            floor_area: served.floor_area,
            weather,
            comfort,
            initial: f.initial,
            heat_max: f.heat_max,
            baseline_power: f.baseline_power,
            step: f.step,
            prices: f.prices,
            time_periods: f.time_periods,
            plant: served.plant,
            timestep: served.timestep,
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

/// The emulator on the file's building (else the default one) and weather.
fn emulator(
    file: &str,
    f: &TestCaseFile,
    folder: &Path,
    defaults: &Defaults,
    weather: &Weather,
) -> Result<ServedPlant, String> {
    let building = match &f.building {
        Some(p) => Building::read(&folder.join(p)).map_err(|e| format!("{file}: building: {e}"))?,
        None => defaults.building.clone(),
    };
    let (initial, weather, zones, floor_area) = (
        f.initial,
        weather.clone(),
        building.zones.iter().map(|z| z.name.clone()).collect(),
        building.floor_area(),
    );
    Ok(ServedPlant {
        zones,
        floor_area,
        timestep: None,
        plant: Arc::new(move |start| {
            Ok(Box::new(EmulatorPlant::new(
                building.clone(),
                weather.clone(),
                start,
                initial,
            )) as Box<dyn Plant + Send>)
        }),
    })
}

/// The plant of a `[plant]` table, by the kind its `kind` names.
fn other_kind(
    file: &str,
    f: &TestCaseFile,
    table: &toml::Table,
    folder: &Path,
    defaults: &Defaults,
) -> Result<ServedPlant, String> {
    let case = format!("{file}: test case `{}`", f.name);
    let known: Vec<&str> = defaults.kinds.iter().map(|k| k.kind()).collect();
    let expected = if known.is_empty() {
        "this server knows no plant kinds but the emulator (no [plant] table)".to_string()
    } else {
        format!("expected kind = {}", known.join(" or "))
    };
    if f.building.is_some() {
        return Err(format!(
            "{case}: both `building` and [plant]: expected one (the emulator's building, or a plant of another kind)"
        ));
    }
    let name = match table.get("kind") {
        Some(toml::Value::String(k)) => k.as_str(),
        Some(v) => {
            return Err(format!(
                "{case}: plant.kind is {} {}: {expected}",
                article(v.type_str()),
                v.type_str()
            ))
        }
        None => return Err(format!("{case}: missing key `plant.kind`: {expected}")),
    };
    let Some(kind) = defaults.kinds.iter().find(|k| k.kind() == name) else {
        return Err(format!("{case}: plant.kind = \"{name}\": {expected}"));
    };
    let mut rest = table.clone();
    rest.remove("kind");
    let weather = f.weather.as_ref().map(|w| folder.join(w));
    let served = kind
        .read(&f.name, &rest, folder, weather.as_deref())
        .map_err(|e| format!("{case}: {e}"))?;
    if let Some(dt) = served.timestep {
        let mut spans = vec![("step".to_string(), f.step)];
        for (n, p) in &f.time_periods {
            for (key, v) in [
                ("start", p.start),
                ("warmup", p.warmup),
                ("length", p.length),
            ] {
                spans.push((format!("time_periods.{n}.{key}"), v));
            }
        }
        if let Some((key, v)) = spans.into_iter().find(|(_, v)| !whole(*v, dt)) {
            return Err(format!(
                "{case}: {key} = {v}: expected a whole number of the plant's timestep ({dt} s)"
            ));
        }
    }
    Ok(served)
}

fn article(word: &str) -> &'static str {
    if word.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    }
}

/// Whether `span` is a whole number (0 included) of `step`.
pub fn whole(span: f64, step: f64) -> bool {
    let n = span / step;
    n >= -1e-9 && (n - n.round()).abs() < 1e-6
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
