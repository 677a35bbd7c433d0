//! `fsid`: from building measurements to a controller model. A thin binary
//! over the `identify` and `mpc` crates: argument parsing, files, reports.
//!
//! Exit codes: 0 success; 1 the work failed (bad input file, unusable data:
//! the message names file, column and row); 2 the command line was wrong.

mod demo;
mod deploy;
mod excite;
mod fit;
mod fmu;
mod modelfile;
mod plant;
mod plots;
mod progress;
mod report;
mod serve;
mod table;
mod validate;

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{anyhow, Result};
use clap::{Args, Parser, Subcommand};
use identify::Settings;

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
    Excite(ExciteCli),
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
    /// Serve fsid's plants as BOPTEST test cases behind BOPTEST's REST API.
    #[command(after_help = SERVE_EXAMPLES)]
    Serve(ServeCli),
    /// fsid's own worker process for an FMU (see fmi::worker); not for users.
    #[command(name = "fmu-worker", hide = true)]
    FmuWorker,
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
Price file: CSV with columns time (s) and price (per kWh), a staircase.

Examples:
  fsid deploy-mpc model.json --baseline
  fsid deploy-mpc model.json --start 01-08 --days 14 --out jan/
  fsid deploy-mpc model.json --comfort office.toml --price tariff.csv --horizon 48";

const SERVE_EXAMPLES: &str = "\
The built-in test case `fsid_house` is the nine-zone house on the Uccle TMY:
inputs oveHeaZon_<zone>_u (W) with oveHeaZon_<zone>_activate (0: the baseline
thermostat), measurements reaTZon_<zone>_y (K), reaQHea_<zone>_y (W). Any
*.toml in --testcases adds a test case (see boptest/testcases/house.toml).

Examples:
  fsid serve
  fsid serve --bind 127.0.0.1:0 --testcases cases/ --max-tests 16";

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
/// these same attributes, so the defaults have one source.
#[derive(Parser)]
#[command(name = "deploy-mpc")]
struct DeployCli {
    /// The model file from `fsid fit` (its aggregate is the controller model).
    model: PathBuf,
    /// The plant: `emulator` (the built-in house, or --building), `fmu:PATH.fmu` (FMI 2.0, with --plant-map) or `dymola` (with --plant-map and its [dymola] table).
    #[arg(long, default_value = "emulator")]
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
    /// First day: MM-DD of the weather year, or the day of the year (1 = 1 January).
    #[arg(long, default_value = "12-01")]
    start: String,
    /// Days to run (default: to 31 March).
    #[arg(long, default_value_t = 121.0)]
    days: f64,
    /// Control step, s.
    #[arg(long, default_value_t = 3600.0)]
    step: f64,
    /// Steps in the horizon.
    #[arg(long, default_value_t = 24)]
    horizon: usize,
    /// Comfort checkpoints per step: the bounds hold every step/N inside it, not only at its end (1: the paper's).
    #[arg(long, default_value_t = 1)]
    checkpoints: usize,
    /// Comfort schedule (TOML; default: 21-24 degC weekdays 7-22 h, 20-25 weekends 9-23 h, 17-26 at night).
    #[arg(long, value_name = "FILE")]
    comfort: Option<PathBuf>,
    /// Price of heat (CSV: time, price per kWh; default: 1).
    #[arg(long, value_name = "FILE")]
    price: Option<PathBuf>,
    /// Weather forecast: `perfect` (the plant's weather file) or `csv:FILE` (time, Ta, Isol).
    #[arg(long, default_value = "perfect")]
    forecast: String,
    /// Also run the thermostat baseline (every zone at the comfort lower bound) and compare.
    #[arg(long)]
    baseline: bool,
    /// How the LP is written: condensed (states eliminated) or sparse.
    #[arg(long, default_value = "condensed")]
    formulation: String,
    /// Weight of a kelvin hour of discomfort, in price units.
    #[arg(long, default_value_t = mpc::optimizer::LpSettings::default().weight)]
    weight: f64,
    /// Heat per zone at most, W.
    #[arg(long, default_value_t = 2000.0)]
    u_max: f64,
    /// Initial variance of every observer state, K^2.
    #[arg(long, default_value_t = 4.0)]
    p0: f64,
    /// Process noise added to every observer state, K per step (standard deviation).
    #[arg(long, default_value_t = 0.1)]
    observer_noise: f64,
    /// How far inside the comfort bounds the MPC aims, K.
    #[arg(long, default_value_t = 0.2)]
    margin: f64,
    /// Measurement noise on every zone temperature, degC.
    #[arg(long, default_value_t = 0.3)]
    noise: f64,
    /// Seed of the measurement noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output folder.
    #[arg(long, default_value = "mpc")]
    out: PathBuf,
}

/// `MM-DD` or a day of the year, as seconds after 1 January 00:00.
fn parse_start(s: &str) -> Result<f64> {
    const DAYS: [u32; 12] = [31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];
    let bad =
        || anyhow!("--start `{s}`: expected MM-DD (such as 12-01) or a day of the year (1 to 365)");
    let day = match s.split_once('-') {
        Some((m, d)) => {
            let (m, d): (usize, u32) =
                (m.parse().map_err(|_| bad())?, d.parse().map_err(|_| bad())?);
            if !(1..=12).contains(&m) || d == 0 || d > DAYS[m - 1] {
                return Err(bad());
            }
            DAYS[..m - 1].iter().sum::<u32>() as f64 + d as f64
        }
        None => s
            .parse::<f64>()
            .ok()
            .filter(|d| (1.0..366.0).contains(d))
            .ok_or_else(bad)?,
    };
    Ok((day - 1.0) * 86_400.0)
}

fn parse_formulation(s: &str) -> Result<mpc::optimizer::Formulation> {
    match s {
        "condensed" => Ok(mpc::optimizer::Formulation::Condensed),
        "sparse" => Ok(mpc::optimizer::Formulation::Sparse),
        _ => Err(anyhow!("--formulation `{s}`: expected condensed or sparse")),
    }
}

const FIT_EXAMPLES: &str = "\
Columns: `time` (seconds, or ISO 8601 timestamps), `Ta` (degC), `Isol` (global
horizontal irradiance, W/m2), and per zone `T_<zone>` (degC) with `Q_<zone>` (W)
or `Thm_<zone>` (heating medium temperature, degC). Renames apply first, then scales.

Examples:
  fsid fit data.csv
  fsid fit data.csv --zone living --structure Ti,TiTe,TiTeTh --starts 12 -o living.json
  fsid fit data.csv --train 2021-01-01..2021-01-15 --validate 2021-01-15..2021-02-01
  # the Dutch house of Leprince et al. (';'-separated, solar in kW/m2):
  fsid fit blg_1.csv --delimiter ';' --time t --rename yTi=T_house \\
      --rename Thm=Thm_house --rename Ps=Isol --scale Isol=1000";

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

#[derive(Args)]
struct ExciteCli {
    /// Day of the year of the first sample (1 = 1 January).
    #[arg(long, default_value_t = 1.0)]
    start: f64,
    /// Days of data.
    #[arg(long, default_value_t = 31.0)]
    days: f64,
    /// Seconds between samples.
    #[arg(long, default_value_t = 3600.0)]
    step: f64,
    /// Seed of the measurement noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Standard deviation of the measurement noise, degC.
    #[arg(long, default_value_t = 0.3)]
    noise: f64,
    /// Building file (TOML; default: the built-in nine-zone house).
    #[arg(long, value_name = "FILE")]
    building: Option<PathBuf>,
    /// The plant: `emulator`, `fmu:PATH.fmu` or `dymola`, the last two with --plant-map (the heat split by its zone_areas, else equally).
    #[arg(long, default_value = "emulator")]
    plant: String,
    /// For an FMU plant: which FMU variable is each T_<zone> and Q_<zone> (TOML, as for deploy-mpc).
    #[arg(long, value_name = "MAP.toml")]
    plant_map: Option<PathBuf>,
    /// Weather file: .mos, .TMY, .epw, TMY3 .csv or plain .csv (default: the built-in Uccle TMY).
    #[arg(long, value_name = "FILE")]
    weather: Option<PathBuf>,
    /// The zone whose temperature the thermostat reads.
    #[arg(long, default_value = "living")]
    sensor: String,
    /// The thermostat's band LOW..HIGH, degC: on below LOW, off above HIGH.
    #[arg(long, default_value = "21..23", value_name = "LOW..HIGH")]
    band: String,
    /// The thermostat's total heating power when on, W (split by floor area).
    #[arg(long, default_value_t = 3000.0)]
    power: f64,
    #[arg(short, long, default_value = "data.csv")]
    output: PathBuf,
}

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

#[derive(Subcommand)]
enum FmuCli {
    /// FMI version, interfaces, variables (causality, type, unit, start), default experiment.
    Info { fmu: PathBuf },
    /// Simulate from --start to --stop every --step, writing every Real output at every step (CSV).
    Simulate {
        fmu: PathBuf,
        #[arg(long)]
        start: Option<f64>,
        #[arg(long)]
        stop: Option<f64>,
        #[arg(long)]
        step: Option<f64>,
        /// Inputs: CSV with `time` and a column per FMU input, each value held until the next row.
        #[arg(long, value_name = "CSV")]
        inputs: Option<PathBuf>,
        /// Set a Real parameter or start value before initialization: NAME=VALUE (repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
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
    #[arg(long, value_name = "T")]
    from: Option<String>,
    /// End of the validation window.
    #[arg(long, value_name = "T")]
    to: Option<String>,
    /// Write validate.json and SVG plots into this folder.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

#[derive(Args)]
struct FitCli {
    /// The data file: CSV or Parquet.
    data: PathBuf,
    #[command(flatten)]
    read: ReadCli,
    /// Fit only this zone (repeatable; default: every `T_<zone>` column).
    #[arg(long = "zone", value_name = "NAME")]
    zones: Vec<String>,
    /// Structures to try, comma separated (default: all of Ti, TiTe, TiTh, TiTm, TiTeTh, TiTmTe).
    #[arg(long = "structure", value_delimiter = ',', value_name = "A,B,..")]
    structures: Vec<String>,
    /// Add a second solar aperture `Ae` onto the envelope node, where the structure has one.
    #[arg(long)]
    envelope_aperture: bool,
    /// The coupled variant: every zone's air also coupled to the other zones' measured temperatures.
    #[arg(long)]
    coupled: bool,
    /// Initial guesses per structure (Latin hypercube).
    #[arg(long, default_value_t = Settings::default().starts)]
    starts: usize,
    /// Seed of the initial guesses.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Training window FROM..TO (seconds of the time column, or timestamps; either end may be open). Default: the first half.
    #[arg(long, value_name = "FROM..TO")]
    train: Option<String>,
    /// Validation window FROM..TO, which must not overlap training. Default: the second half (or the rest beside --train).
    #[arg(long, value_name = "FROM..TO")]
    validate: Option<String>,
    /// Where to write the model.
    #[arg(short, long, default_value = "model.json")]
    output: PathBuf,
}

/// How to read a data file.
#[derive(Args)]
struct ReadCli {
    /// Column separator of a CSV file (default `,`).
    #[arg(long, value_name = "CHAR")]
    delimiter: Option<char>,
    /// The time column, if it is not called `time`.
    #[arg(long, value_name = "COLUMN")]
    time: Option<String>,
    /// Rename a column: OLD=NEW (repeatable).
    #[arg(long = "rename", value_name = "OLD=NEW")]
    renames: Vec<String>,
    /// Multiply a column (its new name) by a factor: NAME=FACTOR, e.g. Isol=1000 for kW/m2 (repeatable).
    #[arg(long = "scale", value_name = "NAME=FACTOR")]
    scales: Vec<String>,
}

impl ReadCli {
    fn options(&self) -> Result<ReadOptions> {
        let delimiter = match self.delimiter {
            None => None,
            Some(c) if c.is_ascii() => Some(c as u8),
            Some(c) => return Err(anyhow!("--delimiter `{c}`: expected one ASCII character")),
        };
        Ok(ReadOptions {
            delimiter,
            time: self.time.clone(),
            renames: self
                .renames
                .iter()
                .map(|r| name_value(r, "rename"))
                .collect::<Result<_>>()?,
            scales: self
                .scales
                .iter()
                .map(|s| name_number(s, "scale"))
                .collect::<Result<_>>()?,
        })
    }
}

/// `NAME=VALUE` of a repeatable `--flag`.
fn name_value(s: &str, flag: &str) -> Result<(String, String)> {
    s.split_once('=')
        .map(|(a, b)| (a.trim().to_string(), b.trim().to_string()))
        .ok_or_else(|| anyhow!("--{flag} `{s}`: expected NAME=VALUE"))
}

/// `NAME=NUMBER` of a repeatable `--flag`.
fn name_number(s: &str, flag: &str) -> Result<(String, f64)> {
    let (name, v) = name_value(s, flag)?;
    let number = v
        .parse::<f64>()
        .map_err(|_| anyhow!("--{flag} `{s}`: `{v}` is not a number"))?;
    Ok((name, number))
}

/// `LOW..HIGH` in degC.
fn parse_band(s: &str) -> Result<(f64, f64)> {
    let bad = || anyhow!("--band `{s}`: expected LOW..HIGH in degC, such as 21..23");
    let (lo, hi) = s.split_once("..").ok_or_else(bad)?;
    let (lo, hi) = (
        lo.trim().parse::<f64>().map_err(|_| bad())?,
        hi.trim().parse::<f64>().map_err(|_| bad())?,
    );
    if lo >= hi {
        return Err(bad());
    }
    Ok((lo, hi))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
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
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Fit(f) => fit::run(fit::FitArgs {
            read: f.read.options()?,
            data: f.data,
            zones: f.zones,
            structures: f.structures,
            envelope_aperture: f.envelope_aperture,
            coupled: f.coupled,
            settings: Settings::default().starts(f.starts).seed(f.seed),
            train: f.train,
            validate: f.validate,
            output: f.output,
            quiet: cli.quiet,
        }),
        Command::Excite(x) => excite::run(excite::ExciteArgs {
            start_day: x.start,
            days: x.days,
            step: x.step,
            seed: x.seed,
            noise: x.noise,
            building: x.building,
            plant: x.plant,
            plant_map: x.plant_map,
            weather: x.weather,
            sensor: x.sensor,
            band: parse_band(&x.band)?,
            power: x.power,
            output: x.output,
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
            set,
            in_process,
            interface,
            out,
        }) => {
            let set = set
                .iter()
                .map(|s| name_number(s, "set"))
                .collect::<Result<_>>()?;
            fmu::simulate(fmu::SimulateArgs {
                fmu: f,
                start,
                stop,
                step,
                inputs,
                set,
                interface: interface.map(Into::into),
                isolation: plant::isolation(in_process)?,
                out,
                quiet: cli.quiet,
            })
        }
        Command::Fmu(FmuCli::ExportEmulator {
            building,
            weather,
            output,
        }) => fmu::export_emulator(&building, &weather, &output),
        Command::Validate(v) => validate::run(validate::ValidateArgs {
            read: v.read.options()?,
            model: v.model,
            data: v.data,
            from: v.from,
            to: v.to,
            out: v.out,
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
        Command::Demo(d) => demo::run(demo::DemoArgs {
            quick: d.quick,
            out: d.out,
            quiet: cli.quiet,
        }),
        Command::DeployMpc(d) => {
            let quiet = cli.quiet;
            let out = d.out.clone();
            let deployed = deploy::run(deploy_args(d, quiet)?)?;
            if !quiet {
                print!("{}", deploy::summary(&deployed));
                println!("wrote {} ({:.1} s)", out.display(), deployed.seconds);
            }
            Ok(())
        }
    }
}

/// What `deploy-mpc`'s command line asks for, checked.
fn deploy_args(d: DeployCli, quiet: bool) -> Result<deploy::DeployArgs> {
    Ok(deploy::DeployArgs {
        model: d.model,
        plant: d.plant,
        plant_map: d.plant_map,
        building: d.building,
        weather: d.weather,
        start: parse_start(&d.start)?,
        days: d.days,
        step: d.step,
        horizon: d.horizon,
        checkpoints: d.checkpoints,
        comfort: d.comfort,
        price: d.price,
        forecast: d.forecast,
        baseline: d.baseline,
        formulation: parse_formulation(&d.formulation)?,
        weight: d.weight,
        u_max: d.u_max,
        p0: d.p0,
        observer_noise: d.observer_noise,
        margin: d.margin,
        noise: d.noise,
        seed: d.seed,
        out: d.out,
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
