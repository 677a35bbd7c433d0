//! An EnergyPlus model as fsid's plant: the working copy written, the run
//! started (in a worker process unless the map asks otherwise) and met at
//! every zone timestep.
//!
//! Heat mode (the default): each input is an ideal convective heat into its
//! zone, W: an `OtherEquipment` of 1 W design level, no fuel, whose `Power
//! Level` actuator fsid sets; the zone's own thermostat is held at 5 degC
//! heating and 40 degC cooling so that its HVAC neither heats nor cools.
//! Setpoint mode: each input is the zone's heating setpoint, degC (the
//! `Zone Temperature Control` actuator, cooling held at 40 degC), and the
//! heat the zone's HVAC delivered (`Zone Air System Sensible Heating
//! Energy`) is read back as [`Plant::delivered`].
//! The untouched model ([`EnergyPlusPlant::untouched`], setpoint mode's
//! baseline): no actuator set, the model's own thermostats, schedules and
//! HVAC; the heat delivered read back as in setpoint mode and the zones'
//! own heating setpoints (`Zone Thermostat Heating Setpoint Temperature`)
//! as [`Plant::own_setpoints`]. In every mode the map's `meters` are summed
//! over the run ([`Plant::energy_tallies`]) and reported by EnergyPlus too.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use closed_loop::plant::{Plant, PlantError};

use crate::idf::{Idf, RunPeriod};
use crate::library::{locate, Api};
use crate::map::EnergyPlusMap;
use crate::run::{Actuator, Event, Session, Setup, Variable};
use crate::worker::Remote;

/// Heat mode's thermostat, degC: low enough that the zone's heating stays
/// off, high enough that its cooling does.
const HELD_HEATING: f64 = 5.0;
const HELD_COOLING: f64 = 40.0;

/// What the untouched model reports of its own thermostats, per zone.
const OWN_SETPOINTS: [(&str, &str); 2] = [
    ("Zone Thermostat Heating Setpoint Temperature", "heating"),
    ("Zone Thermostat Cooling Setpoint Temperature", "cooling"),
];

/// Where EnergyPlus runs.
#[derive(Debug, Clone)]
pub enum Isolation {
    /// On a thread of this process: one at a time (two EnergyPlus runs on
    /// threads of one process were seen to differ in the fifth decimal).
    InProcess,
    /// In `program args...`, a process that calls [`crate::worker::serve_stdio`].
    Worker {
        /// The worker's executable.
        program: PathBuf,
        /// Its arguments.
        args: Vec<String>,
    },
}

/// How a plant is made.
#[derive(Debug, Clone)]
pub struct Options {
    /// The first step's start, s of the weather's year; a midnight.
    pub start: f64,
    /// The run's folder: the working copy and EnergyPlus's own output.
    pub folder: PathBuf,
    /// Inputs are heating setpoints (setpoint mode), not heat.
    pub setpoints: bool,
    /// Where EnergyPlus runs (the map's `in_process` overrides a worker).
    pub isolation: Isolation,
}

/// A model that does not fit its map or does not start.
#[derive(Debug, thiserror::Error)]
pub enum EnergyPlusError {
    /// The model cannot be read or used.
    #[error(transparent)]
    Idf(#[from] crate::idf::IdfError),
    /// The library cannot be found or loaded.
    #[error(transparent)]
    Library(#[from] crate::library::LibraryError),
    /// A zone the map names is not in the model.
    #[error("{file}: no zone `{zone}` ({role}){hint}")]
    NoZone {
        /// The model's path.
        file: String,
        /// The zone the map names.
        zone: String,
        /// The fsid signal.
        role: String,
        /// The model's closest zones.
        hint: String,
    },
    /// A start EnergyPlus cannot begin at (its run periods begin at midnight).
    #[error("start {start} s: expected a midnight of the weather's 365-day year (EnergyPlus's run period begins on a day)")]
    Start {
        /// The start asked for, s.
        start: f64,
    },
    /// The run folder cannot be written.
    #[error("{folder}: cannot write the working copy ({source})")]
    Folder {
        /// The run's folder.
        folder: String,
        /// Why.
        source: std::io::Error,
    },
    /// EnergyPlus refused the model or failed before the first step.
    #[error("{0}")]
    Run(String),
}

/// What the plant's exchange cost.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Timing {
    /// Zone timesteps run.
    pub steps: u64,
    /// EnergyPlus's own time over them, s.
    pub energyplus: f64,
    /// fsid's time in EnergyPlus's callbacks over them (the data exchange
    /// API calls), s.
    pub callbacks: f64,
    /// fsid's wall time in them, EnergyPlus's included, s.
    pub wall: f64,
    /// CPU time over them, s: EnergyPlus's own, and the exchange's (fsid's
    /// thread in the steps, and the run's thread in the callbacks; what it
    /// ran, apart from the waits for a core that a loaded machine adds).
    pub cpu_energyplus: f64,
    /// See [`Timing::cpu_energyplus`].
    pub cpu_exchange: f64,
}

impl Timing {
    /// The exchange's time a zone timestep, s: the wall time less
    /// EnergyPlus's own (the callbacks' and the round trip to the run).
    pub fn exchange_per_step(&self) -> f64 {
        (self.wall - self.energyplus) / self.steps.max(1) as f64
    }
}

enum Link {
    InProcess(Session),
    Worker(Remote),
}

impl Link {
    fn step(&mut self, inputs: &[f64]) -> Result<Event, String> {
        match self {
            Link::InProcess(s) => s.step(inputs.to_vec()),
            Link::Worker(r) => r.step(inputs),
        }
    }
}

/// An EnergyPlus model as the plant.
pub struct EnergyPlusPlant {
    link: Link,
    outputs: Vec<String>,
    inputs: Vec<String>,
    origin: f64,
    steps: u64,
    timestep: f64,
    timestep_field: String,
    now: Vec<f64>,
    delivered: Option<Vec<f64>>,
    setpoints: bool,
    /// The untouched model: the zones' own heating setpoints, read after the outputs.
    untouched: bool,
    own_setpoints: Option<Vec<f64>>,
    own_cooling: Option<Vec<f64>>,
    meters: Vec<String>,
    /// Each meter summed since the first step, J.
    metered: Vec<f64>,
    folder: PathBuf,
    timing: Timing,
}

/// What fsid does to the model's controls.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Controls {
    /// fsid's inputs in the actuators (heat or setpoints, as the options say).
    Fsid,
    /// None: the model's own.
    Untouched,
}

/// `zone` as the model writes it, case aside; else an error with the closest.
fn model_zone(idf: &Idf, zone: &str, role: &str) -> Result<String, EnergyPlusError> {
    let zones = idf.zones();
    if let Some(z) = zones.iter().find(|z| z.eq_ignore_ascii_case(zone)) {
        return Ok(z.clone());
    }
    let mut close: Vec<(f64, &String)> = zones
        .iter()
        .map(|z| {
            (
                strsim::normalized_levenshtein(&z.to_lowercase(), &zone.to_lowercase()),
                z,
            )
        })
        .collect();
    close.sort_by(|a, b| b.0.total_cmp(&a.0));
    let names: Vec<&str> = close.iter().take(3).map(|(_, z)| z.as_str()).collect();
    Err(EnergyPlusError::NoZone {
        file: idf.file.clone(),
        zone: zone.to_string(),
        role: role.to_string(),
        hint: if names.is_empty() {
            " (the model has no zones)".into()
        } else {
            format!("; closest: {}", names.join(", "))
        },
    })
}

/// The name of fsid's heat input in `zone`, as fsid adds it to the working copy.
pub fn heat_object(zone: &str) -> String {
    format!("{zone} fsid heat")
}

impl EnergyPlusPlant {
    /// The model's zone timestep, s, read from the model alone.
    pub fn timestep(model: &Path) -> Result<f64, EnergyPlusError> {
        Ok(Idf::read(model)?.timestep()?)
    }

    /// The model at `model` on `weather` as `map` and `options` say, run
    /// through its warm-up to `options.start`.
    pub fn new(
        model: &Path,
        weather: &Path,
        map: &EnergyPlusMap,
        options: &Options,
    ) -> Result<Self, EnergyPlusError> {
        Self::start(model, weather, map, options, Controls::Fsid)
    }

    /// The untouched model (its own thermostats, schedules and HVAC; the
    /// inputs it is handed are ignored), read as in setpoint mode: the
    /// baseline of setpoint mode.
    pub fn untouched(
        model: &Path,
        weather: &Path,
        map: &EnergyPlusMap,
        options: &Options,
    ) -> Result<Self, EnergyPlusError> {
        let options = Options {
            setpoints: true,
            ..options.clone()
        };
        Self::start(model, weather, map, &options, Controls::Untouched)
    }

    fn start(
        model: &Path,
        weather: &Path,
        map: &EnergyPlusMap,
        options: &Options,
        controls: Controls,
    ) -> Result<Self, EnergyPlusError> {
        let idf = Idf::read(model)?;
        let timestep = idf.timestep()?;
        let day = options.start / 86_400.0;
        let period = (day >= 0.0 && day.fract() == 0.0)
            .then(|| RunPeriod::from_day(day as u32, map.first_weekday))
            .flatten()
            .ok_or(EnergyPlusError::Start {
                start: options.start,
            })?;
        let setup = Self::setup(&idf, weather, map, options, &period, controls)?;
        let started_at = Instant::now();
        let (link, started) = if map.in_process {
            let api = Arc::new(Api::load(&setup.library)?);
            let (s, e) = Session::start(api, setup).map_err(EnergyPlusError::Run)?;
            (Link::InProcess(s), e)
        } else {
            match &options.isolation {
                Isolation::InProcess => {
                    let api = Arc::new(Api::load(&setup.library)?);
                    let (s, e) = Session::start(api, setup).map_err(EnergyPlusError::Run)?;
                    (Link::InProcess(s), e)
                }
                Isolation::Worker { program, args } => {
                    let (r, e) =
                        Remote::start(program, args, &setup).map_err(EnergyPlusError::Run)?;
                    (Link::Worker(r), e)
                }
            }
        };
        let Event::Started {
            outputs,
            timestep: theirs,
            day_of_year,
            day_of_week,
        } = started
        else {
            return Err(EnergyPlusError::Run("EnergyPlus did not start".into()));
        };
        tracing::info!(
            "EnergyPlus: warm-up done in {:.1} s, day {day_of_year} (weekday {day_of_week}, 1 = Sunday), in {}",
            started_at.elapsed().as_secs_f64(),
            options.folder.display()
        );
        // fsid's calendar and EnergyPlus's must agree on the day and weekday.
        let expected_weekday = ((map.first_weekday + day as u32) % 7 + 1) % 7 + 1;
        if day_of_year != day as i32 + 1
            || day_of_week != expected_weekday as i32
            || (theirs - timestep).abs() > 1e-6
        {
            return Err(EnergyPlusError::Run(format!(
                "EnergyPlus began on day {day_of_year}, weekday {day_of_week} (1 = Sunday), timestep {theirs} s: expected day {}, weekday {expected_weekday}, timestep {timestep} s",
                day as u32 + 1
            )));
        }
        let untouched = controls == Controls::Untouched;
        let mut now = outputs;
        let (own_setpoints, own_cooling) = if untouched {
            let mut heating = now.split_off(map.outputs.len());
            let cooling = heating.split_off(map.inputs.len());
            (Some(heating), Some(cooling))
        } else {
            (None, None)
        };
        Ok(Self {
            link,
            outputs: map.outputs.keys().cloned().collect(),
            inputs: map.inputs.keys().cloned().collect(),
            origin: options.start,
            steps: 0,
            timestep,
            timestep_field: format!("Timestep,{};", (3600.0 / timestep).round()),
            now,
            delivered: None,
            setpoints: options.setpoints,
            untouched,
            own_setpoints,
            own_cooling,
            metered: vec![0.0; map.meters.len()],
            meters: map.meters.clone(),
            folder: options.folder.clone(),
            timing: Timing::default(),
        })
    }

    /// The working copy written, and what the run exchanges.
    fn setup(
        idf: &Idf,
        weather: &Path,
        map: &EnergyPlusMap,
        options: &Options,
        period: &RunPeriod,
        controls: Controls,
    ) -> Result<Setup, EnergyPlusError> {
        let report = |name: &str, key: &str| {
            vec![
                "Output:Variable".to_string(),
                key.to_string(),
                name.to_string(),
                "Timestep".into(),
            ]
        };
        let mut extra = Vec::new();
        let mut outputs = Vec::new();
        for ours in map.outputs.keys() {
            let (name, key) = map.output(ours).expect("checked when read");
            extra.push(report(name, key));
            outputs.push(Variable {
                name: name.into(),
                key: key.into(),
                role: format!("{ours} in the plant map"),
            });
        }
        let (mut actuators, mut held, mut delivered) = (vec![], vec![], vec![]);
        let (mut own, mut own_cooling) = (vec![], vec![]);
        for (ours, zone) in &map.inputs {
            let role = format!("{ours} in the plant map");
            let zone = model_zone(idf, zone, &role)?;
            let setpoint = |control: &str| Actuator {
                component: "Zone Temperature Control".into(),
                control: control.into(),
                key: zone.clone(),
                role: role.clone(),
            };
            if controls == Controls::Untouched {
                for (name, what) in OWN_SETPOINTS {
                    extra.push(report(name, &zone));
                    let variable = Variable {
                        name: name.into(),
                        key: zone.clone(),
                        role: format!("the own {what} setpoint for {ours}"),
                    };
                    match what {
                        "heating" => own.push(variable),
                        _ => own_cooling.push(variable),
                    }
                }
            } else {
                held.push((setpoint("Cooling Setpoint"), HELD_COOLING));
            }
            if options.setpoints {
                if controls == Controls::Fsid {
                    actuators.push(setpoint("Heating Setpoint"));
                }
                extra.push(report("Zone Air System Sensible Heating Rate", &zone));
                delivered.push(Variable {
                    name: "Zone Air System Sensible Heating Energy".into(),
                    key: zone.clone(),
                    role: format!("the heat delivered for {ours}"),
                });
            } else {
                let name = heat_object(&zone);
                extra.push(
                    [
                        "OtherEquipment",
                        &name,
                        "None",
                        &zone,
                        "ALWAYS_ON",
                        "EquipmentLevel",
                        "1.0",
                        "",
                        "",
                        "0",
                        "0",
                        "0",
                    ]
                    .iter()
                    .map(|s| s.to_string())
                    .collect(),
                );
                extra.push(report("Other Equipment Convective Heating Rate", &name));
                actuators.push(Actuator {
                    component: "OtherEquipment".into(),
                    control: "Power Level".into(),
                    key: name.to_uppercase(),
                    role: role.clone(),
                });
                held.push((setpoint("Heating Setpoint"), HELD_HEATING));
            }
        }
        outputs.extend(own);
        outputs.extend(own_cooling);
        for meter in &map.meters {
            extra.push(vec![
                "Output:Meter".into(),
                meter.clone(),
                "Timestep".into(),
            ]);
        }
        if !options.setpoints
            && !idf.has_object("Schedule:Constant", "ALWAYS_ON")
            && !idf.has_object("Schedule:Compact", "ALWAYS_ON")
        {
            extra.push(vec![
                "Schedule:Constant".into(),
                "ALWAYS_ON".into(),
                "".into(),
                "1".into(),
            ]);
        }
        let folder = &options.folder;
        let write_error = |source| EnergyPlusError::Folder {
            folder: folder.display().to_string(),
            source,
        };
        std::fs::create_dir_all(folder).map_err(write_error)?;
        // A previous run's error file must not speak for this one.
        let _ = std::fs::remove_file(folder.join("eplusout.err"));
        let copy = folder.join(idf.working_name());
        std::fs::write(&copy, idf.working_copy(period, &extra)).map_err(write_error)?;
        Ok(Setup {
            library: locate(map.library.as_deref())?,
            model: copy,
            weather: absolute(weather),
            folder: absolute(folder),
            outputs,
            delivered,
            actuators,
            held,
            meters: map.meters.clone(),
        })
    }

    /// The run's folder: the working copy and EnergyPlus's own output.
    pub fn folder(&self) -> &Path {
        &self.folder
    }

    /// The untouched model's own cooling setpoints over the last advance, degC.
    pub fn own_cooling_setpoints(&self) -> Option<Vec<f64>> {
        self.own_cooling.clone()
    }

    /// What the exchange has cost so far.
    pub fn timing(&self) -> Timing {
        self.timing
    }
}

fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}

impl Plant for EnergyPlusPlant {
    fn outputs(&self) -> &[String] {
        &self.outputs
    }

    fn inputs(&self) -> &[String] {
        &self.inputs
    }

    fn time(&self) -> f64 {
        self.origin + self.steps as f64 * self.timestep
    }

    fn read(&mut self) -> Result<Vec<f64>, PlantError> {
        Ok(self.now.clone())
    }

    fn advance(&mut self, interval: f64, inputs: &[f64]) -> Result<(), PlantError> {
        let n = interval / self.timestep;
        if !(n >= 1.0 - 1e-9 && (n - n.round()).abs() < 1e-9) {
            return Err(PlantError(format!(
                "a step of {interval} s: expected a whole number of the model's timestep ({} s, `{}`)",
                self.timestep, self.timestep_field
            )));
        }
        let n = n.round() as u64;
        let mut delivered = vec![0.0; inputs.len()];
        let (mut own, mut cooling) = (vec![0.0; inputs.len()], vec![0.0; inputs.len()]);
        for _ in 0..n {
            let (t0, cpu0) = (Instant::now(), crate::run::thread_cpu());
            let event = self.link.step(inputs).map_err(PlantError)?;
            self.timing.wall += t0.elapsed().as_secs_f64();
            self.timing.cpu_exchange += crate::run::thread_cpu() - cpu0;
            let Event::Step {
                mut outputs,
                delivered: d,
                meters,
                seconds,
                callbacks,
                cpu,
                ..
            } = event
            else {
                return Err(PlantError(format!(
                    "EnergyPlus answered {event:?} to a step"
                )));
            };
            self.timing.energyplus += seconds;
            self.timing.callbacks += callbacks;
            self.timing.cpu_energyplus += cpu.energyplus;
            self.timing.cpu_exchange += cpu.callbacks;
            self.timing.steps += 1;
            self.steps += 1;
            if self.untouched {
                let mut held = outputs.split_off(self.outputs.len());
                let held_cooling = held.split_off(self.inputs.len());
                for (sum, h) in own.iter_mut().zip(held) {
                    *sum += h / n as f64;
                }
                for (sum, h) in cooling.iter_mut().zip(held_cooling) {
                    *sum += h / n as f64;
                }
            }
            self.now = outputs;
            for (sum, d) in delivered.iter_mut().zip(d) {
                *sum += d / n as f64;
            }
            for (sum, j) in self.metered.iter_mut().zip(meters) {
                *sum += j;
            }
        }
        if self.setpoints {
            self.delivered = Some(delivered);
        }
        if self.untouched {
            self.own_setpoints = Some(own);
            self.own_cooling = Some(cooling);
        }
        Ok(())
    }

    fn delivered(&self) -> Option<Vec<f64>> {
        self.delivered.clone()
    }

    fn takes_setpoints(&self) -> bool {
        self.setpoints
    }

    fn timestep(&self) -> Option<f64> {
        Some(self.timestep)
    }

    fn energy_tallies(&self) -> Vec<(String, f64)> {
        self.meters
            .iter()
            .zip(&self.metered)
            .map(|(m, j)| (m.clone(), j / 3.6e6))
            .collect()
    }

    fn own_setpoints(&self) -> Option<Vec<f64>> {
        self.own_setpoints.clone()
    }
}

impl Drop for EnergyPlusPlant {
    fn drop(&mut self) {
        let t = self.timing;
        if t.steps > 0 {
            let each = |s: f64| 1e6 * s / t.steps as f64;
            let cpu = if crate::run::cpu_timing() {
                format!(
                    "; CPU time {:.1} us each in EnergyPlus, {:.1} us in the exchange",
                    each(t.cpu_energyplus),
                    each(t.cpu_exchange)
                )
            } else {
                String::new()
            };
            tracing::info!(
                "EnergyPlus: {} zone timesteps, {:.1} us each in EnergyPlus, {:.1} us each in the exchange ({:.1} us of it in the callbacks){cpu}",
                t.steps,
                each(t.energyplus),
                each(t.wall - t.energyplus),
                each(t.callbacks),
            );
        }
    }
}
