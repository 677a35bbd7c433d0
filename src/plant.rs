//! Where the plant comes from, for `excite` and `deploy-mpc`: fsid's
//! emulator in process (`--plant emulator`, the built-in house or
//! `--building`), an FMI 2.0 FMU (`--plant fmu:PATH.fmu` with
//! `--plant-map MAP.toml`), Dymola (`--plant dymola` with a plant map
//! that has a `[dymola]` table), or a BOPTEST test case over HTTP
//! (`--plant boptest:URL/TESTCASE` with a plant map naming its points), or
//! an EnergyPlus model (`--plant energyplus:MODEL.idf` with its plant map
//! and `--weather FILE.epw`, run in `fsid energyplus-worker`).

use fsid_base::signals::Kind;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};

use anyhow::{anyhow, bail, Context, Result};
use fsid_energyplus::{EnergyPlusMap, EnergyPlusPlant};
use mpc::plant::Plant;
use plants::dymola::{DymolaMap, DymolaPlant};
use plants::emulator::EmulatorPlant;
use plants::fmu::{FmuPlant, PlantMap};
use weather::Weather;

/// Where the plant comes from.
pub enum PlantKind {
    Emulator(emulator::Building),
    Fmu {
        path: PathBuf,
        map: PlantMap,
    },
    Dymola(DymolaMap),
    Boptest {
        url: String,
        testcase: String,
        map: PlantMap,
        /// Its inputs are air temperature setpoints (`--mpc-output setpoint`).
        setpoints: bool,
    },
    EnergyPlus(EnergyPlusKind),
}

/// An EnergyPlus model, its map, the weather file it runs on and where its runs go.
pub struct EnergyPlusKind {
    pub model: PathBuf,
    pub map: EnergyPlusMap,
    /// The EPW EnergyPlus is given (`--weather`), set by [`PlantKind::energyplus_files`].
    pub weather: Option<PathBuf>,
    /// Each plant made runs in `runs/run-N`.
    pub runs: PathBuf,
    made: AtomicU32,
    /// Its inputs are heating setpoints (`--mpc-output setpoint`).
    pub setpoints: bool,
}

impl PlantKind {
    pub fn new(
        plant: &str,
        plant_map: &Option<PathBuf>,
        building: &Option<PathBuf>,
    ) -> Result<Self> {
        if plant == "emulator" {
            return Ok(PlantKind::Emulator(crate::loaders::load_building(
                building,
            )?));
        }
        let map_path = || -> Result<&PathBuf> {
            plant_map
                .as_ref()
                .ok_or_else(|| anyhow!("--plant {}: this plant needs --plant-map MAP.toml (which variable is each T_<zone> and Q_<zone>)", plant))
        };
        let read_map = || -> Result<PlantMap> { Ok(PlantMap::read(map_path()?)?) };
        if plant == "dymola" {
            let map = DymolaMap::read(map_path()?).map_err(|e| anyhow!("--plant dymola: {e}"))?;
            return Ok(PlantKind::Dymola(map));
        }
        if let Some(model) = plant.strip_prefix("energyplus:") {
            exists(model, "EnergyPlus model (.idf or .epJSON)")?;
            let map = EnergyPlusMap::read(map_path()?)?;
            return Ok(PlantKind::EnergyPlus(EnergyPlusKind {
                model: PathBuf::from(model),
                map,
                weather: None,
                runs: PathBuf::from("energyplus-runs"),
                made: AtomicU32::new(0),
                setpoints: false,
            }));
        }
        if let Some(rest) = plant.strip_prefix("boptest:") {
            let Some((url, testcase)) = rest
                .rsplit_once('/')
                .filter(|(u, t)| u.starts_with("http://") && !t.is_empty())
            else {
                bail!("--plant {plant}: expected boptest:http://HOST:PORT/TESTCASE");
            };
            return Ok(PlantKind::Boptest {
                url: url.to_string(),
                testcase: testcase.to_string(),
                map: read_map()?,
                setpoints: false,
            });
        }
        let Some(path) = plant.strip_prefix("fmu:") else {
            bail!(
                "--plant {}: expected `emulator`, `fmu:PATH.fmu`, `dymola`, `boptest:URL/TESTCASE` or `energyplus:MODEL.idf`",
                plant
            );
        };
        exists(path, "FMU")?;
        Ok(PlantKind::Fmu {
            path: PathBuf::from(path),
            map: read_map()?,
        })
    }

    /// The zones, in the plant's output order, each with a `T_` output and a `Q_` input.
    pub fn zones(&self) -> Result<Vec<String>> {
        match self {
            PlantKind::Emulator(b) => Ok(b.zones.iter().map(|z| z.name.clone()).collect()),
            PlantKind::EnergyPlus(e) => Ok(e.map.zones()),
            PlantKind::Fmu { map, .. }
            | PlantKind::Dymola(DymolaMap { map, .. })
            | PlantKind::Boptest { map, .. } => {
                let strip = |names: Vec<&String>, prefix: &str| -> Result<Vec<String>> {
                    names
                        .iter()
                        .map(|n| {
                            n.strip_prefix(prefix)
                                .map(str::to_string)
                                .ok_or_else(|| anyhow!("plant map: `{n}`: expected {prefix}<zone>"))
                        })
                        .collect()
                };
                let outputs = strip(map.outputs.keys().collect(), "T_")?;
                if outputs != strip(map.inputs.keys().collect(), "Q_")? {
                    bail!("plant map: the zones of [outputs] ({}) and [inputs] differ: expected T_<zone> and Q_<zone> for the same zones", outputs.join(", "));
                }
                Ok(outputs)
            }
        }
    }

    /// The plant's (outputs, inputs) as the built plant will name them,
    /// known without building it (for an FMU: without starting it, for
    /// Dymola: without translating).
    pub fn signals(&self) -> Result<(Vec<String>, Vec<String>)> {
        let zones = self.zones()?;
        Ok((
            zones.iter().map(|z| Kind::Temperature.of(z)).collect(),
            zones.iter().map(|z| Kind::Heat.of(z)).collect(),
        ))
    }

    pub fn floor_area(&self) -> f64 {
        match self {
            PlantKind::Emulator(b) => b.zones.iter().map(|z| z.floor_area).sum(),
            PlantKind::EnergyPlus(e) => e.map.floor_area,
            PlantKind::Fmu { map, .. }
            | PlantKind::Dymola(DymolaMap { map, .. })
            | PlantKind::Boptest { map, .. } => map.floor_area,
        }
    }

    /// Floor areas per zone, for splitting a total heat (for an FMU or
    /// Dymola: the map's `zone_areas`, else equal shares).
    pub fn floor_areas(&self) -> Result<Vec<f64>> {
        Ok(match self {
            PlantKind::Emulator(b) => b.zones.iter().map(|z| z.floor_area).collect(),
            PlantKind::EnergyPlus(e) => {
                let zones = e.map.zones();
                if e.map.zone_areas.is_empty() {
                    vec![e.map.floor_area / zones.len() as f64; zones.len()]
                } else {
                    zones
                        .iter()
                        .map(|z| {
                            e.map.zone_areas.get(z).copied().ok_or_else(|| {
                                anyhow!("plant map: zone_areas has no `{z}`: expected every zone of [outputs] or none")
                            })
                        })
                        .collect::<Result<_>>()?
                }
            }
            PlantKind::Fmu { map, .. }
            | PlantKind::Dymola(DymolaMap { map, .. })
            | PlantKind::Boptest { map, .. } => {
                let zones = self.zones()?;
                if map.zone_areas.is_empty() {
                    vec![map.floor_area / zones.len() as f64; zones.len()]
                } else {
                    zones
                        .iter()
                        .map(|z| {
                            map.zone_areas.get(z).copied().ok_or_else(|| {
                                anyhow!("plant map: zone_areas has no `{z}`: expected every zone of [outputs] or none")
                            })
                        })
                        .collect::<Result<_>>()?
                }
            }
        })
    }

    /// The plant at time `start`; the emulator's nodes all at `initial` degC.
    pub fn make(&self, weather: &Weather, start: f64, initial: f64) -> Result<Box<dyn Plant>> {
        Ok(match self {
            PlantKind::Emulator(b) => Box::new(EmulatorPlant::new(
                b.clone(),
                weather.clone(),
                start,
                initial,
            )),
            PlantKind::Fmu { path, map } => {
                let isolation = isolation(map.in_process)?;
                Box::new(FmuPlant::new(path, map, start, &isolation, weather)?)
            }
            PlantKind::Dymola(map) => Box::new(DymolaPlant::new(map, start)?),
            PlantKind::Boptest { .. } => self.boptest(start, 0.0)?,
            PlantKind::EnergyPlus(e) => Box::new(e.make(start)?),
        })
    }

    /// Where an EnergyPlus plant's weather file and runs are: `--weather`
    /// (an EPW, required) and `runs`. Nothing for other plants.
    pub fn energyplus_files(&mut self, weather: &Option<PathBuf>, runs: PathBuf) -> Result<()> {
        let PlantKind::EnergyPlus(e) = self else {
            return Ok(());
        };
        let epw = weather
            .as_ref()
            .filter(|w| w.extension().is_some_and(|x| x.eq_ignore_ascii_case("epw")))
            .ok_or_else(|| anyhow!("--plant energyplus:{}: expected --weather FILE.epw (the weather EnergyPlus runs on and fsid predicts with)", e.model.display()))?;
        e.weather = Some(epw.clone());
        e.runs = runs;
        Ok(())
    }

    /// The plant's own step, s, where it moves only in whole ones (an EnergyPlus model's zone timestep).
    pub fn timestep(&self) -> Result<Option<f64>> {
        match self {
            PlantKind::EnergyPlus(e) => Ok(Some(EnergyPlusPlant::timestep(&e.model)?)),
            _ => Ok(None),
        }
    }

    /// Refuses a step the plant cannot take: for an EnergyPlus model, one
    /// that is not a whole number of its zone timesteps.
    pub fn check_step(&self, step: f64, flag: &str) -> Result<()> {
        let PlantKind::EnergyPlus(e) = self else {
            return Ok(());
        };
        let timestep = EnergyPlusPlant::timestep(&e.model)?;
        let n = step / timestep;
        if !(n >= 1.0 - 1e-9 && (n - n.round()).abs() < 1e-9) {
            bail!(
                "{flag} {step}: expected a whole number of {}'s zone timestep ({timestep} s, `Timestep,{};`)",
                e.model.display(),
                (3600.0 / timestep).round()
            );
        }
        Ok(())
    }
}

/// The plant's own file first: a missing one is the error, not its map's.
fn exists(path: &str, what: &str) -> Result<()> {
    if Path::new(path).is_file() {
        Ok(())
    } else {
        bail!("{path}: no such {what} file")
    }
}

impl EnergyPlusKind {
    /// `model` on `weather` as `map` says, heat mode, its runs in
    /// `runs/run-N` numbered on from those already there (a server
    /// started again keeps its earlier runs).
    pub fn new(model: PathBuf, map: EnergyPlusMap, weather: PathBuf, runs: PathBuf) -> Self {
        let last = std::fs::read_dir(&runs)
            .map(|entries| {
                entries
                    .filter_map(|e| {
                        e.ok()?
                            .file_name()
                            .to_str()?
                            .strip_prefix("run-")?
                            .parse()
                            .ok()
                    })
                    .max()
                    .unwrap_or(0)
            })
            .unwrap_or(0);
        EnergyPlusKind {
            model,
            map,
            weather: Some(weather),
            runs,
            made: AtomicU32::new(last),
            setpoints: false,
        }
    }

    /// A run from `start` (fsid's warm-up included) in the next `runs/run-N`.
    pub fn make(&self, start: f64) -> Result<EnergyPlusPlant> {
        self.make_with(start, false)
    }

    /// The untouched model from `start` (its own controls) in the next `runs/run-N`.
    pub(crate) fn make_untouched(&self, start: f64) -> Result<EnergyPlusPlant> {
        self.make_with(start, true)
    }

    fn make_with(&self, start: f64, untouched: bool) -> Result<EnergyPlusPlant> {
        if start < 0.0 {
            bail!(
                "{}: the run would begin {:.0} s before 1 January (fsid's day of warm-up comes first): start on day 2 or later",
                self.model.display(),
                -start
            );
        }
        let weather = self
            .weather
            .as_ref()
            .ok_or_else(|| anyhow!("--plant energyplus: expected --weather FILE.epw"))?;
        let n = self.made.fetch_add(1, Ordering::SeqCst) + 1;
        let folder = self.runs.join(format!("run-{n}"));
        let isolation = match std::env::current_exe() {
            Ok(program) => fsid_energyplus::Isolation::Worker {
                program,
                args: vec!["energyplus-worker".into()],
            },
            Err(_) => fsid_energyplus::Isolation::InProcess,
        };
        let options = fsid_energyplus::Options {
            start,
            folder,
            setpoints: self.setpoints,
            isolation,
        };
        let plant = if untouched {
            EnergyPlusPlant::untouched(&self.model, weather, &self.map, &options)
        } else {
            EnergyPlusPlant::new(&self.model, weather, &self.map, &options)
        };
        plant.with_context(|| format!("--plant energyplus:{}", self.model.display()))
    }
}

/// The folder of an EnergyPlus plant's runs for an output `path`: beside
/// it, `PATH.energyplus`.
pub fn runs_beside(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(".energyplus");
    PathBuf::from(name)
}

impl PlantKind {
    /// The plant at `start` already warmed up over `warmup` s by itself,
    /// where it can: a BOPTEST test case under its own baseline (BOPTEST's
    /// `initialize`, whose KPIs then count from `start`). `None`: the
    /// caller warms the plant up.
    pub fn warmed_up_by_itself(&self, start: f64, warmup: f64) -> Result<Option<Box<dyn Plant>>> {
        match self {
            PlantKind::Boptest { .. } => Ok(Some(self.boptest(start, warmup)?)),
            // Setpoint mode: EnergyPlus's own warm-up days, under the
            // model's own controls, are the warm-up (fsid's thermostat gives
            // heat, which this plant does not take).
            PlantKind::EnergyPlus(e) if e.setpoints => Ok(Some(Box::new(e.make(start)?))),
            _ => Ok(None),
        }
    }

    /// The plant at `start` under its own controls: an EnergyPlus model
    /// untouched (setpoint mode's baseline). `None` for other plants.
    pub fn own_controls(&self, start: f64) -> Result<Option<Box<dyn Plant>>> {
        match self {
            PlantKind::EnergyPlus(e) => Ok(Some(Box::new(e.make_untouched(start)?))),
            _ => Ok(None),
        }
    }

    /// Whether [`PlantKind::own_controls`] has a plant to give.
    pub fn has_own_controls(&self) -> bool {
        matches!(self, PlantKind::EnergyPlus(_))
    }

    /// Drive the plant by air temperature setpoints: a BOPTEST test case
    /// whose plant map's `[inputs]` name setpoint points and `[heat]` the
    /// heat each delivers.
    pub fn take_setpoints(&mut self) -> Result<()> {
        match self {
            PlantKind::EnergyPlus(e) => {
                e.setpoints = true;
                Ok(())
            }
            PlantKind::Boptest { map, setpoints, .. } => {
                if map.heat.is_empty() {
                    bail!("--mpc-output setpoint: the plant map needs a [heat] table naming the heat measurement of each Q_<zone> (such as Q_living = \"reaQHea_living_y\")");
                }
                *setpoints = true;
                Ok(())
            }
            _ => bail!("--mpc-output setpoint: only a BOPTEST plant (--plant boptest:URL/TESTCASE) or an EnergyPlus one (--plant energyplus:MODEL.idf) takes setpoints here"),
        }
    }

    /// The test case from its own initial state (not fsid's `initial`).
    fn boptest(&self, start: f64, warmup: f64) -> Result<Box<dyn Plant>> {
        let PlantKind::Boptest {
            url,
            testcase,
            map,
            setpoints,
        } = self
        else {
            bail!("not a BOPTEST plant");
        };
        let pairs = |m: &std::collections::BTreeMap<String, String>| {
            m.iter().map(|(k, v)| (k.clone(), v.clone())).collect()
        };
        let plant = boptest::client::BoptestPlant::new(
            url,
            testcase,
            pairs(&map.outputs),
            pairs(&map.inputs),
            start,
            warmup,
        )
        .map_err(|e| anyhow!(e))?;
        if *setpoints {
            return Ok(Box::new(
                plant.with_setpoints(&map.heat).map_err(|e| anyhow!(e))?,
            ));
        }
        Ok(Box::new(plant))
    }
}

/// Where an FMU runs: in a worker process (fsid itself, as `fsid
/// fmu-worker`) unless asked, so that a crash in the FMU's code is an
/// error and not the end of fsid.
pub fn isolation(in_process: bool) -> Result<fmi::Isolation> {
    if in_process {
        return Ok(fmi::Isolation::InProcess);
    }
    let program = std::env::current_exe()
        .map_err(|e| anyhow!("cannot find fsid's own executable to run the FMU worker ({e})"))?;
    Ok(fmi::Isolation::Worker {
        program,
        args: vec!["fmu-worker".into()],
    })
}

/// A plant kind on its weather: where `mpc::deploy` gets its plants.
pub struct Source<'a> {
    pub kind: &'a PlantKind,
    pub weather: &'a Weather,
}

impl mpc::deploy::PlantSource for Source<'_> {
    fn make(&self, start: f64, initial: f64) -> Result<Box<dyn Plant>, mpc::deploy::PlantFailure> {
        self.kind
            .make(self.weather, start, initial)
            .map_err(|e| format!("{e:#}").into())
    }

    fn warmed_up_by_itself(
        &self,
        start: f64,
        warm_up: f64,
    ) -> Result<Option<Box<dyn Plant>>, mpc::deploy::PlantFailure> {
        self.kind
            .warmed_up_by_itself(start, warm_up)
            .map_err(|e| format!("{e:#}").into())
    }

    fn own_controls(
        &self,
        start: f64,
    ) -> Result<Option<Box<dyn Plant>>, mpc::deploy::PlantFailure> {
        self.kind
            .own_controls(start)
            .map_err(|e| format!("{e:#}").into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A server started again on a runs folder numbers on from its runs.
    #[test]
    fn energyplus_runs_number_on_from_those_there() {
        let dir = tempfile::tempdir().unwrap();
        for name in ["run-2", "run-10", "run-x", "notes"] {
            std::fs::create_dir(dir.path().join(name)).unwrap();
        }
        let map: EnergyPlusMap = toml::from_str(
            "floor_area = 1.0\n[outputs]\nT_a = \"Zone Mean Air Temperature:A\"\n[inputs]\nQ_a = \"A\"\n",
        )
        .unwrap();
        let kind =
            |runs: PathBuf| EnergyPlusKind::new("m.idf".into(), map.clone(), "w.epw".into(), runs);
        assert_eq!(kind(dir.path().into()).made.load(Ordering::SeqCst), 10);
        assert_eq!(kind(dir.path().join("none")).made.load(Ordering::SeqCst), 0);
    }
}
