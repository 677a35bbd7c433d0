//! The building description: a TOML file a user can copy and edit
//! (`datasets/house.toml` is the default nine-zone dwelling). Materials,
//! constructions as layers from outside to inside, zones, outer surfaces with
//! their windows, ground floors, internal walls and floors between zones,
//! infiltration, ventilation, internal gains by schedule. Every defect is
//! reported with the key that holds it.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;

/// A building file (TOML): materials, constructions, zones and the surfaces between them and outside.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Building {
    /// The building's name, for reports.
    pub name: String,
    /// Values for the whole building unless a part says otherwise.
    #[serde(default)]
    pub defaults: Defaults,
    /// Materials by name.
    pub materials: BTreeMap<String, Material>,
    /// Constructions (layers of materials) by name.
    pub constructions: BTreeMap<String, Construction>,
    /// Internal-gain schedules by name.
    #[serde(default)]
    pub schedules: BTreeMap<String, Schedule>,
    /// The zones, in the order of the plant's outputs and inputs.
    pub zones: Vec<Zone>,
    /// The surfaces to outside (walls, roofs) with their windows.
    #[serde(default)]
    pub outer: Vec<OuterSurface>,
    /// The floors on the ground.
    #[serde(default)]
    pub ground_floors: Vec<GroundFloor>,
    /// The walls and floors between two zones.
    #[serde(default)]
    pub internal: Vec<Internal>,
}

/// Values that apply to the whole building unless a part says otherwise.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Defaults {
    /// Undisturbed ground temperature under the soil layer, degC. Default 10.
    pub ground_temperature: f64,
    /// Soil between a ground floor and the undisturbed ground, m. Default 1.
    pub soil_depth: f64,
    /// Furniture heat capacity per m2 of floor, J/(K m2). Default 20000.
    pub furniture: f64,
    /// Convective share of the heaters' output (the rest radiates). Default 0.7.
    pub heater_convective: f64,
    /// Convective share of the internal gains. Default 0.5.
    pub gains_convective: f64,
    /// Solar absorptance of outer surfaces. Default 0.6.
    pub absorptance: f64,
    /// Long-wave emissivity of every surface. Default 0.9.
    pub emissivity: f64,
    /// Ground reflectance for the irradiance on tilted surfaces. Default 0.2.
    pub albedo: f64,
    /// Outside convection coefficient, W/(m2 K). Default 18.
    pub outside_convection: f64,
    /// Largest finite-volume cell in a layer, m, at least [`MIN_CELL`]. Default 0.03.
    pub cell: f64,
}

/// The smallest `cell` accepted, m: below a millimetre the walls alone would
/// take millions of states (and gigabytes) for no accuracy a room can show.
pub const MIN_CELL: f64 = 1e-3;

impl Default for Defaults {
    fn default() -> Self {
        Self {
            ground_temperature: 10.0,
            soil_depth: 1.0,
            furniture: 20_000.0,
            heater_convective: 0.7,
            gains_convective: 0.5,
            absorptance: 0.6,
            emissivity: 0.9,
            albedo: 0.2,
            outside_convection: 18.0,
            cell: 0.03,
        }
    }
}

/// A material's thermal properties.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// W/(m K).
    pub conductivity: f64,
    /// kg/m3.
    pub density: f64,
    /// J/(kg K).
    pub specific_heat: f64,
}

/// One layer of a construction.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Layer {
    /// The material's name (a key of `materials`).
    pub material: String,
    /// m.
    pub thickness: f64,
}

/// Layers from the outside (or the first zone of an internal part) inwards.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Construction {
    /// From outside (or the first zone) inwards.
    pub layers: Vec<Layer>,
}

/// Internal gains by hour of the day, W per m2 of floor (24 values).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Schedule {
    /// 24 values, hour 0 to 23, W per m2 of floor.
    pub watts_per_m2: Vec<f64>,
}

/// A zone: one air volume at one temperature.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Zone {
    /// The zone's name; fsid's signals are `T_<name>` and `Q_<name>`.
    pub name: String,
    /// m2.
    pub floor_area: f64,
    /// m3.
    pub volume: f64,
    /// Air changes per hour.
    #[serde(default)]
    pub infiltration: f64,
    /// Mechanical ventilation, air changes per hour.
    #[serde(default)]
    pub ventilation: f64,
    /// A schedule name, or none.
    #[serde(default)]
    pub gains: Option<String>,
}

/// A surface between a zone and outside.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OuterSurface {
    /// The zone it encloses.
    pub zone: String,
    /// The construction's name (a key of `constructions`).
    pub construction: String,
    /// Gross area including its windows, m2.
    pub area: f64,
    /// Degrees clockwise from north the surface faces (180 = south).
    pub azimuth: f64,
    /// Degrees from horizontal: 90 a wall, 0 a flat roof.
    pub tilt: f64,
    /// The windows in it.
    #[serde(default)]
    pub windows: Vec<Window>,
}

/// A window in an outer surface.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Window {
    /// m2, frame included.
    pub area: f64,
    /// W/(m2 K), surface resistances included.
    pub u_value: f64,
    /// Solar heat gain coefficient at normal incidence.
    pub g_value: f64,
    /// Share of the area that is frame.
    pub frame: f64,
}

/// A floor on the ground.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroundFloor {
    /// The zone above it.
    pub zone: String,
    /// The construction's name, from the ground up.
    pub construction: String,
    /// Its area, m2.
    pub area: f64,
}

/// A wall or floor between two zones; the construction's first layer faces the first zone.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Internal {
    /// The two zones; the construction's first layer faces the first.
    pub zones: [String; 2],
    /// The construction's name.
    pub construction: String,
    /// Its area, m2.
    pub area: f64,
}

/// A building file that cannot be used, with the key that says why.
#[derive(Debug, thiserror::Error)]
pub enum BuildingError {
    /// The OS error is in the message, not a `source` (which anyhow would print twice).
    #[error("{file}: cannot read: {error}")]
    Io {
        /// The file's path.
        file: String,
        /// The OS error.
        error: std::io::Error,
    },
    /// Not TOML, or not the keys and types of a building file.
    #[error("{file}: {message}")]
    Parse {
        /// The file's path.
        file: String,
        /// What the TOML parser says.
        message: String,
    },
    /// A value that makes no building.
    #[error("{file}: {key}: {what}")]
    Invalid {
        /// The file's path.
        file: String,
        /// The key, as the file writes it.
        key: String,
        /// What is wrong with it.
        what: String,
    },
}

impl Building {
    /// Reads and checks the building file at `path`.
    pub fn read(path: &Path) -> Result<Building, BuildingError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|error| BuildingError::Io {
            file: file.clone(),
            error,
        })?;
        Building::parse(&file, &text)
    }

    /// Parse and check a building description; `file` names it in errors.
    pub fn parse(file: &str, text: &str) -> Result<Building, BuildingError> {
        let b: Building = toml::from_str(text).map_err(|e| BuildingError::Parse {
            file: file.to_string(),
            message: e.message().to_string() + &location(text, e.span()),
        })?;
        b.check().map_err(|(key, what)| BuildingError::Invalid {
            file: file.to_string(),
            key,
            what,
        })?;
        Ok(b)
    }

    fn check(&self) -> Result<(), (String, String)> {
        let positive = |key: String, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err((key, format!("must be positive, not {v}")))
            }
        };
        self.check_defaults()?;
        for (name, m) in &self.materials {
            positive(format!("materials.{name}.conductivity"), m.conductivity)?;
            positive(format!("materials.{name}.density"), m.density)?;
            positive(format!("materials.{name}.specific_heat"), m.specific_heat)?;
        }
        for (name, c) in &self.constructions {
            if c.layers.is_empty() {
                return Err((
                    format!("constructions.{name}.layers"),
                    "needs at least one layer".into(),
                ));
            }
            for (i, l) in c.layers.iter().enumerate() {
                let key = format!("constructions.{name}.layers[{i}]");
                if !self.materials.contains_key(&l.material) {
                    return Err((
                        format!("{key}.material"),
                        format!("unknown material `{}`", l.material),
                    ));
                }
                positive(format!("{key}.thickness"), l.thickness)?;
            }
        }
        for (name, s) in &self.schedules {
            let key = format!("schedules.{name}.watts_per_m2");
            if s.watts_per_m2.len() != 24 {
                return Err((
                    key,
                    format!("needs 24 hourly values, has {}", s.watts_per_m2.len()),
                ));
            }
            for (h, w) in s.watts_per_m2.iter().enumerate() {
                not_negative(format!("{key}[{h}]"), *w)?;
            }
        }
        if self.zones.is_empty() {
            return Err((
                "zones".into(),
                "the building needs at least one zone".into(),
            ));
        }
        for (i, z) in self.zones.iter().enumerate() {
            let key = format!("zones[{i}] ({})", z.name);
            positive(format!("{key}.floor_area"), z.floor_area)?;
            positive(format!("{key}.volume"), z.volume)?;
            not_negative(format!("{key}.infiltration"), z.infiltration)?;
            not_negative(format!("{key}.ventilation"), z.ventilation)?;
            if let Some(g) = &z.gains {
                if !self.schedules.contains_key(g) {
                    return Err((format!("{key}.gains"), format!("unknown schedule `{g}`")));
                }
            }
            if self.zones[..i].iter().any(|o| o.name == z.name) {
                return Err((key, "a second zone of this name".into()));
            }
        }
        let zone = |key: String, name: &str| {
            if self.zones.iter().any(|z| z.name == name) {
                Ok(())
            } else {
                Err((key, format!("unknown zone `{name}`")))
            }
        };
        let construction = |key: String, name: &str| {
            if self.constructions.contains_key(name) {
                Ok(())
            } else {
                Err((key, format!("unknown construction `{name}`")))
            }
        };
        for (i, s) in self.outer.iter().enumerate() {
            let key = format!("outer[{i}]");
            zone(format!("{key}.zone"), &s.zone)?;
            construction(format!("{key}.construction"), &s.construction)?;
            positive(format!("{key}.area"), s.area)?;
            within(format!("{key}.azimuth"), s.azimuth, -360.0, 360.0)?;
            within(format!("{key}.tilt"), s.tilt, 0.0, 180.0)?;
            let glazed: f64 = s.windows.iter().map(|w| w.area).sum();
            for (j, w) in s.windows.iter().enumerate() {
                let wk = format!("{key}.windows[{j}]");
                positive(format!("{wk}.area"), w.area)?;
                positive(format!("{wk}.u_value"), w.u_value)?;
                if !(0.0..=1.0).contains(&w.g_value) || !(0.0..1.0).contains(&w.frame) {
                    return Err((wk, "g_value must lie in [0, 1] and frame in [0, 1)".into()));
                }
            }
            if glazed >= s.area {
                return Err((
                    format!("{key}.windows"),
                    format!("{glazed} m2 of windows on a {} m2 surface: a window must be smaller than its wall", s.area),
                ));
            }
        }
        for (i, g) in self.ground_floors.iter().enumerate() {
            zone(format!("ground_floors[{i}].zone"), &g.zone)?;
            construction(format!("ground_floors[{i}].construction"), &g.construction)?;
            positive(format!("ground_floors[{i}].area"), g.area)?;
        }
        for (i, p) in self.internal.iter().enumerate() {
            zone(format!("internal[{i}].zones"), &p.zones[0])?;
            zone(format!("internal[{i}].zones"), &p.zones[1])?;
            if p.zones[0] == p.zones[1] {
                return Err((
                    format!("internal[{i}].zones"),
                    "joins a zone to itself".into(),
                ));
            }
            construction(format!("internal[{i}].construction"), &p.construction)?;
            positive(format!("internal[{i}].area"), p.area)?;
        }
        Ok(())
    }

    /// The `[defaults]` table: sizes positive, shares and surface properties in [0, 1].
    fn check_defaults(&self) -> Result<(), (String, String)> {
        let d = &self.defaults;
        let key = |k: &str| format!("defaults.{k}");
        within(key("ground_temperature"), d.ground_temperature, -60.0, 60.0)?;
        if !(d.soil_depth.is_finite() && d.soil_depth > 0.0) {
            return Err((
                key("soil_depth"),
                format!("must be positive, not {}", d.soil_depth),
            ));
        }
        not_negative(key("furniture"), d.furniture)?;
        for (k, v) in [
            ("heater_convective", d.heater_convective),
            ("gains_convective", d.gains_convective),
            ("absorptance", d.absorptance),
            ("emissivity", d.emissivity),
            ("albedo", d.albedo),
        ] {
            within(key(k), v, 0.0, 1.0)?;
        }
        if !(d.outside_convection.is_finite() && d.outside_convection > 0.0) {
            return Err((
                key("outside_convection"),
                format!("must be positive, not {}", d.outside_convection),
            ));
        }
        if !(d.cell.is_finite() && d.cell >= MIN_CELL) {
            return Err((
                key("cell"),
                format!("must be at least {MIN_CELL} m, not {}", d.cell),
            ));
        }
        Ok(())
    }

    /// The index of the zone called `name` (a name checked on reading).
    pub fn zone_index(&self, name: &str) -> usize {
        self.zones
            .iter()
            .position(|z| z.name == name)
            .expect("checked")
    }

    /// The heated floor area, m2: the zones' sum.
    pub fn floor_area(&self) -> f64 {
        self.zones.iter().map(|z| z.floor_area).sum()
    }

    /// Zone `zone`'s internal gains at time `t` (s of the year), W: its
    /// schedule's value for the hour of the day times its floor area, 0
    /// without a schedule. The simulation puts `gains_convective` of it into
    /// the air and the rest onto the surfaces.
    pub fn internal_gains(&self, zone: usize, t: f64) -> f64 {
        let z = &self.zones[zone];
        let hour = ((t / 3600.0).floor() as i64).rem_euclid(24) as usize;
        z.gains
            .as_ref()
            .map_or(0.0, |s| self.schedules[s].watts_per_m2[hour] * z.floor_area)
    }

    /// The mean of [`Self::internal_gains`] over `from..to`, W: the hourly
    /// schedule integrated piece by piece.
    pub fn mean_internal_gains(&self, zone: usize, from: f64, to: f64) -> f64 {
        if to <= from {
            return self.internal_gains(zone, from);
        }
        let mut energy = 0.0;
        let mut t = from;
        while t < to {
            let next = (((t / 3600.0).floor() + 1.0) * 3600.0).min(to);
            energy += self.internal_gains(zone, t) * (next - t);
            t = next;
        }
        energy / (to - from)
    }
}

/// A finite value, zero or above.
fn not_negative(key: String, v: f64) -> Result<(), (String, String)> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err((key, format!("must be zero or positive, not {v}")))
    }
}

/// A finite value in `[lo, hi]`.
fn within(key: String, v: f64, lo: f64, hi: f64) -> Result<(), (String, String)> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err((key, format!("must lie in [{lo}, {hi}], not {v}")))
    }
}

/// ` at line L` for a TOML error span.
fn location(text: &str, span: Option<std::ops::Range<usize>>) -> String {
    span.map(|s| {
        format!(
            " (line {})",
            text[..s.start.min(text.len())].lines().count().max(1)
        )
    })
    .unwrap_or_default()
}
