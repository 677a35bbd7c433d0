//! `fsid deploy-mpc`: the identified aggregate model as an MPC against the
//! emulator, and what it is worth. Everything that can be wrong with the
//! inputs (model against plant, comfort file, weather coverage) is checked
//! before the loop starts; the loop then runs to the end or stops with what
//! it had. Writes the recorded table (CSV and Parquet), `kpis.json`, and
//! hands the records to `report::deploy` for the figures and the page. The
//! warm-up, the controller and both loops are `mpc::deploy`'s (the Python
//! package's `fsid.deploy_mpc` runs the same); this file reads, checks and
//! writes around them.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::plant::PlantKind;
use anyhow::{anyhow, bail, Context, Result};
use fsid_app::memory::RunSize;
use identify::controller_model::ControllerModel;
use mpc::comfort::ComfortSchedule;
use mpc::controllers::mpc::Mpc;
use mpc::controllers::mpc::Wiring;
use mpc::deploy::{Deployment, Forecast, WARM_UP};
use mpc::kpi::Kpis;
use mpc::plant::Plant;
use mpc::predictor::Tabulated;
use mpc::price::Price;
use mpc::settings::MpcSettings;
use mpc::simulation::{Outcome, Record, Simulation};
use serde::Serialize;

use crate::modelfile::{write_atomic, Aggregate};
use crate::report::deploy::{ClosedLoop, Inputs};
use crate::table::{ReadOptions, Table};

#[derive(Clone)]
pub struct DeployArgs {
    pub model: PathBuf,
    pub plant: String,
    pub plant_map: Option<PathBuf>,
    pub building: Option<PathBuf>,
    pub weather: Option<PathBuf>,
    /// Hold the weather's last values past its end instead of refusing.
    pub weather_hold: bool,
    /// Heat, or the planned air temperatures as setpoints (a BOPTEST plant).
    pub mpc_output: mpc::controllers::mpc::Output,
    /// Seconds after 1 January 00:00 of the weather year.
    pub start: f64,
    pub days: f64,
    pub comfort: Option<PathBuf>,
    pub price: PriceSpec,
    pub forecast: String,
    /// `--gains`: `profile` (the learned profiles, the measured gains' own),
    /// `mean` (the profiles' constants alone) or a table of `Qg_<zone>` columns.
    pub gains: String,
    pub baseline: bool,
    /// The controller's settings; its comfort and price are read from
    /// `comfort` and `price` above when the run starts.
    pub mpc: MpcSettings,
    pub noise: f64,
    pub seed: u64,
    pub out: PathBuf,
    /// Where an EnergyPlus plant's runs go (`OUT.energyplus` beside the
    /// final `--out`, not its staging folder).
    pub energyplus_runs: PathBuf,
    /// `--report-week`: the first second of the week the report shows.
    pub report_week: Option<f64>,
    pub quiet: bool,
}

// The warm-up and the loops themselves: `mpc::deploy` (shared with the Python package).

#[derive(Serialize)]
struct KpiFile {
    mpc: Kpis,
    #[serde(skip_serializing_if = "Option::is_none")]
    baseline: Option<Kpis>,
    /// The plant's own KPIs of the MPC's run (a BOPTEST test case's).
    #[serde(skip_serializing_if = "Option::is_none")]
    boptest: Option<serde_json::Value>,
    settings: SettingsEcho,
}

/// The run's settings as `kpis.json` echoes them: the controller's own
/// ([`MpcSettings`]) with the run's around them.
#[derive(Serialize)]
pub struct SettingsEcho {
    pub model: String,
    pub start: f64,
    pub days: f64,
    #[serde(flatten)]
    pub mpc: MpcSettings,
    pub price: String,
    pub noise: f64,
    pub seed: u64,
    pub forecast: String,
}

/// What a run leaves for the summary and the report.
pub struct Deployed {
    pub mpc: Kpis,
    pub baseline: Option<Kpis>,
    /// What the baseline is: fsid's thermostat, or the building's own controls.
    pub baseline_name: &'static str,
    pub seconds: f64,
    pub report: ClosedLoop,
}

impl SettingsEcho {
    /// As (name, value) pairs, for the report.
    pub fn pairs(&self) -> Vec<(String, String)> {
        let value = serde_json::to_value(self).expect("plain settings serialize");
        value
            .as_object()
            .map(|m| {
                m.iter()
                    .map(|(k, v)| (k.clone(), v.to_string().trim_matches('"').to_string()))
                    .collect()
            })
            .unwrap_or_default()
    }
}

pub fn run(args: DeployArgs) -> Result<Deployed> {
    let clock = Instant::now();
    let week = report_week(&args)?;
    let setup = Setup::new(&args)?;
    // The plant is first built here (warmed up); a plant that cannot start leaves no folder behind.
    let sim = setup.mpc_simulation(&args)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("{}: cannot create the folder", args.out.display()))?;
    let bar = crate::progress::bar(setup.steps(&args), "MPC", args.quiet);
    let looped = close_loop(sim, &mut || bar.inc(1));
    bar.finish_and_clear();
    let baseline = if args.baseline {
        let bar = crate::progress::bar((args.days * 1440.0) as usize, "baseline", args.quiet);
        let b = setup.run_baseline(&args, &mut || bar.inc(1))?;
        bar.finish_and_clear();
        Some(b)
    } else {
        None
    };
    let mut deployed = setup.finish(&args, looped, baseline, week)?;
    deployed.seconds = clock.elapsed().as_secs_f64();
    Ok(deployed)
}

/// An MPC's closed loop, run and not yet written.
pub(crate) struct Looped {
    outcome: Outcome,
    /// The plant's own KPIs (a BOPTEST test case's).
    own: Option<serde_json::Value>,
}

/// Runs the MPC's loop to the end (or its failure) and asks the plant for its own KPIs.
pub(crate) fn close_loop(
    mut sim: Simulation<Box<dyn Plant>, Mpc>,
    on_step: &mut dyn FnMut(),
) -> Looped {
    let outcome = sim.run(on_step);
    // A plant that failed may have ended its test: what fsid has is still written.
    let own = sim.plant.own_kpis().unwrap_or_else(|e| {
        tracing::warn!(%e, "the plant's own KPIs could not be fetched");
        None
    });
    Looped { outcome, own }
}

/// `--report-week` as a time of the run, which may run past 31 December
/// into the next year; it must start inside the run.
pub(crate) fn report_week(args: &DeployArgs) -> Result<Option<f64>> {
    const YEAR: f64 = 365.0 * 86_400.0;
    let Some(day) = args.report_week else {
        return Ok(None);
    };
    let end = args.start + args.days * 86_400.0;
    let week = if day < args.start { day + YEAR } else { day };
    if week >= end {
        let clock = crate::calendar::Clock::year_seconds();
        return Err(crate::args::Usage(format!(
            "--report-week {}: outside the run, which goes from {} to {}",
            clock.date(day),
            clock.date(args.start),
            clock.date(end - 1.0)
        ))
        .into());
    }
    Ok(Some(week))
}

/// Refuse a run whose LP or record would not fit in
/// `fsid_app::memory::MEMORY_LIMIT`, naming the flag that makes it large.
fn check_memory(args: &DeployArgs, ss: &identify::statespace::StateSpace) -> Result<()> {
    fsid_app::memory::check_memory(&args.mpc, args.days, RunSize::of(ss, &args.mpc))
        .map_err(|e| anyhow!(e.line(|field| format!("--{field}"))))
}

fn check_stop(o: &Outcome, who: &'static str) -> Result<()> {
    Ok(mpc::deploy::finished(o, who)?)
}

/// Everything read and checked before the loop.
pub(crate) struct Setup {
    aggregate: Aggregate,
    plant: PlantKind,
    weather: weather::Weather,
    comfort: ComfortSchedule,
    price: Price,
    forecast: Option<Tabulated>,
    gains: mpc::predictor::GainsInputs,
    zones: Vec<String>,
    floor_area: f64,
}

impl Setup {
    pub(crate) fn new(args: &DeployArgs) -> Result<Self> {
        mpc::deploy::validate_run(args.start, args.days, args.noise, &args.mpc)
            .map_err(|e| crate::args::setting(&e))?;
        let model = crate::validate::read_model(&args.model)?;
        let name = args.model.display();
        let aggregate = mpc::deploy::controllable(&model, &name.to_string())?.clone();
        let mut plant = PlantKind::new(&args.plant, &args.plant_map, &args.building)?;
        if args.mpc_output == mpc::controllers::mpc::Output::Setpoint {
            if args.baseline && !plant.has_own_controls() {
                bail!("--baseline with --mpc-output setpoint: the baseline is the building's own controls, which only an EnergyPlus plant has here; run it without --baseline");
            }
            plant.take_setpoints()?;
            if let Some(timestep) = plant.timestep()? {
                if args.mpc.step > timestep {
                    tracing::warn!(
                        "--step {} with --mpc-output setpoint: each step's setpoint is the plan's temperature at the step's end, which the plant's HVAC reaches in its first timestep ({timestep} s) and then holds, heating up to a step early; --step {timestep} (with a --horizon of as many hours) plans the pre-heat where it is needed",
                        args.mpc.step
                    );
                }
            }
        }
        plant.energyplus_files(&args.weather, args.energyplus_runs.clone())?;
        plant.check_step(args.mpc.step, "--step")?;
        plant.check_step(args.mpc.observe_every, "--observe-every")?;
        let weather = crate::loaders::load_weather(&args.weather)?;
        let comfort = match &args.comfort {
            Some(p) => ComfortSchedule::read(p)?,
            None => ComfortSchedule::default(),
        };
        let price = args.price.price()?;
        let zones = plant.zones()?;
        let floor_area = plant.floor_area();
        let forecast = forecast(&args.forecast)?;
        let gains = gains(args, &model)?;
        let setup = Self {
            aggregate,
            gains,
            plant,
            weather,
            comfort,
            price,
            forecast,
            zones,
            floor_area,
        };
        setup.check(args)?;
        Ok(setup)
    }

    /// Model against plant, and forecast and price coverage: one line each, before the loop.
    fn check(&self, args: &DeployArgs) -> Result<()> {
        let name = args.model.display();
        let ss = &self.aggregate.state_space;
        let (outputs, inputs) = self.plant.signals()?;
        let mut disturbances: Vec<String> = mpc::predictor::DISTURBANCES
            .iter()
            .map(|d| d.to_string())
            .collect();
        disturbances.extend(self.gains.rows.iter().map(|(n, _)| n.clone()));
        Wiring::with_disturbances(&ss.inputs, &ss.outputs, &inputs, &outputs, &disturbances)
            .map_err(|e| anyhow!("{name}: {e}"))?;
        if ss.d.iter().any(|v| *v != 0.0) {
            bail!("{name}: the aggregate has a direct feedthrough (D != 0); the MPC needs a strictly proper model");
        }
        let deployment = self.deployment(args);
        let end = deployment.end_with_horizon();
        if let Some(path) = &args.comfort {
            self.comfort
                .covers(args.start, end)
                .map_err(|e| anyhow!("{}: {e}", path.display()))?;
        }
        if let PriceSpec::File(path) = &args.price {
            price_covers(path, &self.price, args.start, end - args.mpc.step)?;
        }
        deployment
            .predictor()
            .covers(args.start, end)
            .map_err(|e| {
                let source = match &args.forecast[..] {
                    "perfect" => args
                        .weather
                        .as_ref()
                        .map_or("the weather".into(), |p| p.display().to_string()),
                    f => f.to_string(),
                };
                anyhow!("{source}: {e}")
            })?;
        crate::loaders::check_covers(
            &self.weather,
            &args.weather,
            (args.start - WARM_UP, end),
            args.weather_hold,
        )?;
        check_memory(args, ss)
    }

    /// The run as `mpc::deploy` takes it.
    fn deployment(&self, args: &DeployArgs) -> Deployment<'_> {
        Deployment {
            aggregate: &self.aggregate,
            mpc: MpcSettings {
                comfort: self.comfort.clone(),
                price: self.price.clone(),
                ..args.mpc.clone()
            },
            start: args.start,
            days: args.days,
            noise: args.noise,
            seed: args.seed,
            zones: self.zones.clone(),
            floor_area: self.floor_area,
            forecast: match &self.forecast {
                Some(t) => Forecast::Tabulated(t.clone()),
                None => Forecast::Perfect(self.weather.clone()),
            },
            setpoints: args.mpc_output == mpc::controllers::mpc::Output::Setpoint,
            gains: self.gains.clone(),
        }
    }

    /// The plants of both loops.
    fn source(&self) -> crate::plant::Source<'_> {
        crate::plant::Source {
            kind: &self.plant,
            weather: &self.weather,
        }
    }

    /// The MPC's control steps in the run.
    pub(crate) fn steps(&self, args: &DeployArgs) -> usize {
        self.deployment(args).steps()
    }

    /// The plant is in process (fsid's emulator): runs of it may go side by side.
    pub(crate) fn in_process(&self) -> bool {
        matches!(self.plant, PlantKind::Emulator(_))
    }

    /// Bytes one MPC run plans to take (its LP and its record), as [`check_memory`] costs them.
    pub(crate) fn memory(&self, args: &DeployArgs) -> f64 {
        let ss = &self.aggregate.state_space;
        let m = fsid_app::memory::memory(&args.mpc, args.days, RunSize::of(ss, &args.mpc));
        m.lp + m.record
    }

    /// The thermostat baseline's loop, warmed up as the MPC's was.
    pub(crate) fn run_baseline(
        &self,
        args: &DeployArgs,
        on_step: &mut dyn FnMut(),
    ) -> Result<(Record, Kpis)> {
        let out = self.deployment(args).baseline(&self.source(), on_step)?;
        Ok((out.record, out.kpis))
    }

    /// Writes a run's record, `kpis.json`, figures and report into `args.out`.
    pub(crate) fn finish(
        &self,
        args: &DeployArgs,
        looped: Looped,
        baseline: Option<(Record, Kpis)>,
        week: Option<f64>,
    ) -> Result<Deployed> {
        let clock = Instant::now();
        let Looped { outcome, own } = looped;
        let baseline_kpis = baseline.as_ref().map(|(_, k)| k.clone());
        write_outputs(args, self, &outcome, &baseline_kpis, own)?;
        let stopped = check_stop(&outcome, "the MPC");
        let mpc = outcome.kpis.clone();
        let report = ClosedLoop::new(Inputs {
            zones: &self.zones,
            states: &self.aggregate.state_space.states,
            comfort: &self.comfort,
            utc_offset: self.weather.location.time_zone,
            record: outcome.record,
            kpis: outcome.kpis,
            baseline,
            week,
            settings: self.echo(args).pairs(),
        });
        report.figures(&args.out)?;
        stopped?;
        if report.mpc.time.len() >= 2 {
            let mut html =
                crate::report::Html::new(&format!("fsid deploy-mpc: {}", args.model.display()));
            report.section(&mut html, &args.out)?;
            html.write(&args.out.join("report.html"))?;
        }
        Ok(Deployed {
            mpc,
            baseline: baseline_kpis,
            baseline_name: if args.mpc_output == mpc::controllers::mpc::Output::Setpoint {
                "own"
            } else {
                "thermostat"
            },
            seconds: clock.elapsed().as_secs_f64(),
            report,
        })
    }

    /// The MPC's loop on the plant warmed up (`mpc::deploy`), ready to run.
    pub(crate) fn mpc_simulation(
        &self,
        args: &DeployArgs,
    ) -> Result<Simulation<Box<dyn Plant>, Mpc>> {
        Ok(self.deployment(args).mpc_simulation(&self.source())?)
    }

    fn echo(&self, args: &DeployArgs) -> SettingsEcho {
        SettingsEcho {
            model: args.model.display().to_string(),
            start: args.start,
            days: args.days,
            mpc: args.mpc.clone(),
            price: args.price.to_string(),
            noise: args.noise,
            seed: args.seed,
            forecast: args.forecast.clone(),
        }
    }
}

// The model's fitness to control (its aggregate, no first-order hold): `mpc::deploy::controllable`.

/// `perfect` (the plant's weather) or `csv:FILE` (columns time, Ta, Isol).
/// The model's gains inputs and their forecasts, as `--gains` says; a table
/// is read whole and must cover the run and its last horizon.
fn gains(args: &DeployArgs, model: &ControllerModel) -> Result<mpc::predictor::GainsInputs> {
    use mpc::predictor::GainsSource;
    let name = args.model.display();
    let table = match args.gains.as_str() {
        "profile" | "mean" => None,
        path => Some(gains_table(Path::new(path), args)?),
    };
    let mut inputs =
        mpc::deploy::gains_inputs(model, table.as_ref()).map_err(|e| match &table {
            Some(_) => anyhow!("{}: {e}", args.gains),
            None => anyhow!("{name}: {e}"),
        })?;
    if args.gains == "mean" {
        for (input, source) in &mut inputs.rows {
            if identify::gains::is_basis(input) && input != fsid_base::signals::GAINS_BASIS[0] {
                *source = GainsSource::Zero;
            }
        }
    }
    Ok(inputs)
}

/// A `--gains` file: time and `Qg_<zone>` columns, complete, covering the run.
fn gains_table(path: &Path, args: &DeployArgs) -> Result<mpc::deploy::GainsTable> {
    let t = Table::read(path, &ReadOptions::default())?;
    let names: Vec<String> = t
        .names()
        .filter(|n| fsid_base::signals::Kind::Gains.zone(n).is_some())
        .map(String::from)
        .collect();
    let columns = names
        .iter()
        .map(|n| Ok((n.clone(), t.complete_column(n)?)))
        .collect::<Result<Vec<_>>>()?;
    let end = args.start + args.days * 86_400.0 + args.mpc.horizon as f64 * args.mpc.step;
    let (first, last) = (t.time.first().copied(), t.time.last().copied());
    match (first, last) {
        (Some(a), Some(b)) if t.time.len() >= 2 && a <= args.start && end <= b => {}
        _ => bail!(
            "{}: the gains cover {} s to {} s, but the run and its last horizon need {} s to {end} s",
            path.display(),
            first.unwrap_or(f64::NAN),
            last.unwrap_or(f64::NAN),
            args.start
        ),
    }
    Ok(mpc::deploy::GainsTable {
        time: t.time.clone(),
        columns,
    })
}

fn forecast(spec: &str) -> Result<Option<Tabulated>> {
    if spec == "perfect" {
        return Ok(None);
    }
    if let Some(path) = spec.strip_prefix("csv:") {
        let t = Table::read(Path::new(path), &ReadOptions::default())?;
        return Ok(Some(Tabulated {
            time: t.time.clone(),
            ta: t.complete_column("Ta")?,
            isol: t.complete_column("Isol")?,
        }));
    }
    bail!("--forecast {spec}: expected `perfect` or `csv:FILE`")
}

/// What `--price` names: one of BOPTEST's scenarios or a file.
#[derive(Debug, Clone, PartialEq)]
pub enum PriceSpec {
    /// The paper's 1 per kWh.
    Unit,
    Scenario(mpc::price::Scenario),
    File(PathBuf),
}

impl std::fmt::Display for PriceSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self {
            PriceSpec::Unit => write!(f, "1"),
            PriceSpec::Scenario(s) => write!(f, "{}", s.name()),
            PriceSpec::File(p) => write!(f, "{}", p.display()),
        }
    }
}

impl PriceSpec {
    fn price(&self) -> Result<Price> {
        match self {
            PriceSpec::Unit => Ok(Price::default()),
            PriceSpec::Scenario(s) => Ok(s.price()),
            PriceSpec::File(p) => read_price(p),
        }
    }
}

/// A price file must hold every time the loop and its last horizon price.
fn price_covers(path: &Path, price: &Price, from: f64, to: f64) -> Result<()> {
    let Price::Series { time, .. } = price else {
        return Ok(());
    };
    let (first, last) = (time[0], time[time.len() - 1]);
    if first > from {
        bail!(
            "{}: the prices start at t = {first} s, after the run's first step at t = {from} s: the first time not covered is {from} s",
            path.display()
        );
    }
    // A file holds from its first row's time to its last row's.
    if last < to {
        bail!(
            "{}: the prices end at t = {last} s, but the run and its horizon need them to t = {to} s: nothing after t = {last} s",
            path.display()
        );
    }
    Ok(())
}

/// A price file: columns `time` (s) and `price` (per kWh).
fn read_price(path: &Path) -> Result<Price> {
    let t = Table::read(path, &ReadOptions::default())?;
    let value = t.complete_column("price")?;
    Ok(Price::Series {
        time: t.time.clone(),
        value,
    })
}

fn write_outputs(
    args: &DeployArgs,
    setup: &Setup,
    outcome: &Outcome,
    baseline: &Option<Kpis>,
    own: Option<serde_json::Value>,
) -> Result<()> {
    let out = &args.out;
    write_record(&out.join("closed_loop.csv"), &outcome.record)?;
    write_record(&out.join("closed_loop.parquet"), &outcome.record)?;
    write_atomic(
        &out.join("kpis.json"),
        &KpiFile {
            mpc: outcome.kpis.clone(),
            baseline: baseline.clone(),
            boptest: own,
            settings: setup.echo(args),
        },
    )
}

fn write_record(path: &Path, record: &Record) -> Result<()> {
    crate::table::write_numbers(path, &record.columns, &record.rows)
}

/// The headline figures, as the terminal shows them.
pub fn summary(d: &Deployed) -> String {
    let row = |name: &str, k: &Kpis| {
        format!(
            "{name:<10} {:>12.1} {:>10.2} {:>10.1} {:>10.2} {:>10.1e} {:>9}\n",
            k.discomfort_kelvin_hours,
            k.tdis_tot,
            k.energy_kwh,
            k.ener_tot,
            k.time_rat,
            k.fallbacks
        )
    };
    let mut s = format!(
        "{:<10} {:>12} {:>10} {:>10} {:>10} {:>10} {:>9}\n",
        "", "discomfort", "tdis_tot", "energy", "ener_tot", "time_rat", "fallbacks"
    );
    s += &format!(
        "{:<10} {:>12} {:>10} {:>10} {:>10} {:>10} {:>9}\n",
        "", "[K h]", "[K h/zone]", "[kWh]", "[kWh/m2]", "[-]", ""
    );
    s += &row("MPC", &d.mpc);
    if let Some(b) = &d.baseline {
        s += &row(d.baseline_name, b);
    }
    s
}
