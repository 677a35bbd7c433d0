//! A deployment: the identified aggregate model (model.json's) as an MPC
//! against a plant over a period, and the thermostat's baseline over the
//! same period; what `fsid deploy-mpc` and the Python package's
//! `fsid.deploy_mpc` both run (moved here from the binary's `src/deploy.rs`,
//! which keeps reading and checking the files, writing the outputs and the
//! report). The plant is warmed up for a day under the thermostat first (or
//! by itself, where it can: a BOPTEST test case), and both loops start from
//! the same warmed-up state.

use identify::controller_model::{Aggregate, ControllerModel};
use identify::discretize::Hold;

use crate::comfort::ComfortSchedule;
use crate::controllers::from_model::{BuildError, Identified};
use crate::controllers::mpc::Mpc;
use crate::controllers::thermostat::Thermostat;
use crate::kpi::KpiCalculator;
use crate::plant::Plant;
pub use crate::plant::{PlantFailure, PlantSource};
use crate::predictor::{
    GainsInputs, GainsSource, PerfectForecast, Predictor, Tabulated, WithGains,
};
use crate::settings::{MpcSettings, SettingsError};
use crate::simulation::{LoopError, Outcome, Simulation, SimulationSettings, Stop};

/// Warm-up before the start, s: the paper's one day, under the thermostat.
pub const WARM_UP: f64 = 86_400.0;
/// The observer's unmeasured states and the plant's nodes at the warm-up's
/// start, degC (the paper's).
pub const INITIAL_STATE: f64 = 20.0;

/// What stops a deployment.
#[derive(Debug, thiserror::Error)]
pub enum DeployError {
    /// The plant could not be made.
    #[error("{0}")]
    Plant(PlantFailure),
    /// The model and settings make no controller.
    #[error(transparent)]
    Build(#[from] BuildError),
    /// The model cannot control (no aggregate, or fitted under a first-order hold).
    #[error("{0}")]
    Model(String),
    /// The MPC cannot give setpoints for this plant.
    #[error("{0}")]
    Setpoints(String),
    /// A loop stopped before its end.
    #[error("{who} stopped at t = {time} s after {steps} steps: {error} (what it had is written)")]
    Stopped {
        /// Which loop: "the MPC", "the baseline", "the warm-up".
        who: &'static str,
        /// When, on the plant's clock, s.
        time: f64,
        /// Steps it had run.
        steps: usize,
        /// What failed.
        error: LoopError,
    },
}

/// Measured gains over the run (`deploy-mpc --gains FILE`): time (s, on the
/// plant's clock) and `Qg_<zone>` columns, W.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GainsTable {
    /// s, increasing.
    pub time: Vec<f64>,
    /// `(Qg_<zone>, W per row)`.
    pub columns: Vec<(String, Vec<f64>)>,
}

/// The forecast of every gains input of `model`'s aggregate: a learned
/// profile's signals from its calendar; a measured `Qg_<zone>` from
/// `table` where one is given, else from the zone's regression of the
/// column it was fitted on (`measured_gains_profile`). The error is one line
/// naming the input.
pub fn gains_inputs(
    model: &ControllerModel,
    table: Option<&GainsTable>,
) -> Result<GainsInputs, String> {
    let Some(aggregate) = &model.aggregate else {
        return Ok(GainsInputs::default());
    };
    let mut rows = Vec::new();
    for input in &aggregate.state_space.inputs {
        let source = if identify::gains::is_basis(input) {
            let spec = model.gains.clone().ok_or_else(|| {
                format!("the model's input {input} is a gains profile's signal, but the model has no `gains`")
            })?;
            GainsSource::Signal(spec)
        } else if let Some(zone) = fsid_base::signals::Kind::Gains.zone(input) {
            measured_gains(model, zone, input, table)?
        } else {
            continue;
        };
        rows.push((input.clone(), source));
    }
    Ok(GainsInputs { rows })
}

fn measured_gains(
    model: &ControllerModel,
    zone: &str,
    input: &str,
    table: Option<&GainsTable>,
) -> Result<GainsSource, String> {
    if let Some(t) = table {
        let (_, values) = t.columns.iter().find(|(n, _)| n == input).ok_or_else(|| {
            format!("the gains file has no column {input}, an input of the model")
        })?;
        return Ok(GainsSource::Table {
            time: t.time.clone(),
            values: values.clone(),
        });
    }
    let profile = model
        .zones
        .get(zone)
        .and_then(|z| z.measured_gains_profile.clone());
    match (model.gains.clone(), profile) {
        (Some(spec), Some(p)) => Ok(GainsSource::Profile(spec, p)),
        _ => Err(format!(
            "the model's input {input} (measured gains) has no forecast: give --gains FILE with a time and a {input} column"
        )),
    }
}

/// The forecast the MPC plans with.
#[derive(Clone)]
pub enum Forecast {
    /// The plant's own weather (the paper's perfect forecast).
    Perfect(weather::Weather),
    /// A table of Ta and Isol.
    Tabulated(Tabulated),
}

/// One deployment: the model, the controller's settings and the period.
pub struct Deployment<'a> {
    /// model.json's aggregate.
    pub aggregate: &'a Aggregate,
    /// The controller's settings, its comfort and price the run's.
    pub mpc: MpcSettings,
    /// The first step, s of the weather's year.
    pub start: f64,
    /// Days run.
    pub days: f64,
    /// Measurement noise on every output, degC.
    pub noise: f64,
    /// The seed of the measurement noise.
    pub seed: u64,
    /// The plant's zones (for the KPIs and the thermostat).
    pub zones: Vec<String>,
    /// The plant's floor area, m2 (the KPIs per m2).
    pub floor_area: f64,
    /// What the MPC plans with.
    pub forecast: Forecast,
    /// The MPC gives the planned air temperatures as setpoints, not heat.
    pub setpoints: bool,
    /// The model's gains inputs and their forecasts (none: the weather alone).
    pub gains: GainsInputs,
}

/// The run around the controller: when, how long, and the readings' noise.
/// Its `Default` is `fsid deploy-mpc`'s and `fsid.deploy_mpc`'s: the paper's
/// winter, 1 December to 31 March.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSettings {
    /// The first step, s of the weather's year.
    pub start: f64,
    /// Days to run.
    pub days: f64,
    /// Measurement noise on every zone temperature, K.
    pub noise: f64,
    /// Seed of the measurement noise.
    pub seed: u64,
}

impl Default for RunSettings {
    fn default() -> Self {
        Self {
            // 1 December of a year of 365 days: day 335.
            start: 334.0 * 86_400.0,
            days: 121.0,
            noise: 0.3,
            seed: 1,
        }
    }
}

impl RunSettings {
    /// Each in its range, by field.
    pub fn validate(&self) -> Result<(), SettingsError> {
        use identify::settings::{positive_to, within, MAX_DAYS};
        positive_to("days", self.days, MAX_DAYS, " days")?;
        within("start", self.start, -1e11, 1e11, " s")?;
        within("noise", self.noise, 0.0, crate::settings::MAX_SPREAD, " K")
    }
}

/// A run of `days` from `start` (s) with `noise` (K) on every reading, and
/// the controller's settings, each in its range, by field: what
/// [`Deployment::validate`] checks before it has a model.
pub fn validate_run(
    start: f64,
    days: f64,
    noise: f64,
    mpc: &MpcSettings,
) -> Result<(), SettingsError> {
    let run = RunSettings {
        start,
        days,
        noise,
        seed: 0,
    };
    run.validate()?;
    mpc.validate()
}

/// Both loops' outcomes.
pub struct Ran {
    /// The MPC's (it may have stopped early: see its `stop`).
    pub mpc: Outcome,
    /// The thermostat's, if asked for.
    pub baseline: Option<Outcome>,
}

impl Deployment<'_> {
    /// The MPC's steps: a progress bar's length.
    pub fn steps(&self) -> usize {
        (self.days * 86_400.0 / self.mpc.step).round() as usize
    }

    /// The baseline's steps (a minute each).
    pub fn baseline_steps(&self) -> usize {
        (self.days * 1440.0) as usize
    }

    /// The first time past the run the forecast must hold (its last horizon), s.
    pub fn end_with_horizon(&self) -> f64 {
        self.start + self.days * 86_400.0 + self.mpc.horizon as f64 * self.mpc.step
    }

    /// A fresh predictor of the run's forecast.
    pub fn predictor(&self) -> Box<dyn Predictor> {
        let weather: Box<dyn Predictor> = match &self.forecast {
            Forecast::Tabulated(t) => Box::new(t.clone()),
            Forecast::Perfect(w) => Box::new(PerfectForecast { weather: w.clone() }),
        };
        if self.gains.rows.is_empty() {
            return weather;
        }
        Box::new(WithGains {
            weather,
            gains: self.gains.clone(),
        })
    }

    fn comfort(&self) -> &ComfortSchedule {
        &self.mpc.comfort
    }

    fn kpis(&self, step: f64) -> KpiCalculator {
        KpiCalculator::new(
            self.comfort().clone(),
            self.mpc.price.clone(),
            self.floor_area,
            self.zones.clone(),
            step,
        )
    }

    /// The baseline's controller, which also warms the plant up.
    fn thermostat(&self) -> Thermostat {
        Thermostat::new(self.comfort().clone(), self.zones.len(), self.mpc.u_max)
    }

    /// The plant after the day of warm-up, at `start`.
    pub fn warmed_up(&self, source: &dyn PlantSource) -> Result<Box<dyn Plant>, DeployError> {
        if let Some(plant) = source
            .warmed_up_by_itself(self.start, WARM_UP)
            .map_err(DeployError::Plant)?
        {
            return Ok(plant);
        }
        let plant = source
            .make(self.start - WARM_UP, INITIAL_STATE)
            .map_err(DeployError::Plant)?;
        let step = plant_step(plant.as_ref());
        let settings = SimulationSettings {
            end: self.start,
            step,
            substep: step,
            noise: 0.0,
            ..Default::default()
        };
        let mut sim = Simulation::new(plant, self.thermostat(), settings, self.kpis(step));
        let out = sim.run(&mut || {});
        finished(&out, "the warm-up")?;
        Ok(sim.plant)
    }

    /// The run's settings and the controller's, each in its range, by field.
    pub fn validate(&self) -> Result<(), SettingsError> {
        validate_run(self.start, self.days, self.noise, &self.mpc)?;
        self.settings(self.mpc.step, THERMOSTAT_STEP)
            .validate(self.start)
    }

    /// A loop of `step` on a plant that moves in `plant_step`s.
    fn settings(&self, step: f64, plant_step: f64) -> SimulationSettings {
        SimulationSettings {
            end: self.start + self.days * 86_400.0,
            step,
            substep: plant_step.min(step),
            noise: self.noise,
            reading: if step == self.mpc.step {
                self.mpc.observe_every
            } else {
                step
            },
            seed: self.seed,
        }
    }

    /// The MPC on `plant`'s signals.
    pub fn controller(&self, plant: &dyn Plant) -> Result<Mpc, DeployError> {
        let settings = MpcSettings {
            initial_state: INITIAL_STATE,
            ..self.mpc.clone()
        };
        let mut mpc = Mpc::from_model(
            Identified::from(self.aggregate),
            plant.inputs(),
            plant.outputs(),
            self.predictor(),
            settings,
        )?;
        if self.setpoints {
            mpc.output_setpoints(plant.inputs())
                .map_err(DeployError::Setpoints)?;
        }
        Ok(mpc)
    }

    /// The MPC's loop on the warmed-up plant, ready to run.
    pub fn mpc_simulation(
        &self,
        source: &dyn PlantSource,
    ) -> Result<Simulation<Box<dyn Plant>, Mpc>, DeployError> {
        let plant = self.warmed_up(source)?;
        let controller = self.controller(plant.as_ref())?;
        let plant_step = plant_step(plant.as_ref());
        Ok(Simulation::new(
            plant,
            controller,
            self.settings(self.mpc.step, plant_step),
            self.kpis(self.mpc.step),
        ))
    }

    /// The thermostat in every zone at the comfort schedule's lower bound,
    /// acting every minute as a real one would (every step of a plant that
    /// moves in whole steps, [`Plant::timestep`]), run to the end.
    ///
    /// In setpoint mode the baseline is the building's own controls instead:
    /// the untouched plant ([`PlantSource::own_controls`]) over the same
    /// period, scored over the same comfort bounds.
    pub fn baseline(
        &self,
        source: &dyn PlantSource,
        on_step: &mut dyn FnMut(),
    ) -> Result<Outcome, DeployError> {
        if self.setpoints {
            return self.own_controls(source, on_step);
        }
        let plant = self.warmed_up(source)?;
        let step = plant_step(plant.as_ref());
        let mut sim = Simulation::new(
            plant,
            self.thermostat(),
            self.settings(step, step),
            self.kpis(step),
        );
        let out = sim.run(on_step);
        finished(&out, "the baseline")?;
        Ok(out)
    }

    /// The untouched plant under its own controls, run to the end.
    fn own_controls(
        &self,
        source: &dyn PlantSource,
        on_step: &mut dyn FnMut(),
    ) -> Result<Outcome, DeployError> {
        let plant = source
            .own_controls(self.start)
            .map_err(DeployError::Plant)?
            .ok_or_else(|| {
                DeployError::Setpoints(
                    "the baseline in setpoint mode is the building's own controls, and this plant has none (an EnergyPlus model has)".into(),
                )
            })?;
        let step = plant_step(plant.as_ref());
        let untouched = Untouched(self.comfort().clone());
        let mut sim = Simulation::new(plant, untouched, self.settings(step, step), self.kpis(step));
        let out = sim.run(on_step);
        finished(&out, "the baseline")?;
        Ok(out)
    }

    /// Both loops, for a caller with nothing to do between them (the
    /// binary creates its output folder once the plant has started).
    pub fn run(
        &self,
        source: &dyn PlantSource,
        baseline: bool,
        on_step: &mut dyn FnMut(),
    ) -> Result<Ran, DeployError> {
        self.validate()
            .map_err(|e| DeployError::Build(BuildError::Settings(e)))?;
        let mut sim = self.mpc_simulation(source)?;
        let mpc = sim.run(on_step);
        let baseline = if baseline {
            Some(self.baseline(source, on_step)?)
        } else {
            None
        };
        Ok(Ran { mpc, baseline })
    }
}

/// The controller of a plant under its own controls, which ignores what it
/// is handed: the comfort's lower bound, for a record that has no better
/// (the plant's own setpoints replace it where it reports them).
struct Untouched(ComfortSchedule);

impl crate::controller::Controller for Untouched {
    fn control(
        &mut self,
        t: f64,
        measured: &[f64],
    ) -> Result<Vec<f64>, crate::controller::ControllerError> {
        Ok(vec![self.0.at(t).0; measured.len()])
    }
}

/// A loop that ran to its end, or the error saying where `who` stopped.
pub fn finished(o: &Outcome, who: &'static str) -> Result<(), DeployError> {
    match &o.stop {
        Stop::Finished => Ok(()),
        Stop::Failed { time, error } => Err(DeployError::Stopped {
            who,
            time: *time,
            // The steps done and recorded, not the one that failed.
            steps: o.record.rows.len(),
            error: error.clone(),
        }),
    }
}

/// model.json's aggregate, if the model can control: it has one, and no
/// zone was fitted with a first-order hold. The aggregate is discretized
/// with a zero-order hold (the planned heat and the forecast held over each
/// step): a zone fitted with a first-order hold on an input would be
/// predicted under a hold it was not fitted with. `name` names the model in
/// the message.
pub fn controllable<'a>(
    model: &'a ControllerModel,
    name: &str,
) -> Result<&'a Aggregate, DeployError> {
    for (zone, z) in &model.zones {
        let hold = &z.chosen_attempt().hold;
        if let Some((input, _)) = hold.iter().find(|(_, h)| **h == Hold::Foh) {
            return Err(DeployError::Model(format!(
                "{name}: zone `{zone}` was fitted with a first-order hold on `{input}`, but deploy-mpc \
                 holds every input over a step: fit it again without --hold foh to control with it"
            )));
        }
    }
    model.aggregate.as_ref().ok_or_else(|| {
        DeployError::Model(format!(
            "{name}: the model has no aggregate; fit it again with `fsid fit`"
        ))
    })
}

/// The warm-up's and the baseline's step, s: the thermostat's minute, or
/// the plant's own step where it moves only in whole ones (EnergyPlus).
fn plant_step(plant: &dyn Plant) -> f64 {
    plant.timestep().unwrap_or(THERMOSTAT_STEP)
}

/// The thermostat's decision interval on a plant that moves in any step, s.
const THERMOSTAT_STEP: f64 = 60.0;
