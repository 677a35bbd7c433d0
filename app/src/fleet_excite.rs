//! The design of `fsid fleet excite N --seed S` (and of Python's
//! `fsid.fleet.excite`): a synthetic fleet of N single-family houses for
//! fleet identification's tests and benchmarks, the same from both front
//! ends. Each house is one zone (`house`) drawn from the ranges in
//! [`RANGES`] (footprint, storeys, orientation, glazing, insulation, air
//! change, internal mass, heater size) on one of the shipped climates,
//! excited as `fsid excite` does (the hysteresis thermostat at the house's
//! heater power). Each house comes with its building (emulator TOML, for
//! `fsid excite --building`) and its truth (what was drawn and the
//! heat-loss coefficients computed from the building description by the
//! emulator's network, ISO 6946). The data hold the internal gains the
//! house's schedule put in (`Qg_house`, W: known heat that a fit takes into
//! the air node) and begin after a settling week ([`settling_days`]). House
//! `i` depends on the seed and `i` only (its own random stream), not on N.
//! The front ends write the files (the CLI) or the DataFrames (Python).

use emulator::network::Network;
use emulator::Building;
use fsid_base::settings::SettingsError;
use plants::emulator::EmulatorPlant;
use plants::excite::{excite, Excitation, ExciteError, ExciteSettings, House};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;
use weather::{Weather, WeatherError};

/// The shipped climates a house is drawn on: (name, format, text).
const CLIMATES: [(&str, &str, &str); 3] = [
    ("Uccle", "tmy", plants::defaults::DEFAULT_WEATHER),
    (
        "Chicago",
        "mos",
        include_str!("../../datasets/weather/USA_IL_Chicago-OHare.Intl.AP.725300_TMY3.mos"),
    ),
    (
        "Greensboro",
        "csv",
        include_str!("../../datasets/weather/723170TYA.CSV"),
    ),
];

/// The documented ranges (docs/guide/fleets-and-python.md, "A synthetic fleet"), each drawn uniformly.
pub struct Ranges {
    /// Footprint, m.
    pub length: (f64, f64),
    pub width: (f64, f64),
    /// Storey height, m.
    pub storey_height: (f64, f64),
    /// Window area over the gross façade area.
    pub glazing_ratio: (f64, f64),
    /// Window U-value (W/(m2 K)) and g-value.
    pub window_u: (f64, f64),
    pub window_g: (f64, f64),
    /// Mineral wool in the walls and roof, PUR under the floor, m.
    pub wall_insulation: (f64, f64),
    pub roof_insulation: (f64, f64),
    pub floor_insulation: (f64, f64),
    /// Air changes per hour.
    pub infiltration: (f64, f64),
    pub ventilation: (f64, f64),
    /// Furniture and internal mass, J/(K m2) of floor.
    pub furniture: (f64, f64),
    /// Heater power over the design heat loss at 21 degC in, -10 out.
    pub heater_oversize: (f64, f64),
}

pub const RANGES: Ranges = Ranges {
    length: (7.0, 13.0),
    width: (6.0, 10.0),
    storey_height: (2.5, 2.9),
    glazing_ratio: (0.10, 0.35),
    window_u: (0.8, 2.9),
    window_g: (0.40, 0.75),
    wall_insulation: (0.02, 0.20),
    roof_insulation: (0.04, 0.30),
    floor_insulation: (0.01, 0.12),
    infiltration: (0.1, 0.6),
    ventilation: (0.0, 0.4),
    furniture: (10_000.0, 40_000.0),
    heater_oversize: (1.2, 2.0),
};

/// The outside design temperature the heater is sized for, degC.
const DESIGN_OUTSIDE: f64 = -10.0;
const DESIGN_INSIDE: f64 = 21.0;
/// Shares of the glazing on the front (the drawn azimuth), back and each side.
const GLAZING_SHARES: [f64; 4] = [0.4, 0.15, 0.3, 0.15];
/// The pitch of the two-slope roof, degrees.
const ROOF_TILT: f64 = 35.0;

/// One house as drawn.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Design {
    pub climate: String,
    pub storeys: u32,
    pub length: f64,
    pub width: f64,
    pub storey_height: f64,
    /// Degrees clockwise from north the front façade faces.
    pub azimuth: f64,
    pub glazing_ratio: f64,
    pub window_u: f64,
    pub window_g: f64,
    pub wall_insulation: f64,
    pub roof_insulation: f64,
    pub floor_insulation: f64,
    pub infiltration: f64,
    pub ventilation: f64,
    pub furniture: f64,
    pub heater_oversize: f64,
}

/// A house's truth: what was drawn and what follows from it.
#[derive(Debug, Clone, Serialize)]
pub struct Truth {
    pub building: String,
    pub seed: u64,
    #[serde(flatten)]
    pub design: Design,
    /// m2 of heated floor.
    pub floor_area: f64,
    /// W, the thermostat's power when on.
    pub heater_power: f64,
    /// Heat-loss coefficient, W/K: envelope (ISO 6946), air change and ground.
    pub ua: f64,
    /// The part to the outside air (walls, windows, roof, air change), W/K.
    pub ua_ambient: f64,
    /// Of which by air change, W/K.
    pub ua_air: f64,
    /// The part through the ground floor to the undisturbed ground, W/K.
    pub ua_ground: f64,
    /// Every node's heat capacity summed, J/K.
    pub capacity: f64,
}

/// A uniform draw, rounded to `unit` (a house is built to the centimetre,
/// the millimetre of insulation ...), so that its file reads as drawn.
fn draw(rng: &mut ChaCha8Rng, (lo, hi): (f64, f64), unit: f64) -> f64 {
    let v = lo + (hi - lo) * rng.random::<f64>();
    ((v / unit).round() * unit).clamp(lo, hi)
}

/// House `i` of the fleet of seed `seed`: its own stream of the seed's generator.
pub fn design(seed: u64, i: usize) -> Design {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(i as u64);
    let r = &RANGES;
    let climate = CLIMATES[rng.random_range(0..CLIMATES.len())].0.to_string();
    Design {
        climate,
        storeys: rng.random_range(1..=2),
        length: draw(&mut rng, r.length, 0.01),
        width: draw(&mut rng, r.width, 0.01),
        storey_height: draw(&mut rng, r.storey_height, 0.01),
        azimuth: draw(&mut rng, (0.0, 359.9), 0.1),
        glazing_ratio: draw(&mut rng, r.glazing_ratio, 0.001),
        window_u: draw(&mut rng, r.window_u, 0.01),
        window_g: draw(&mut rng, r.window_g, 0.01),
        wall_insulation: draw(&mut rng, r.wall_insulation, 0.001),
        roof_insulation: draw(&mut rng, r.roof_insulation, 0.001),
        floor_insulation: draw(&mut rng, r.floor_insulation, 0.001),
        infiltration: draw(&mut rng, r.infiltration, 0.01),
        ventilation: draw(&mut rng, r.ventilation, 0.01),
        furniture: draw(&mut rng, r.furniture, 100.0),
        heater_oversize: draw(&mut rng, r.heater_oversize, 0.01),
    }
}

/// The building file of a design, heater aside (in emulator's TOML, so a
/// user can rerun it with `fsid excite --building`).
pub fn building_toml(name: &str, d: &Design) -> String {
    let footprint = d.length * d.width;
    let height = d.storeys as f64 * d.storey_height;
    let mut s = format!(
        "# fsid fleet excite: house `{name}` on the {} climate; see its .truth.json.\n\
name = \"{name}\"\n\n[defaults]\nfurniture = {}\n\n",
        d.climate, d.furniture
    );
    s += MATERIALS;
    s += &format!(
        "[constructions.outer_wall]\nlayers = [\n  {{ material = \"brick\", thickness = 0.09 }},\n  {{ material = \"mineral_wool\", thickness = {} }},\n  {{ material = \"concrete_block\", thickness = 0.14 }},\n  {{ material = \"plaster\", thickness = 0.015 }},\n]\n\n",
        d.wall_insulation
    );
    s += &format!(
        "[constructions.roof]\nlayers = [\n  {{ material = \"osb\", thickness = 0.018 }},\n  {{ material = \"mineral_wool\", thickness = {} }},\n  {{ material = \"gypsum_board\", thickness = 0.0125 }},\n]\n\n",
        d.roof_insulation
    );
    s += &format!(
        "[constructions.ground_floor]\nlayers = [\n  {{ material = \"concrete\", thickness = 0.15 }},\n  {{ material = \"pur\", thickness = {} }},\n  {{ material = \"screed\", thickness = 0.06 }},\n  {{ material = \"tiles\", thickness = 0.01 }},\n]\n\n",
        d.floor_insulation
    );
    s += "[schedules.residential]\nwatts_per_m2 = [1, 1, 1, 1, 1, 1, 3, 4, 3, 2, 2, 2, 2, 2, 2, 2, 3, 4, 5, 5, 4, 3, 2, 1]\n\n";
    s += &format!(
        "[[zones]]\nname = \"house\"\nfloor_area = {}\nvolume = {}\ninfiltration = {}\nventilation = {}\ngains = \"residential\"\n\n",
        footprint * d.storeys as f64,
        footprint * height,
        d.infiltration,
        d.ventilation
    );
    let facades = [d.length, d.width, d.length, d.width];
    let gross: f64 = facades.iter().sum::<f64>() * height;
    for (k, (&wide, share)) in facades.iter().zip(GLAZING_SHARES).enumerate() {
        let area = wide * height;
        let glazed = (gross * d.glazing_ratio * share).min(0.8 * area);
        s += &format!(
            "[[outer]]\nzone = \"house\"\nconstruction = \"outer_wall\"\narea = {area}\nazimuth = {}\ntilt = 90.0\nwindows = [{{ area = {glazed}, u_value = {}, g_value = {}, frame = 0.25 }}]\n\n",
            (d.azimuth + 90.0 * k as f64) % 360.0,
            d.window_u,
            d.window_g
        );
    }
    let slope = footprint / 2.0 / ROOF_TILT.to_radians().cos();
    for k in [0.0, 180.0] {
        s += &format!(
            "[[outer]]\nzone = \"house\"\nconstruction = \"roof\"\narea = {slope}\nazimuth = {}\ntilt = {ROOF_TILT}\n\n",
            (d.azimuth + k) % 360.0
        );
    }
    s += &format!(
        "[[ground_floors]]\nzone = \"house\"\nconstruction = \"ground_floor\"\narea = {footprint}\n"
    );
    s
}

const MATERIALS: &str = "[materials]
brick = { conductivity = 0.9, density = 1850.0, specific_heat = 840.0 }
mineral_wool = { conductivity = 0.035, density = 30.0, specific_heat = 840.0 }
concrete_block = { conductivity = 0.6, density = 1200.0, specific_heat = 840.0 }
plaster = { conductivity = 0.4, density = 1000.0, specific_heat = 1000.0 }
osb = { conductivity = 0.13, density = 600.0, specific_heat = 1700.0 }
gypsum_board = { conductivity = 0.25, density = 900.0, specific_heat = 1000.0 }
concrete = { conductivity = 2.1, density = 2400.0, specific_heat = 1000.0 }
pur = { conductivity = 0.025, density = 35.0, specific_heat = 1400.0 }
screed = { conductivity = 1.4, density = 2000.0, specific_heat = 1000.0 }
tiles = { conductivity = 1.3, density = 2300.0, specific_heat = 840.0 }

";

/// The truth of a house from its building, as the emulator's network sees it.
pub fn truth(name: &str, seed: u64, design: Design, b: &Building) -> Truth {
    let ua = Network::build(b).ua;
    let mut above = b.clone();
    above.ground_floors.clear();
    let ua_ambient = Network::build(&above).ua;
    above.outer.clear();
    let ua_air = Network::build(&above).ua;
    let net = Network::build(b);
    let heater_power =
        (design.heater_oversize * ua * (DESIGN_INSIDE - DESIGN_OUTSIDE) / 100.0).round() * 100.0;
    Truth {
        building: name.to_string(),
        seed,
        floor_area: b.floor_area(),
        heater_power,
        ua,
        ua_ambient,
        ua_air,
        ua_ground: ua - ua_ambient,
        capacity: net.capacity.iter().sum(),
        design,
    }
}

/// What a fleet is asked to be: `fsid fleet excite`'s flags, Python's
/// keywords. `Default` holds the defaults of both.
#[derive(Debug, Clone, PartialEq)]
pub struct FleetExcite {
    /// How many houses.
    pub count: usize,
    /// Seed of the draws and of the measurement noise.
    pub seed: u64,
    /// Day of the year of the first sample (1 = 1 January).
    pub start_day: f64,
    /// Days of data.
    pub days: f64,
    /// Seconds between samples.
    pub step: f64,
    /// Standard deviation of the measurement noise, degC.
    pub noise: f64,
}

impl Default for FleetExcite {
    fn default() -> Self {
        Self {
            count: 1,
            seed: 0,
            start_day: 8.0,
            days: 14.0,
            step: 900.0,
            noise: 0.3,
        }
    }
}

/// The largest fleet, houses (as `fsid fleet excite` takes it).
pub const MAX_HOUSES: usize = 100_000;

/// Why a fleet could not be made; settings errors name the field.
#[derive(Debug, thiserror::Error)]
pub enum FleetError {
    /// A field out of its range.
    #[error(transparent)]
    Settings(#[from] SettingsError),
    /// A shipped climate did not read.
    #[error(transparent)]
    Weather(#[from] WeatherError),
    /// A drawn building did not read.
    #[error(transparent)]
    Building(#[from] emulator::BuildingError),
    /// The excitation failed.
    #[error(transparent)]
    Excite(#[from] ExciteError),
    /// The shipped weather does not cover the run.
    #[error("{0}")]
    Uncovered(String),
}

/// One house made: its name, building file, truth and data.
#[derive(Debug, Clone)]
pub struct FleetHouse {
    /// `house_0001` for the first.
    pub name: String,
    /// Its building, in emulator's TOML.
    pub building: String,
    pub truth: Truth,
    /// Its samples as computed (`Excitation::rounded` for the CSV).
    pub data: Excitation,
}

impl FleetExcite {
    /// The fields in their ranges (the settings of each house's excitation included).
    pub fn validate(&self) -> Result<(), FleetError> {
        fsid_base::settings::count("count", self.count, 1, MAX_HOUSES, "houses")?;
        // As asked (the messages show the values given), then as each house runs them.
        ExciteSettings {
            start_day: self.start_day,
            days: self.days,
            ..self.excite_settings(0)
        }
        .validate()?;
        Ok(self.excite_settings(0).validate()?)
    }

    /// House `i`'s excitation: its settling run before the data, its own noise seed.
    fn excite_settings(&self, i: usize) -> ExciteSettings {
        let settle = settling_days(self.start_day);
        ExciteSettings {
            start_day: self.start_day - settle,
            days: self.days + settle,
            step: self.step,
            seed: self.seed.wrapping_mul(1_000_003).wrapping_add(i as u64),
            noise: self.noise,
            band: (21.0, 23.0),
            power: 0.0,
        }
    }

    /// House `i` (from 0): drawn, built and excited.
    pub fn house(&self, i: usize) -> Result<FleetHouse, FleetError> {
        self.validate()?;
        self.house_on(i, &climates()?)
    }

    /// House `i` on the shipped climates read once ([`climates`]).
    fn house_on(&self, i: usize, climates: &[(&str, Weather)]) -> Result<FleetHouse, FleetError> {
        let name = format!("house_{:04}", i + 1);
        let design = design(self.seed, i);
        let toml = building_toml(&name, &design);
        let b = Building::parse(&format!("{name}.toml"), &toml)?;
        let weather = climates
            .iter()
            .find(|(n, _)| *n == design.climate)
            .map(|(_, w)| w)
            .expect("a design's climate is one of CLIMATES");
        let truth = truth(&name, self.seed, design, &b);
        let settings = ExciteSettings {
            power: truth.heater_power,
            ..self.excite_settings(i)
        };
        settings.validate()?;
        let span = settings.span();
        covers(weather, span)?;
        let zones = vec!["house".to_string()];
        let areas: Vec<f64> = b.zones.iter().map(|z| z.floor_area).collect();
        let house = House {
            plant: Box::new(EmulatorPlant::new(b.clone(), weather.clone(), span.0, 20.0)),
            zones: &zones,
            floor_areas: &areas,
            sensor: 0,
            weather,
        };
        let mut data = excite(house, &settings, &mut || {})?;
        data.add_internal_gains(&b, &zones, settings.step)?;
        let start = (self.start_day - 1.0) * 86_400.0;
        data.rows.retain(|r| r[0] >= start - 1e-6);
        Ok(FleetHouse {
            name,
            building: toml,
            truth,
            data,
        })
    }

    /// Every house, in parallel (rayon), each handed to `each` as it is
    /// made (the CLI writes it, Python keeps it); the truths in house order.
    pub fn run<E>(&self, each: impl Fn(FleetHouse) -> Result<(), E> + Sync) -> Result<Vec<Truth>, E>
    where
        E: From<FleetError> + Send,
    {
        self.validate()?;
        let climates = climates()?;
        (0..self.count)
            .into_par_iter()
            .map(|i| {
                let h = self.house_on(i, &climates)?;
                let truth = h.truth.clone();
                each(h)?;
                Ok(truth)
            })
            .collect()
    }
}

/// The weather must cover `(from, to)`, as `fsid excite` checks it without `--weather-hold`.
fn covers(weather: &Weather, (from, to): (f64, f64)) -> Result<(), FleetError> {
    match weather.first_uncovered(from, to) {
        None => Ok(()),
        Some(t) => Err(FleetError::Uncovered(format!(
            "the weather: does not cover the run: no weather at t = {t} s (day {:.2}); the file runs from {} s to {} s, the run (warm-up included) from {from} s to {to} s (--weather-hold holds its last values)",
            t / 86_400.0 + 1.0,
            weather.time[0],
            weather.time[weather.time.len() - 1]
        ))),
    }
}

/// Every shipped climate, read, by name.
fn climates() -> Result<Vec<(&'static str, Weather)>, FleetError> {
    CLIMATES
        .iter()
        .map(|(label, ext, text)| {
            Ok((
                *label,
                Weather::parse(&format!("{label} (built in)"), ext, text)?,
            ))
        })
        .collect()
}

/// Days a house runs before its data begin, beside `fsid excite`'s one day
/// of warm-up: every node starts at 20 degC, and the walls and the soil
/// under the slab take about a week to settle to the cold outside and the
/// 10 degC ground. Data from the first week read the heat they give off as
/// a heat-loss coefficient a few per cent too small (docs/benchmarks/2026-12-16.md, "A
/// synthetic fleet"). At most [`SETTLING`] days, fewer where the year's
/// weather (from day 1, its warm-up day included) begins too late.
fn settling_days(start_day: f64) -> f64 {
    (start_day - 2.0).clamp(0.0, SETTLING)
}

/// The settling run before a house's data, days.
const SETTLING: f64 = 7.0;

#[cfg(test)]
mod tests {
    use super::*;

    /// A house whose UA follows by hand: walls, windows, roof, floor and air.
    #[test]
    fn the_true_ua_is_the_sum_of_its_parts_by_iso_6946() {
        let d = design(7, 3);
        let b = Building::parse("t.toml", &building_toml("t", &d)).unwrap();
        let t = truth("t", 7, d.clone(), &b);
        let (rsi, rse) = (0.13, 0.04);
        let wall =
            1.0 / (rsi + 0.09 / 0.9 + d.wall_insulation / 0.035 + 0.14 / 0.6 + 0.015 / 0.4 + rse);
        let roof = 1.0 / (rsi + 0.018 / 0.13 + d.roof_insulation / 0.035 + 0.0125 / 0.25 + rse);
        let height = d.storeys as f64 * d.storey_height;
        let footprint = d.length * d.width;
        let facades = 2.0 * (d.length + d.width) * height;
        let windows: f64 = b
            .outer
            .iter()
            .flat_map(|s| &s.windows)
            .map(|w| w.area)
            .sum();
        let slopes = footprint / ROOF_TILT.to_radians().cos();
        let air = 1.2 * 1005.0 * footprint * height * (d.infiltration + d.ventilation) / 3600.0;
        let ambient = wall * (facades - windows) + d.window_u * windows + roof * slopes + air;
        assert!(
            (t.ua_ambient - ambient).abs() < 1e-6 * ambient,
            "{} vs {ambient}",
            t.ua_ambient
        );
        assert!((t.ua_air - air).abs() < 1e-9 * air);
        let floor = footprint
            / (rsi + 0.15 / 2.1 + d.floor_insulation / 0.025 + 0.06 / 1.4 + 0.01 / 1.3 + 1.0 / 2.0);
        assert!(
            (t.ua_ground - floor).abs() < 1e-6 * floor,
            "{} vs {floor}",
            t.ua_ground
        );
        assert!(windows / facades <= d.glazing_ratio + 1e-9 && windows > 0.0);
    }

    #[test]
    fn houses_differ_and_depend_on_the_seed_and_their_number_only() {
        assert_eq!(design(1, 5), design(1, 5));
        assert_ne!(design(1, 5), design(1, 6));
        assert_ne!(design(1, 5), design(2, 5));
        let climates: std::collections::BTreeSet<String> =
            (0..30).map(|i| design(0, i).climate).collect();
        assert_eq!(climates.len(), CLIMATES.len(), "every climate is drawn");
        for i in 0..30 {
            let d = design(0, i);
            let r = &RANGES;
            assert!((r.length.0..r.length.1).contains(&d.length));
            assert!((r.wall_insulation.0..r.wall_insulation.1).contains(&d.wall_insulation));
            assert!((1..=2).contains(&d.storeys) && (0.0..360.0).contains(&d.azimuth));
        }
    }

    #[test]
    fn a_request_out_of_range_names_its_field() {
        let bad = |f: FleetExcite| match f.validate() {
            Err(FleetError::Settings(e)) => e.field,
            other => panic!("{other:?}"),
        };
        let d = FleetExcite::default;
        assert_eq!(bad(FleetExcite { count: 0, ..d() }), "count");
        assert_eq!(bad(FleetExcite { days: -1.0, ..d() }), "days");
        assert_eq!(
            bad(FleetExcite {
                start_day: 0.5,
                ..d()
            }),
            "start_day"
        );
        assert_eq!(bad(FleetExcite { noise: -0.1, ..d() }), "noise");
        assert_eq!(bad(FleetExcite { step: 0.0, ..d() }), "step");
        assert!(d().validate().is_ok());
    }

    #[test]
    fn every_shipped_climate_reads() {
        let read = climates().unwrap();
        assert_eq!(read.len(), CLIMATES.len());
        for (name, w) in read {
            assert!(w.location.latitude.is_finite(), "{name}");
        }
    }
}
