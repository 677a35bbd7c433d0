//! `fsid`: from building measurements to a controller model. A thin binary
//! over the `identify` and `mpc` crates: argument parsing, files, reports.
//!
//! Exit codes: 0 success; 1 the work failed (bad input file, unusable data:
//! the message names file, column and row); 2 the command line was wrong
//! (every value is checked by its clap value parser in `args`); 70 an
//! internal error (a panic, caught by the hook installed in `main`).

mod args;
mod calendar;
mod demo;
mod deploy;
mod energyplus;
mod excite;
mod fit;
mod fleet;
mod fleet_excite;
mod fmu;
mod gains_report;
mod loaders;
mod modelfile;
mod outputs;
mod plant;
mod plots;
mod progress;
mod report;
mod serve;
mod sweep;
mod table;
mod validate;

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{anyhow, Result};
use clap::{Args, CommandFactory, FromArgMatches, Parser, Subcommand};
use fsid_app::fleet_excite::FleetExcite;
use identify::building::FitOptions;
use identify::Settings;
use mpc::deploy::RunSettings;
use mpc::settings::MpcSettings;

use crate::table::ReadOptions;

#[derive(Parser)]
#[command(
    name = "fsid",
    version,
    about = "From building measurements to a grey-box model and a model predictive controller"
)]
struct Cli {
    /// Print only errors and warnings.
    #[arg(long, short, global = true)]
    quiet: bool,
    /// Also log what each step does (the MPC's solver failures and fallbacks are logged as warnings anyway).
    #[arg(long, short, global = true)]
    verbose: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Make identification data: the emulator under the hysteresis controller, with noisy sensors.
    #[command(after_help = EXCITE_EXAMPLES)]
    Excite(excite::ExciteArgs),
    /// FMI 2.0 FMUs: `info`, `simulate`, and the emulator exported as one.
    #[command(subcommand)]
    Fmu(FmuCli),
    /// The emulator's building: `fsid emulator info`.
    #[command(subcommand)]
    Emulator(EmulatorCli),
    /// Fit grey-box RC models of every zone by maximum likelihood.
    #[command(after_help = FIT_EXAMPLES)]
    Fit(FitCli),
    /// How good is a model: the RMSEs of the paper's figure 4, residual diagnostics, plots.
    #[command(after_help = VALIDATE_EXAMPLES)]
    Validate(ValidateCli),
    /// The paper's whole example on the shipped defaults: excite, fit, validate, MPC and baseline, one report.
    Demo(DemoCli),
    /// Run the model as an MPC against the emulator, closed loop: KPIs, table, plots.
    #[command(name = "deploy-mpc", after_help = DEPLOY_EXAMPLES)]
    DeployMpc(DeployCli),
    /// Many buildings at once: `fsid fleet fit` on every core, `fsid fleet excite` makes a synthetic fleet.
    #[command(subcommand)]
    Fleet(FleetCli),
    /// Serve fsid's plants as BOPTEST test cases behind BOPTEST's REST API.
    #[command(after_help = SERVE_EXAMPLES)]
    Serve(ServeCli),
    /// EnergyPlus models: `comfort` makes a comfort file from a model's own thermostats.
    #[command(subcommand, name = "energyplus")]
    EnergyPlus(EnergyPlusCli),
    /// fsid's own worker process for an FMU (see fmi::worker); not for users.
    #[command(name = "fmu-worker", hide = true)]
    FmuWorker,
    /// Runs one EnergyPlus model for a parent fsid over stdin and stdout (internal).
    #[command(name = "energyplus-worker", hide = true)]
    EnergyPlusWorker,
}

const DEPLOY_EXAMPLES: &str = "\
The aggregate of model.json, discretized at --step, runs as the paper's MPC:
a time-varying Kalman filter, a perfect weather forecast and the LP of
equation 3 (Clarabel), against the emulator warmed up for a day, with 0.3
degC noise on every measurement. Default: 1 December to 31 March. Writes
closed_loop.csv / .parquet, kpis.json (BOPTEST's tdis_tot, ener_tot,
cost_tot, time_rat) and figures 5 to 7 as SVG into --out.

Comfort file (TOML; every key optional):
  first_weekday = \"monday\"
  [weekday]  from = 7.0, to = 22.0, low = 21.0, high = 24.0
  [weekend]  from = 9.0, to = 23.0, low = 20.0, high = 25.0
  [night]    low = 17.0, high = 26.0
Or a CSV comfort file: columns time (s), low, high (degC), each row in force
until the next, the last row's time its end (`fsid energyplus comfort`).
Price file: CSV with columns time (s) and price (per kWh), a staircase.

Examples:
  fsid deploy-mpc model.json --baseline
  fsid deploy-mpc model.json --start 01-08 --days 14 --out jan/
  fsid deploy-mpc model.json --comfort office.toml --price tariff.csv --horizon 48
  fsid deploy-mpc model.json --baseline --comfort-probability 0.6,0.75,0.9,0.95,0.99   # the trade-off";

const SERVE_EXAMPLES: &str = "\
The built-in test case `fsid_house` is the nine-zone house on the Uccle TMY:
inputs oveHeaZon_<zone>_u (W) with oveHeaZon_<zone>_activate (0: the baseline
thermostat), measurements reaTZon_<zone>_y (K), reaQHea_<zone>_y (W). Any
*.toml in --testcases adds a test case (see boptest/testcases/house.toml).

Examples:
  fsid serve
  fsid serve --bind 127.0.0.1:0 --testcases cases/ --max-tests 16";

const FLEET_EXCITE_EXAMPLES: &str = "\
Writes into DIR, per house: house_0001.csv (data in fsid's columns: T_house,
Q_house, Ta, Isol), house_0001.toml (its building, for fsid excite --building)
and house_0001.truth.json (what was drawn; ua, ua_ambient, ua_air, ua_ground
in W/K; capacity in J/K); fleet_truth.json holds every house's truth. The
ranges drawn from are in docs/guide/fleets-and-python.md, \"A synthetic fleet\".

Examples:
  fsid fleet excite 100 --out fleet --seed 1
  fsid fleet excite 8 --out small --days 28 --step 600";

#[derive(Args)]
struct FleetExciteCli {
    /// How many houses.
    #[arg(value_parser = clap::value_parser!(u32).range(1..=fsid_app::fleet_excite::MAX_HOUSES as i64))]
    count: u32,
    /// The folder to write (replaced whole at the end).
    #[arg(long)]
    out: PathBuf,
    /// Seed of the draws and of the measurement noise.
    #[arg(long, default_value_t = FleetExcite::default().seed)]
    seed: u64,
    /// Day of the year of the first sample (1 = 1 January).
    #[arg(long, default_value_t = FleetExcite::default().start_day, value_parser = args::day_of_year)]
    start: f64,
    /// Days of data.
    #[arg(long, default_value_t = FleetExcite::default().days, value_parser = args::positive)]
    days: f64,
    /// Seconds between samples.
    #[arg(long, default_value_t = FleetExcite::default().step, value_parser = args::positive)]
    step: f64,
    /// Standard deviation of the measurement noise, degC.
    #[arg(long, default_value_t = FleetExcite::default().noise, value_parser = args::non_negative)]
    noise: f64,
}

#[derive(Args)]
struct ServeCli {
    /// Address to listen on (port 0: any free port; the address is printed).
    #[arg(long, default_value = "127.0.0.1:5000")]
    bind: std::net::SocketAddr,
    /// A folder of test case files (*.toml) beside the built-in one.
    #[arg(long, value_name = "DIR")]
    testcases: Option<PathBuf>,
    /// Tests running at once, at most.
    #[arg(long, default_value_t = boptest::ServeSettings::default().max_tests)]
    max_tests: usize,
    /// A test no call touched for this long is stopped, s.
    #[arg(long, default_value_t = boptest::ServeSettings::default().idle_timeout.as_secs_f64())]
    idle_timeout: f64,
}

#[derive(Args)]
struct DemoCli {
    /// Two weeks of January at 30-minute steps instead of four winter months (under a minute).
    #[arg(long)]
    quick: bool,
    /// Output folder.
    #[arg(long, default_value = "demo")]
    out: PathBuf,
}

/// `Parser` as well as `Args`: the demo parses its deploy-mpc run from
/// these same attributes; the controller's defaults are [`MpcSettings`]'s.
#[derive(Parser)]
#[command(name = "deploy-mpc")]
struct DeployCli {
    /// The model file from `fsid fit` (its aggregate is the controller model).
    model: PathBuf,
    /// The plant: `emulator` (the built-in house, or --building), `fmu:PATH.fmu` (FMI 2.0, with --plant-map), `dymola` (with --plant-map and its [dymola] table) `boptest:http://HOST:PORT/TESTCASE` (a BOPTEST test case, with --plant-map) or `energyplus:MODEL.idf` (an EnergyPlus model, with --plant-map and --weather FILE.epw; docs/guide/energyplus.md).
    #[arg(long, default_value = "emulator", value_parser = args::plant)]
    plant: String,
    /// For an FMU plant: which FMU variable is each T_<zone> and Q_<zone>, and the floor area (TOML).
    #[arg(long, value_name = "MAP.toml")]
    plant_map: Option<PathBuf>,
    /// Building file for the emulator (default: the built-in nine-zone house).
    #[arg(long, value_name = "FILE")]
    building: Option<PathBuf>,
    /// Weather file of the plant (default: the built-in Uccle TMY).
    #[arg(long, value_name = "FILE")]
    weather: Option<PathBuf>,
    /// Run on when the weather file ends before the run does, holding its last values (refused otherwise).
    #[arg(long)]
    weather_hold: bool,
    /// What the MPC hands the plant: `heat` per zone, or `setpoint`: the air temperature it plans for the end of each step, as the zone's setpoint (a BOPTEST test case that takes setpoints, with [heat] in its plant map).
    #[arg(long, value_enum, default_value_t = mpc::controllers::mpc::Output::Heat)]
    mpc_output: mpc::controllers::mpc::Output,
    /// First day: MM-DD of the weather year, or the day of the year (1 = 1 January).
    #[arg(long, default_value = "12-01", value_parser = args::start_day)]
    start: f64,
    /// Days to run (default: to 31 March).
    #[arg(long, default_value_t = RunSettings::default().days, value_parser = args::positive)]
    days: f64,
    /// Control step, s.
    #[arg(long, default_value_t = MpcSettings::default().step, value_parser = args::positive)]
    step: f64,
    /// Steps in the horizon.
    #[arg(long, default_value_t = MpcSettings::default().horizon, value_parser = args::count())]
    horizon: usize,
    /// Comfort checkpoints per step: the bounds hold every step/N inside it, not only at its end (1: the paper's).
    #[arg(long, default_value_t = MpcSettings::default().checkpoints, value_parser = args::count())]
    checkpoints: usize,
    /// Comfort schedule (TOML, or a CSV of time,low,high such as `fsid energyplus comfort` makes; default: 21-24 degC weekdays 7-22 h, 20-25 weekends 9-23 h, 17-26 at night).
    #[arg(long, value_name = "FILE")]
    comfort: Option<PathBuf>,
    /// Price of heat: BOPTEST's `constant`, `dynamic` (day/night) or `highly_dynamic` (hourly, day-ahead-like) scenario, EUR/kWh, or a CSV file (time, price per kWh); default 1 per kWh.
    #[arg(long, value_name = "SCENARIO|FILE", value_parser = parse_price)]
    price: Option<deploy::PriceSpec>,
    /// Weather forecast: `perfect` (the plant's weather file) or `csv:FILE` (time, Ta, Isol).
    #[arg(long, default_value = "perfect", value_parser = args::forecast)]
    forecast: String,
    /// The model's gains inputs over the horizon: `profile` (the learned profiles of `fit --gains`; measured Qg_<zone> by their own fitted profile), `mean` (the profiles' constants alone), or a CSV/Parquet file of time and Qg_<zone> columns (W) covering the run.
    #[arg(long, default_value = "profile", value_name = "profile|mean|FILE")]
    gains: String,
    /// Also run the thermostat baseline (every zone at the comfort lower bound) and compare.
    #[arg(long)]
    baseline: bool,
    /// How the LP is solved: simplex (one LP per independent zone, a dense dual simplex), Clarabel on the whole LP, condensed (states eliminated) or sparse (states as variables), or riccati (an interior point on the whole LP, its Newton step a Riccati recursion: cost linear in the horizon).
    #[arg(long, value_enum, default_value_t = MpcSettings::default().formulation, value_parser = args::one_of::<mpc::optimizer::Formulation>)]
    formulation: mpc::optimizer::Formulation,
    /// Weight of a kelvin hour of discomfort, in price units.
    #[arg(long, default_value_t = MpcSettings::default().weight, value_parser = args::positive)]
    weight: f64,
    /// Heat per zone at most, W.
    #[arg(long, default_value_t = MpcSettings::default().u_max, value_parser = args::non_negative)]
    u_max: f64,
    /// Initial variance of every observer state, K^2.
    #[arg(long, default_value_t = MpcSettings::default().p0, value_parser = args::positive)]
    p0: f64,
    /// Process noise added to every observer state, K per step (standard deviation).
    #[arg(long, default_value_t = MpcSettings::default().observer_noise, value_parser = args::non_negative)]
    observer_noise: f64,
    /// Unmeasured heat in the controller's model: `none`, or `integrating`: a state Qd_<zone> per zone (W into its air node, a random walk) that the observer estimates and the plan holds over the horizon, so that heat the model does not see leaves no steady offset (docs/guide/disturbances.md).
    #[arg(long, value_enum, default_value_t = MpcSettings::default().disturbance)]
    disturbance: mpc::disturbance::Disturbance,
    /// How fast the unmeasured heat may wander: its random walk's standard deviation, W per sqrt(hour).
    #[arg(long, value_name = "W", default_value_t = MpcSettings::default().disturbance_noise, value_parser = args::non_negative)]
    disturbance_noise: f64,
    /// The probability each comfort bound holds under the observer's uncertainty (chance constraints), in (0.5, 1); several, comma-separated (0.6,0.9,0.99): one run per probability and the trade-off (tradeoff.csv, the report's figure).
    #[arg(long, value_name = "P[,P...]", value_delimiter = ',', default_values_t = [MpcSettings::default().comfort_probability], value_parser = parse_probability)]
    comfort_probability: Vec<f64>,
    /// A fixed distance inside the comfort bounds instead of chance constraints, K.
    #[arg(long, conflicts_with = "comfort_probability", value_parser = args::non_negative)]
    margin: Option<f64>,
    #[arg(long, value_name = "S", value_parser = args::positive, help = observe_every_help())]
    observe_every: Option<f64>,
    /// Measurement noise on every zone temperature, degC.
    #[arg(long, default_value_t = RunSettings::default().noise, value_parser = args::non_negative)]
    noise: f64,
    /// Seed of the measurement noise.
    #[arg(long, default_value_t = RunSettings::default().seed)]
    seed: u64,
    /// Output folder.
    #[arg(long, default_value = "mpc")]
    out: PathBuf,
    /// The first day (MM-DD or day of the year) of the week the report shows beside the whole run (default: the week with the most MPC discomfort).
    #[arg(long, value_name = "MM-DD", value_parser = args::start_day)]
    report_week: Option<f64>,
}

/// `--price`: a scenario's name, or else a file; a bare word that names
/// neither is a mistake.
fn parse_price(s: &str) -> std::result::Result<deploy::PriceSpec, String> {
    use mpc::price::Scenario;
    if let Some(scenario) = Scenario::from_name(s) {
        return Ok(deploy::PriceSpec::Scenario(scenario));
    }
    let path = PathBuf::from(s);
    if path.exists() || s.contains(['.', '/']) {
        return Ok(deploy::PriceSpec::File(path));
    }
    let names: Vec<&str> = Scenario::ALL.iter().map(|s| s.name()).collect();
    Err(format!(
        "no price scenario `{s}`: expected {} or a CSV file (time, price)",
        names.join(", ")
    ))
}

/// `--comfort-probability`: strictly between one half (no margin) and one (an infinite one).
fn parse_probability(s: &str) -> std::result::Result<f64, String> {
    match s.parse::<f64>() {
        Ok(p) if p > 0.5 && p < 1.0 => Ok(p),
        _ => Err(format!(
            "`{s}`: expected a probability in (0.5, 1), such as 0.9"
        )),
    }
}

const FIT_EXAMPLES: &str = "\
Columns: `time` (seconds, or ISO 8601 timestamps), `Ta` (degC), `Isol` (global
horizontal irradiance, W/m2), and per zone `T_<zone>` (degC) with `Q_<zone>` (W),
`Thm_<zone>` (heating medium temperature, degC) or `U_<zone>` (a heating signal of
unknown scale, entering through an estimated gain). Renames apply first, then scales.

Examples:
  fsid fit data.csv
  fsid fit data.csv --zone living --structure Ti,TiTe,TiTeTh --starts 12 -o living.json
  fsid fit data.csv --train 2021-01-01..2021-01-15 --validate 2021-01-15..2021-02-01
  fsid fit data.csv --validate none --select lr     # the whole record, likelihood-ratio tests
  # the Dutch house of Leprince et al. (';'-separated, solar in kW/m2; Thm is the
  # supply temperature while the boiler runs, 0 when off: a signal of unknown gain):
  fsid fit blg_1.csv --delimiter ';' --time t --rename yTi=T_house \\
      --rename Thm=U_house --rename Ps=Isol --scale Isol=1000 --validate none";

const EXCITE_EXAMPLES: &str = "\
The default house (datasets/house.toml, nine zones) on the default climate
(datasets/weather/Uccle.TMY), both built in, for January after one day of
warm-up: 3 kW on when the living room falls below 21 degC, off above 23, split
by floor area. Columns: time (s since 1 January), Ta, Isol, T_<zone> (measured,
with noise), Q_<zone>, Ttrue_<zone> (noise-free).

Examples:
  fsid excite -o data.csv
  fsid excite --days 28 --step 900 --seed 7 -o january.csv
  fsid excite --building my-house.toml --weather site.epw --sensor kitchen";

#[derive(Clone, Copy, clap::ValueEnum)]
enum Interface {
    CoSimulation,
    ModelExchange,
}

impl From<Interface> for fmi::Kind {
    fn from(i: Interface) -> Self {
        match i {
            Interface::CoSimulation => fmi::Kind::CoSimulation,
            Interface::ModelExchange => fmi::Kind::ModelExchange,
        }
    }
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum InputsInterpolation {
    Hold,
    Linear,
}

impl From<InputsInterpolation> for fmi::Interpolation {
    fn from(i: InputsInterpolation) -> Self {
        match i {
            InputsInterpolation::Hold => fmi::Interpolation::Hold,
            InputsInterpolation::Linear => fmi::Interpolation::Linear,
        }
    }
}

#[derive(Subcommand)]
enum FmuCli {
    /// What is inside, as `fmpy info` shows it: description, platforms, interfaces, default experiment, and the variables (causality, variability, type, unit, start, description).
    Info { fmu: PathBuf },
    /// Simulate from --start to --stop every --step, writing every Real output at every step (CSV).
    Simulate {
        fmu: PathBuf,
        /// Seconds (may be negative: `--start -86400`); default the FMU's default experiment, else 0.
        #[arg(long, allow_negative_numbers = true, value_parser = args::finite)]
        start: Option<f64>,
        /// Seconds; the last communication point is exactly here.
        #[arg(long, allow_negative_numbers = true, value_parser = args::finite)]
        stop: Option<f64>,
        /// Seconds between communication points (start + n step).
        #[arg(long, allow_negative_numbers = true, value_parser = args::positive)]
        step: Option<f64>,
        /// Inputs: CSV with `time` and a column per FMU input (every one of them, unless --allow-missing-inputs).
        #[arg(long, value_name = "CSV")]
        inputs: Option<PathBuf>,
        /// How inputs move between rows: `hold` (each row's value until the next: fsid's default, a controller's output) or `linear` (FMPy's default, a measured boundary condition).
        #[arg(long, value_enum, default_value = "hold")]
        inputs_interpolation: InputsInterpolation,
        /// Leave the FMU's inputs that --inputs has no column for at their start values.
        #[arg(long)]
        allow_missing_inputs: bool,
        /// Set a Real parameter or start value before initialization: NAME=VALUE (repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE", value_parser = args::name_number)]
        set: Vec<(String, f64)>,
        /// Run the FMU inside fsid rather than in a worker process: faster per step, but a crash in the FMU ends fsid.
        #[arg(long)]
        in_process: bool,
        /// Which interface: co-simulation (the FMU's own solver) or model exchange (fsid's stiff TR-BDF2 with events); default co-simulation where the FMU has it.
        #[arg(long, value_enum)]
        interface: Option<Interface>,
        /// Where to write: CSV, or Parquet for a name ending in .parquet.
        #[arg(long, default_value = "fmu.csv")]
        out: PathBuf,
    },
    /// Package fsid's emulator (the built-in house, or --building, on --weather) as an FMI 2.0 co-simulation FMU.
    ExportEmulator {
        #[arg(long, value_name = "FILE")]
        building: Option<PathBuf>,
        #[arg(long, value_name = "FILE")]
        weather: Option<PathBuf>,
        #[arg(short, long, default_value = "emulator.fmu")]
        output: PathBuf,
    },
}

#[derive(Subcommand)]
enum EnergyPlusCli {
    /// A comfort file (CSV: time, low, high) from the model's own thermostats: the untouched
    /// model run from --start for --days, low the zones' highest heating setpoint and high their
    /// lowest cooling setpoint at each zone timestep, as EnergyPlus reports them (its schedules,
    /// weekends and holidays). For deploy-mpc, cover its run and one horizon more (--days one more).
    Comfort {
        /// The EnergyPlus model (.idf or .epJSON).
        model: PathBuf,
        /// The plant map (its zones and library, as for --plant energyplus:MODEL).
        #[arg(long, value_name = "MAP.toml")]
        plant_map: PathBuf,
        /// The weather file EnergyPlus runs on (EPW).
        #[arg(long, value_name = "FILE.epw")]
        weather: PathBuf,
        /// First day: MM-DD of the weather year, or the day of the year (1 = 1 January).
        #[arg(long, value_parser = args::start_day)]
        start: f64,
        /// Days to run.
        #[arg(long, value_parser = args::positive)]
        days: f64,
        /// The comfort file to write (.csv).
        #[arg(long, short)]
        out: PathBuf,
    },
}

#[derive(Subcommand)]
enum EmulatorCli {
    /// Zones, floor areas, the UA value and the number of states.
    Info {
        /// Building file (default: the built-in nine-zone house).
        #[arg(long, value_name = "FILE")]
        building: Option<PathBuf>,
    },
}

const VALIDATE_EXAMPLES: &str = "\
Per zone: RMSE of a pure simulation of the training and the validation window,
of the one-step-ahead prediction and of the Kalman-updated output (validation
window), the Ljung-Box test and the nCPBES of the one-step residuals.

Examples:
  fsid validate model.json data.csv
  fsid validate model.json data.csv --from 1209600 --to 2419200 --out report/";

#[derive(Args)]
struct ValidateCli {
    /// The model file from `fsid fit`.
    model: PathBuf,
    /// The data file (read with the same options as for `fsid fit`).
    data: PathBuf,
    #[command(flatten)]
    read: ReadCli,
    /// Start of the validation window (default: the model's own).
    #[arg(long, value_name = "T", value_parser = args::time)]
    from: Option<String>,
    /// End of the validation window.
    #[arg(long, value_name = "T", value_parser = args::time)]
    to: Option<String>,
    /// Score the model on its own training window (labelled in-sample): for a model fitted with --validate none.
    #[arg(long)]
    in_sample: bool,
    /// Write validate.json and SVG plots into this folder.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// The first time of the week the report shows beside the whole window (default: the window's first).
    #[arg(long, value_name = "T", value_parser = args::time)]
    report_week: Option<String>,
}

#[derive(Args)]
struct FitCli {
    /// The data file: CSV or Parquet.
    data: PathBuf,
    #[command(flatten)]
    options: FitOptionsCli,
    /// Where to write the model.
    #[arg(short, long, default_value = "model.json")]
    output: PathBuf,
}

/// What `fit` and `fleet fit` share: how to read the data and what to fit.
#[derive(Args)]
struct FitOptionsCli {
    #[command(flatten)]
    read: ReadCli,
    /// Fit only this zone (repeatable; default: every `T_<zone>` column).
    #[arg(long = "zone", value_name = "NAME")]
    zones: Vec<String>,
    /// Structures to try, comma separated (default: all of Ti, TiTe, TiTh, TiTm, TiTeTh, TiTmTe; also TiTs, TiTmTh, TiTeThTs, TiTmTeTs, TiTeThTsAe when named).
    #[arg(long = "structure", value_delimiter = ',', value_name = "A,B,..", value_parser = args::structure)]
    structures: Vec<String>,
    /// Fit a user RC network written in TOML as well (repeatable; docs/reference/network-toml.md). Alone, it replaces the default structures.
    #[arg(long = "structure-file", value_name = "NET.toml")]
    structure_files: Vec<PathBuf>,
    /// Add a second solar aperture `Ae` onto the envelope node, where the structure has one.
    #[arg(long)]
    envelope_aperture: bool,
    /// The coupled variant: every zone's air also coupled to the other zones' measured temperatures (each zone must be heated on its own: zones whose heat moves as one signal are refused).
    #[arg(long)]
    coupled: bool,
    /// Initial guesses per structure (Latin hypercube).
    #[arg(long, default_value_t = Settings::default().starts, value_parser = args::count())]
    starts: usize,
    /// Seed of the initial guesses.
    #[arg(long, default_value_t = Settings::default().seed)]
    seed: u64,
    /// Training window FROM..TO (seconds of the time column, or timestamps; either end may be open). Default: the first half.
    #[arg(long, value_name = "FROM..TO", value_parser = args::window)]
    train: Option<String>,
    /// Validation window FROM..TO, which must not overlap training, or `none`: fit on the whole record (or --train alone). Default: the second half (or the rest beside --train).
    #[arg(long, value_name = "FROM..TO|none", value_parser = args::window)]
    validate: Option<String>,
    /// How each zone's structure is chosen: cv (the simplest within 2 % of the best validation simulation; the default with a validation window), lr (forward selection by likelihood-ratio tests from Ti; the default with --validate none) or bic.
    #[arg(long, value_enum, value_parser = args::one_of::<fit::Select>)]
    select: Option<fit::Select>,
    /// Level of the likelihood-ratio tests of --select lr.
    #[arg(long, default_value_t = FitOptions::default().alpha, value_parser = args::finite)]
    alpha: f64,
    /// A heating column (`Q_<zone>` or `Thm_<zone>`) of unknown scale: it enters through an estimated gain `Gh`, as a `U_<zone>` column does (repeatable).
    #[arg(long = "gain", value_name = "COLUMN")]
    gain: Vec<String>,
    /// Standard deviation (K) of the measured state's initial value in the likelihood (pySIP's convention: 0.1).
    #[arg(long, default_value_t = FitOptions::default().x0_sigma, value_parser = args::finite)]
    x0_sigma: f64,
    /// How inputs are held between samples: zoh (constant, the default) or foh (linear), for every input, or INPUT=zoh|foh for one, by input or column name, e.g. --hold Ta=foh (repeatable; the later wins).
    #[arg(long = "hold", value_name = "[INPUT=]zoh|foh", value_parser = parse_hold)]
    holds: Vec<(Option<String>, identify::discretize::Hold)>,
    /// Learn a profile of the heat no column measures (people, appliances) into each zone's air, with the RC parameters: none, daily (a constant and two daily harmonics) or weekly (and a weekend modulation). docs/guide/disturbances.md.
    #[arg(long, default_value = "none", value_parser = args::one_of::<identify::gains::Profile>)]
    gains: identify::gains::Profile,
    /// The building of an `fsid excite` record (default: the built-in house), whose gains schedule the fit report shows beside the learned profile.
    #[arg(long, value_name = "HOUSE.toml")]
    truth_building: Option<PathBuf>,
}

impl FitOptionsCli {
    /// `--select cv` with `--validate none` is a command-line conflict: clap's
    /// error and exit 2, before the data is read (identify's `Select::resolve`
    /// says the same to a caller of the library).
    fn check_select(&self) {
        if self.validate.as_deref() == Some("none") && self.select == Some(fit::Select::Cv) {
            Cli::command()
                .error(
                    clap::error::ErrorKind::ArgumentConflict,
                    "--select cv needs a validation window: with --validate none choose --select lr or bic",
                )
                .exit();
        }
    }
}

// Parsed once per run: the size of the fit's options does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand)]
enum FleetCli {
    /// Fit every building of a folder (one CSV or Parquet file each) or of a long-format Parquet file with a `building` column: one row per building and zone in a Parquet table; a building that fails gets its error in its row; a rerun skips the buildings already fitted.
    #[command(after_help = FLEET_EXAMPLES)]
    Fit(FleetFitCli),
    /// N different single-family houses (one zone, `house`) on the shipped climates, each excited as `fsid excite` does, with its building and true heat-loss coefficients beside its data.
    #[command(after_help = FLEET_EXCITE_EXAMPLES)]
    Excite(FleetExciteCli),
}

#[derive(Args)]
struct FleetFitCli {
    /// A folder of data files (one building each, named by its file) or one long-format Parquet file.
    input: PathBuf,
    #[command(flatten)]
    options: FitOptionsCli,
    /// The column naming the building in a long-format file.
    #[arg(long, default_value = "building", value_name = "COLUMN")]
    building_column: String,
    /// The table written (Parquet).
    #[arg(long, value_name = "FILE.parquet")]
    out: PathBuf,
}

const FLEET_EXAMPLES: &str = "Examples:
  fsid fleet fit houses/ --structure Ti,TiTe,TiTeTh --out models.parquet
  fsid fleet fit long.parquet --building-column house_id --out models.parquet";

/// How to read a data file.
#[derive(Args)]
struct ReadCli {
    /// Column separator of a CSV file, one ASCII character or `tab` (default: sniffed from the header among `,` `;` and tab).
    #[arg(long, value_name = "CHAR", value_parser = args::delimiter)]
    delimiter: Option<u8>,
    /// The time column, if it is not called `time`.
    #[arg(long, value_name = "COLUMN")]
    time: Option<String>,
    /// Rename a column: OLD=NEW (repeatable).
    #[arg(long = "rename", value_name = "OLD=NEW", value_parser = args::rename)]
    renames: Vec<(String, String)>,
    /// Multiply a column (its new name) by a factor: NAME=FACTOR, e.g. Isol=1000 for kW/m2 (repeatable).
    #[arg(long = "scale", value_name = "NAME=FACTOR", value_parser = args::name_number)]
    scales: Vec<(String, f64)>,
    /// The unit of a numeric time column: s, min or h (windows such as --train are then still given in seconds).
    #[arg(long, value_enum, default_value_t = TimeUnit::S, value_parser = args::one_of::<TimeUnit>)]
    time_unit: TimeUnit,
}

/// `--time-unit`: the unit of a numeric time column.
#[derive(Clone, Copy, clap::ValueEnum)]
enum TimeUnit {
    S,
    Min,
    H,
}

impl ReadCli {
    /// Seconds per unit of the time column.
    fn seconds_per_time_unit(&self) -> f64 {
        match self.time_unit {
            TimeUnit::S => 1.0,
            TimeUnit::Min => 60.0,
            TimeUnit::H => 3600.0,
        }
    }

    fn options(&self) -> ReadOptions {
        ReadOptions {
            delimiter: self.delimiter,
            time: self.time.clone(),
            renames: self.renames.clone(),
            scales: self.scales.clone(),
        }
    }
}

/// `--hold`: `zoh`, `foh`, or `INPUT=zoh|foh`.
fn parse_hold(s: &str) -> Result<(Option<String>, identify::discretize::Hold), String> {
    use identify::discretize::Hold;
    let (name, value) = match s.split_once('=') {
        Some((n, v)) if !n.trim().is_empty() => (Some(n.trim().to_string()), v.trim()),
        Some(_) => return Err(format!("`{s}`: expected INPUT=zoh|foh")),
        None => (None, s.trim()),
    };
    let hold = Hold::parse(value).ok_or_else(|| {
        format!(
            "`{value}`: not a hold (valid: {}), as `--hold foh` or `--hold Ta=foh`",
            Hold::NAMES.join(", ")
        )
    })?;
    Ok((name, hold))
}

fn main() -> ExitCode {
    args::install_panic_hook();
    outputs::install_signal_handler();
    let matches = negative_numbers(Cli::command()).get_matches();
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    let level = if cli.verbose {
        tracing::Level::DEBUG
    } else {
        tracing::Level::WARN
    };
    tracing_subscriber::fmt()
        .with_max_level(level)
        .with_writer(std::io::stderr)
        .with_target(false)
        .init();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.is::<args::Usage>() => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("error: {}", outputs::as_user_named(&format!("{e:#}")));
            ExitCode::from(1)
        }
    }
}

/// `--observe-every`'s help, its default from [`MpcSettings`]'s.
fn observe_every_help() -> String {
    format!(
        "The observer assimilates a reading every S seconds (the step: once per step, the paper's) [default: {} s, the sensors' minute, or the step if shorter]",
        MpcSettings::default().observe_every
    )
}

/// Every option of every command takes a negative number as its value
/// (`--starts -1`), so that the option's own check answers, naming it,
/// rather than clap's "unexpected argument '-1'".
fn negative_numbers(cmd: clap::Command) -> clap::Command {
    // Only the options that take a value (the global flags are propagated
    // to the subcommands later, and have none).
    let cmd = cmd.mut_args(|a| {
        if a.get_action().takes_values() && !a.is_global_set() {
            a.allow_negative_numbers(true)
        } else {
            a
        }
    });
    let names: Vec<String> = cmd
        .get_subcommands()
        .map(|s| s.get_name().to_string())
        .collect();
    names
        .iter()
        .fold(cmd, |c, n| c.mut_subcommand(n, negative_numbers))
}

fn run(cli: Cli) -> Result<()> {
    check_values(&cli.command)?;
    check_outputs(&cli.command)?;
    match cli.command {
        Command::Fit(f) => {
            f.options.check_select();
            fit(f, cli.quiet)
        }
        Command::Fleet(FleetCli::Fit(f)) => {
            f.options.check_select();
            fleet_fit(f, cli.quiet)
        }
        Command::Excite(mut x) => {
            x.quiet = cli.quiet;
            excite::run(x)
        }
        Command::Fleet(FleetCli::Excite(f)) => fleet_excite::run(fleet_excite::FleetArgs {
            fleet: fsid_app::fleet_excite::FleetExcite {
                count: f.count as usize,
                seed: f.seed,
                start_day: f.start,
                days: f.days,
                step: f.step,
                noise: f.noise,
            },
            out: f.out,
            quiet: cli.quiet,
        }),
        Command::Emulator(EmulatorCli::Info { building }) => excite::info(&building),
        Command::Fmu(FmuCli::Info { fmu: f }) => fmu::info(&f),
        Command::Fmu(FmuCli::Simulate {
            fmu: f,
            start,
            stop,
            step,
            inputs,
            inputs_interpolation,
            allow_missing_inputs,
            set,
            in_process,
            interface,
            out,
        }) => fmu::simulate(fmu::SimulateArgs {
            fmu: f,
            start,
            stop,
            step,
            inputs,
            interpolation: inputs_interpolation.into(),
            allow_missing_inputs,
            set,
            interface: interface.map(Into::into),
            isolation: plant::isolation(in_process)?,
            out,
            quiet: cli.quiet,
        }),
        Command::Fmu(FmuCli::ExportEmulator {
            building,
            weather,
            output,
        }) => fmu::export_emulator(&building, &weather, &output),
        Command::Validate(v) => validate::run(validate::ValidateArgs {
            read: v.read.options(),
            time_unit: v.read.seconds_per_time_unit(),
            model: v.model,
            data: v.data,
            from: v.from,
            to: v.to,
            in_sample: v.in_sample,
            out: v.out,
            report_week: v.report_week,
            quiet: cli.quiet,
        })
        .map(|_| ()),
        Command::Serve(x) => serve::run(serve::ServeArgs {
            bind: x.bind,
            testcases: x.testcases,
            max_tests: x.max_tests,
            idle_timeout: x.idle_timeout,
        }),
        Command::FmuWorker => fmi::worker::serve_stdio().map_err(|e| anyhow!("fmu-worker: {e}")),
        Command::EnergyPlus(EnergyPlusCli::Comfort {
            model,
            plant_map,
            weather,
            start,
            days,
            out,
        }) => energyplus::comfort(energyplus::ComfortArgs {
            model,
            plant_map,
            weather,
            start,
            days,
            out,
        }),
        Command::EnergyPlusWorker => {
            fsid_energyplus::worker::serve_stdio().map_err(|e| anyhow!("energyplus-worker: {e}"))
        }
        Command::Demo(d) => demo::run(demo::DemoArgs {
            quick: d.quick,
            out: d.out,
            quiet: cli.quiet,
        }),
        Command::DeployMpc(d) if d.comfort_probability.len() > 1 => {
            let (quiet, out) = (cli.quiet, d.out.clone());
            let mut probabilities = d.comfort_probability.clone();
            probabilities.sort_by(f64::total_cmp);
            let swept = sweep_staged(deploy_args(d, quiet)?, &probabilities)?;
            if !quiet {
                print!("{}", sweep::summary(&swept));
                println!("wrote {} ({:.1} s)", out.display(), swept.seconds);
            }
            Ok(())
        }
        Command::DeployMpc(d) => {
            let quiet = cli.quiet;
            let out = d.out.clone();
            let deployed = deploy_staged(deploy_args(d, quiet)?)?;
            if !quiet {
                print!("{}", deploy::summary(&deployed));
                println!("wrote {} ({:.1} s)", out.display(), deployed.seconds);
            }
            Ok(())
        }
    }
}

/// Values that each parsed but do not fit together: exit 2.
fn check_values(command: &Command) -> Result<()> {
    match command {
        Command::Excite(x) => {
            args::check_steps(x.days, x.step)?;
            x.settings().validate().map_err(|e| args::setting(&e))?;
        }
        Command::DeployMpc(d) => {
            args::check_steps(d.days, d.step)?;
            args::check_distinct("--comfort-probability", &d.comfort_probability)?;
        }
        Command::Fleet(FleetCli::Excite(f)) => args::check_steps(f.days, f.step)?,
        _ => {}
    }
    Ok(())
}

/// Refuse, before any work, an output that would destroy an input or is not
/// a place for the file or folder the command writes.
fn check_outputs(command: &Command) -> Result<()> {
    use outputs::{check_file_output, check_not_input};
    fn given(p: &Option<PathBuf>) -> Vec<PathBuf> {
        p.clone().into_iter().collect()
    }
    fn refs(v: &[PathBuf]) -> Vec<&std::path::Path> {
        v.iter().map(PathBuf::as_path).collect()
    }
    fn price_file(p: &Option<deploy::PriceSpec>) -> Vec<PathBuf> {
        match p {
            Some(deploy::PriceSpec::File(path)) => vec![path.clone()],
            _ => Vec::new(),
        }
    }
    match command {
        Command::Fit(f) => check_file_output(&f.output, &[&f.data]),
        Command::Fleet(FleetCli::Fit(f)) => check_file_output(&f.out, &[&f.input]),
        Command::Excite(x) => {
            let inputs = [given(&x.building), given(&x.weather), given(&x.plant_map)].concat();
            check_file_output(&x.output, &refs(&inputs))
        }
        Command::Fmu(FmuCli::Simulate {
            fmu, inputs, out, ..
        }) => {
            let inputs = [vec![fmu.clone()], given(inputs)].concat();
            check_file_output(out, &refs(&inputs))
        }
        Command::Fmu(FmuCli::ExportEmulator {
            building,
            weather,
            output,
        }) => {
            let inputs = [given(building), given(weather)].concat();
            check_file_output(output, &refs(&inputs))
        }
        Command::Validate(v) => match &v.out {
            Some(out) => check_not_input(out, &[&v.model, &v.data]),
            None => Ok(()),
        },
        Command::DeployMpc(d) => {
            let inputs = [
                vec![d.model.clone()],
                given(&d.building),
                given(&d.weather),
                given(&d.comfort),
                price_file(&d.price),
                given(&d.plant_map),
            ]
            .concat();
            check_not_input(&d.out, &refs(&inputs))
        }
        _ => Ok(()),
    }
}

/// deploy-mpc into a temporary sibling of `--out`, renamed into place at the
/// end; a run that stopped early and wrote what it had is put in place too
/// (its error says so), one that wrote nothing leaves `--out` as it was.
fn deploy_staged(mut args: deploy::DeployArgs) -> Result<deploy::Deployed> {
    let staged = outputs::OutDir::begin(&args.out)?;
    args.out = staged.path().to_path_buf();
    let result = deploy::run(args);
    if result.is_ok() || staged.path().join("kpis.json").is_file() {
        staged.finish()?;
    }
    result
}

/// The probability sweep staged as a single run is; put in place when it
/// finished or a run that stopped early wrote what it had.
fn sweep_staged(mut args: deploy::DeployArgs, probabilities: &[f64]) -> Result<sweep::Swept> {
    let staged = outputs::OutDir::begin(&args.out)?;
    args.out = staged.path().to_path_buf();
    let result = sweep::run(args, probabilities);
    let wrote = probabilities.iter().any(|p| {
        staged
            .path()
            .join(sweep::folder(*p))
            .join("kpis.json")
            .is_file()
    });
    if result.is_ok() || wrote {
        staged.finish()?;
    }
    result
}

/// `fsid fit`'s command line as the fit takes it.
fn fit(f: FitCli, quiet: bool) -> Result<()> {
    fit::run(fit_args(f.data, f.options, f.output, quiet))
}

/// `fsid fleet fit`'s command line: the fit's, for every building.
fn fleet_fit(f: FleetFitCli, quiet: bool) -> Result<()> {
    fleet::run(fleet::FleetArgs {
        input: f.input,
        building_column: f.building_column,
        out: f.out.clone(),
        fit: fit_args(PathBuf::new(), f.options, f.out, quiet),
    })
}

fn fit_args(data: PathBuf, f: FitOptionsCli, output: PathBuf, quiet: bool) -> fit::FitArgs {
    fit::FitArgs {
        read: f.read.options(),
        time_unit: f.read.seconds_per_time_unit(),
        data,
        zones: f.zones,
        structures: f.structures,
        structure_files: f.structure_files,
        envelope_aperture: f.envelope_aperture,
        coupled: f.coupled,
        settings: Settings::default().starts(f.starts).seed(f.seed),
        train: f.train,
        validate: f.validate,
        select: f.select,
        alpha: f.alpha,
        gain_columns: f.gain,
        x0_sigma: f.x0_sigma,
        holds: f.holds,
        gains: f.gains,
        truth_building: f.truth_building,
        output,
        quiet,
    }
}

/// What `deploy-mpc`'s command line asks for, checked.
fn deploy_args(d: DeployCli, quiet: bool) -> Result<deploy::DeployArgs> {
    // Comfort and price are read from their files when the run starts.
    let mpc = mpc::settings::MpcSettings {
        step: d.step,
        horizon: d.horizon,
        checkpoints: d.checkpoints,
        u_max: d.u_max,
        weight: d.weight,
        formulation: d.formulation,
        margin: d.margin,
        comfort_probability: d.comfort_probability[0],
        observe_every: d
            .observe_every
            .unwrap_or_else(|| MpcSettings::default().observe_every.min(d.step)),
        observer_noise: d.observer_noise,
        p0: d.p0,
        disturbance: d.disturbance,
        disturbance_noise: d.disturbance_noise,
        ..Default::default()
    };
    Ok(deploy::DeployArgs {
        model: d.model,
        plant: d.plant,
        plant_map: d.plant_map,
        building: d.building,
        weather: d.weather,
        weather_hold: d.weather_hold,
        mpc_output: d.mpc_output,
        start: d.start,
        days: d.days,
        comfort: d.comfort,
        price: d.price.unwrap_or(deploy::PriceSpec::Unit),
        forecast: d.forecast,
        gains: d.gains,
        baseline: d.baseline,
        mpc,
        noise: d.noise,
        seed: d.seed,
        energyplus_runs: plant::runs_beside(&d.out),
        out: d.out,
        report_week: d.report_week,
        quiet,
    })
}

/// `deploy-mpc MODEL --out OUT` with the command line's defaults otherwise, for the demo.
fn deploy_defaults(model: &std::path::Path, out: &std::path::Path) -> Result<deploy::DeployArgs> {
    let cli = DeployCli::try_parse_from([
        std::ffi::OsStr::new("deploy-mpc"),
        model.as_os_str(),
        std::ffi::OsStr::new("--out"),
        out.as_os_str(),
    ])?;
    deploy_args(cli, false)
}
