//! The plant map of an EnergyPlus model (TOML): which EnergyPlus output is
//! each zone temperature, which zone each heat input goes into.
//!
//! ```toml
//! floor_area = 511.2                 # m2, the conditioned floor, for the KPIs
//! zone_areas = { core = 149.7, ... } # optional, m2: how excite splits its heat
//! first_weekday = "sunday"           # optional (default monday): the weekday of 1 January,
//!                                    # as fsid's comfort file names it
//! library = "/path/libenergyplusapi.so" # optional (else FSID_ENERGYPLUS_LIB, else python3's pyenergyplus)
//! in_process = false                 # optional; default: EnergyPlus runs in a worker process
//! meters = ["Heating:NaturalGas"]    # optional: meters summed over the run (J), in kpis
//! [outputs]                          # fsid name = "EnergyPlus output variable:key" (degC)
//! T_core = "Zone Mean Air Temperature:Core_ZN"
//! [inputs]                           # fsid name = the EnergyPlus zone it heats (W), or whose
//! Q_core = "Core_ZN"                 # heating setpoint it sets (--mpc-output setpoint)
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

/// The map, read and checked.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnergyPlusMap {
    /// The conditioned floor area, m2.
    pub floor_area: f64,
    /// Floor area per zone, m2.
    #[serde(default)]
    pub zone_areas: BTreeMap<String, f64>,
    /// The weekday of 1 January (0 = Monday), as fsid's calendar has it.
    #[serde(default, deserialize_with = "weekday")]
    pub first_weekday: u32,
    /// `libenergyplusapi`, where it is not found otherwise.
    #[serde(default)]
    pub library: Option<PathBuf>,
    /// Run EnergyPlus inside fsid: a crash in it ends fsid.
    #[serde(default)]
    pub in_process: bool,
    /// Meters whose energy over the run is reported, J.
    #[serde(default)]
    pub meters: Vec<String>,
    /// fsid output `T_<zone>` = `Variable Name:Key`.
    pub outputs: BTreeMap<String, String>,
    /// fsid input `Q_<zone>` = the EnergyPlus zone.
    pub inputs: BTreeMap<String, String>,
}

/// A map that cannot be read or says something impossible.
#[derive(Debug, thiserror::Error)]
pub enum MapError {
    /// The file cannot be read.
    #[error("{file}: cannot read ({source})")]
    Read {
        /// The map's path.
        file: String,
        /// Why.
        source: std::io::Error,
    },
    /// Not TOML, or not the keys above.
    #[error("{file}: {message}")]
    Parse {
        /// The map's path.
        file: String,
        /// What is wrong.
        message: String,
    },
}

fn weekday<'de, D: serde::Deserializer<'de>>(d: D) -> Result<u32, D::Error> {
    let name = String::deserialize(d)?;
    crate::idf::WEEKDAYS
        .iter()
        .position(|w| w.eq_ignore_ascii_case(&name))
        .map(|i| i as u32)
        .ok_or_else(|| {
            serde::de::Error::custom(format!(
                "first_weekday = \"{name}\": expected a weekday, monday to sunday"
            ))
        })
}

impl EnergyPlusMap {
    /// Reads and checks the map at `path`.
    pub fn read(path: &Path) -> Result<Self, MapError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| MapError::Read {
            file: file.clone(),
            source,
        })?;
        let parse = |message: String| MapError::Parse {
            file: file.clone(),
            message,
        };
        let map: Self = toml::from_str(&text).map_err(|e| parse(e.message().to_string()))?;
        map.check().map_err(parse)?;
        Ok(map)
    }

    fn check(&self) -> Result<(), String> {
        if !(self.floor_area > 0.0 && self.floor_area.is_finite()) {
            return Err(format!(
                "floor_area = {}: expected the conditioned floor area in m2",
                self.floor_area
            ));
        }
        if self.outputs.is_empty() || self.inputs.is_empty() {
            return Err("expected [outputs] (T_<zone> = \"Variable:Key\") and [inputs] (Q_<zone> = \"EnergyPlus zone\")".into());
        }
        for (ours, theirs) in &self.outputs {
            if theirs
                .split_once(':')
                .is_none_or(|(n, k)| n.is_empty() || k.is_empty())
            {
                return Err(format!(
                    "outputs.{ours} = \"{theirs}\": expected \"Variable Name:Key\" (such as \"Zone Mean Air Temperature:Core_ZN\")"
                ));
            }
        }
        let zones = |names: Vec<&String>, prefix: &str| -> Result<Vec<String>, String> {
            names
                .iter()
                .map(|n| {
                    n.strip_prefix(prefix)
                        .map(str::to_string)
                        .ok_or_else(|| format!("`{n}`: expected {prefix}<zone>"))
                })
                .collect()
        };
        let outs = zones(self.outputs.keys().collect(), "T_")?;
        if outs != zones(self.inputs.keys().collect(), "Q_")? {
            return Err(format!(
                "the zones of [outputs] ({}) and [inputs] differ: expected T_<zone> and Q_<zone> for the same zones",
                outs.join(", ")
            ));
        }
        if let Some((z, a)) = self
            .zone_areas
            .iter()
            .find(|(_, a)| a.is_nan() || **a <= 0.0)
        {
            return Err(format!("zone_areas.{z} = {a}: expected a floor area in m2"));
        }
        Ok(())
    }

    /// The zones, as fsid names them (`core` of `T_core`), in the map's order.
    pub fn zones(&self) -> Vec<String> {
        self.outputs
            .keys()
            .map(|k| k.trim_start_matches("T_").to_string())
            .collect()
    }

    /// `Variable Name:Key` split at its first colon.
    pub fn output(&self, name: &str) -> Option<(&str, &str)> {
        self.outputs.get(name).and_then(|v| v.split_once(':'))
    }
}
