//! `fsid`: from building measurements to a controller model. A thin binary
//! over the `identify` and `mpc` crates: argument parsing, files, reports.
//!
//! Exit codes: 0 success; 1 the work failed (bad input file, unusable data:
//! the message names file, column and row); 2 the command line was wrong.

mod excite;
mod fit;
mod modelfile;
mod plots;
mod progress;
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
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Make identification data: the emulator under the hysteresis controller, with noisy sensors.
    #[command(after_help = EXCITE_EXAMPLES)]
    Excite(ExciteCli),
    /// The emulator's building: `fsid emulator info`.
    #[command(subcommand)]
    Emulator(EmulatorCli),
    /// Fit grey-box RC models of every zone by maximum likelihood.
    #[command(after_help = FIT_EXAMPLES)]
    Fit(FitCli),
    /// How good is a model: the RMSEs of the paper's figure 4, residual diagnostics, plots.
    #[command(after_help = VALIDATE_EXAMPLES)]
    Validate(ValidateCli),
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
        let pair = |s: &String, flag: &str| {
            s.split_once('=')
                .map(|(a, b)| (a.trim().to_string(), b.trim().to_string()))
                .ok_or_else(|| anyhow!("--{flag} `{s}`: expected NAME=VALUE"))
        };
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
                .map(|r| pair(r, "rename"))
                .collect::<Result<_>>()?,
            scales: self
                .scales
                .iter()
                .map(|s| {
                    let (name, f) = pair(s, "scale")?;
                    let factor = f
                        .parse::<f64>()
                        .map_err(|_| anyhow!("--scale `{s}`: `{f}` is not a number"))?;
                    Ok((name, factor))
                })
                .collect::<Result<_>>()?,
        })
    }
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
            weather: x.weather,
            sensor: x.sensor,
            band: parse_band(&x.band)?,
            power: x.power,
            output: x.output,
            quiet: cli.quiet,
        }),
        Command::Emulator(EmulatorCli::Info { building }) => excite::info(&building),
        Command::Validate(v) => validate::run(validate::ValidateArgs {
            read: v.read.options()?,
            model: v.model,
            data: v.data,
            from: v.from,
            to: v.to,
            out: v.out,
            quiet: cli.quiet,
        }),
    }
}
