//! `fsid serve`: fsid's plants behind BOPTEST's REST API (the `boptest`
//! crate), with the built-in house on the Uccle TMY as the default test
//! case; a test case's `[plant]` table may name an EnergyPlus model
//! (`kind = "energyplus"`), which this module makes for the server.

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{anyhow, bail, Result};
use boptest::testcase::ServedPlant;
use boptest::{Defaults, ServeSettings, TestCase};
use fsid_energyplus::EnergyPlusMap;
use mpc::plant::Plant;

use crate::plant::EnergyPlusKind;

pub struct ServeArgs {
    pub bind: SocketAddr,
    pub testcases: Option<PathBuf>,
    pub max_tests: usize,
    /// s.
    pub idle_timeout: f64,
}

pub fn run(args: ServeArgs) -> Result<()> {
    if args.max_tests == 0 {
        bail!("--max-tests 0: expected at least 1");
    }
    // The library's bounds (a Duration of 1e308 s panics), worded for the flag.
    let settings = ServeSettings::default()
        .max_tests(args.max_tests)
        .idle_timeout_secs(args.idle_timeout)
        .map_err(|_| {
            anyhow!(
                "--idle-timeout {}: expected more than 0 and at most {} s (30 days)",
                boptest::session::shown(args.idle_timeout),
                boptest::server::MAX_IDLE_TIMEOUT
            )
        })?;
    let defaults = Defaults {
        building: crate::loaders::load_building(&None)?,
        weather: crate::loaders::load_weather(&None)?,
        kinds: vec![Arc::new(EnergyPlusCases)],
    };
    let mut cases = vec![TestCase::house(&defaults)];
    if let Some(dir) = &args.testcases {
        for case in boptest::testcase::read_folder(dir, &defaults).map_err(|e| anyhow!(e))? {
            if cases.iter().any(|c| c.name == case.name) {
                bail!(
                    "--testcases {}: two test cases are named `{}`",
                    dir.display(),
                    case.name
                );
            }
            cases.push(case);
        }
    }
    boptest::run(args.bind, cases, settings)
        .map_err(|e| anyhow!("--bind {}: cannot serve ({e})", args.bind))
}

/// EnergyPlus models as test cases: a `[plant]` table with `kind =
/// "energyplus"`, the model, its plant map and where its runs go; the test
/// case's `weather` is the EPW EnergyPlus runs on (and the forecasts read).
/// Heat mode: each zone's `oveHeaZon_<zone>_u` is the ideal heat input of
/// the map's zone, the baseline fsid's thermostat on it.
struct EnergyPlusCases;

/// The keys of an EnergyPlus test case's `[plant]` table, besides `kind`.
const ENERGYPLUS_KEYS: [&str; 3] = ["model", "map", "runs"];

impl boptest::testcase::PlantKind for EnergyPlusCases {
    fn kind(&self) -> &str {
        "energyplus"
    }

    fn read(
        &self,
        case: &str,
        table: &toml::Table,
        folder: &Path,
        weather: Option<&Path>,
    ) -> std::result::Result<ServedPlant, String> {
        if let Some(k) = table
            .keys()
            .find(|k| !ENERGYPLUS_KEYS.contains(&k.as_str()))
        {
            return Err(format!(
                "unknown key `plant.{k}`: expected {} (and kind)",
                ENERGYPLUS_KEYS.join(", ")
            ));
        }
        let path = |key: &str| -> std::result::Result<Option<PathBuf>, String> {
            match table.get(key) {
                None => Ok(None),
                Some(toml::Value::String(p)) => Ok(Some(folder.join(p))),
                Some(v) => Err(format!("plant.{key} is {}: expected a path", v.type_str())),
            }
        };
        let required = |key: &str, what: &str| {
            path(key)?.ok_or_else(|| format!("missing key `plant.{key}`: expected {what}"))
        };
        let model = required("model", "the EnergyPlus model, MODEL.idf")?;
        let map_path = required(
            "map",
            "the plant map, MAP.toml (see docs/guide/energyplus.md)",
        )?;
        let runs = path("runs")?.unwrap_or_else(|| folder.join(format!("{case}.energyplus")));
        let epw = weather
            .filter(|w| w.extension().is_some_and(|x| x.eq_ignore_ascii_case("epw")))
            .ok_or("[plant] kind = \"energyplus\": expected `weather` to name the EPW EnergyPlus runs on")?;
        let map = EnergyPlusMap::read(&map_path).map_err(|e| format!("plant.map: {e}"))?;
        let idf =
            fsid_energyplus::idf::Idf::read(&model).map_err(|e| format!("plant.model: {e}"))?;
        let timestep = idf.timestep().map_err(|e| format!("plant.model: {e}"))?;
        let zones = idf.zones();
        if let Some((ours, zone)) = map
            .inputs
            .iter()
            .find(|(_, z)| !zones.iter().any(|m| m.eq_ignore_ascii_case(z)))
        {
            return Err(format!(
                "plant.map: inputs.{ours} = \"{zone}\": {} has no such zone (its zones: {})",
                model.display(),
                zones.join(", ")
            ));
        }
        fsid_energyplus::library::locate(map.library.as_deref())
            .map_err(|e| format!("plant: {e}"))?;
        let (zone_names, floor_area) = (map.zones(), map.floor_area);
        let kind = EnergyPlusKind::new(model, map, epw.to_path_buf(), runs);
        Ok(ServedPlant {
            zones: zone_names,
            floor_area,
            timestep: Some(timestep),
            plant: Arc::new(move |begin| {
                // EnergyPlus's run period begins at a midnight of the year.
                let midnight = (begin.max(0.0) / 86_400.0).floor() * 86_400.0;
                kind.make(midnight)
                    .map(|p| Box::new(p) as Box<dyn Plant + Send>)
                    .map_err(|e| format!("{e:#}"))
            }),
        })
    }
}
