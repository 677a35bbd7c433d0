//! `fsid fit`: every zone of a data file, every structure asked for, by
//! maximum likelihood on the training window; each attempt scored on the
//! validation window by the RMSE of a pure simulation (the paper's
//! criterion), the best chosen per zone, and the chosen zone models
//! aggregated into one controller model. A table on screen, `model.json` on disk.

use std::io::Read;
use std::path::PathBuf;

use anyhow::{anyhow, bail, Context, Result};
use identify::building::{self, FitOptions, FitProgress, Windows};
use identify::discretize::Hold;
use identify::estimate::Flag;
use identify::Settings;
use indicatif::ProgressBar;
use sha2::{Digest, Sha256};

use crate::modelfile::{self, Aggregate, Attempt, DataSource};
use crate::table::{ReadOptions, Table};

pub use identify::building::Select;

/// What `fsid fit` was asked to do.
pub struct FitArgs {
    pub data: PathBuf,
    pub read: ReadOptions,
    /// Seconds per unit of a numeric time column (`--time-unit`).
    pub time_unit: f64,
    pub zones: Vec<String>,
    pub structures: Vec<String>,
    /// User RC networks (`--structure-file`), fitted besides the `--structure`s named.
    pub structure_files: Vec<PathBuf>,
    pub envelope_aperture: bool,
    /// Couple every zone's air to the other zones' measured temperatures.
    pub coupled: bool,
    pub settings: Settings,
    pub train: Option<String>,
    /// A window, or `none`: fit on the whole record (or `--train` alone).
    pub validate: Option<String>,
    /// How the structure is chosen; `None`: `cv` with a validation window, else `lr`.
    pub select: Option<Select>,
    /// Level of the likelihood-ratio tests of `--select lr`.
    pub alpha: f64,
    /// Heating columns (`Q_<zone>`, `Thm_<zone>`) of unknown gain (`--gain`).
    pub gain_columns: Vec<String>,
    /// Standard deviation of the measured state's initial value, K (the lnL convention).
    pub x0_sigma: f64,
    /// `--hold`: for every input (`None`) or one (by input or column name); the later wins.
    pub holds: Vec<(Option<String>, Hold)>,
    /// `--gains`: the profile of unmeasured heat learned with the RC parameters.
    pub gains: identify::gains::Profile,
    /// `--truth-building`: the emulated building whose schedule the report shows beside the profile.
    pub truth_building: Option<PathBuf>,
    pub output: PathBuf,
    pub quiet: bool,
}

pub fn run(args: FitArgs) -> Result<()> {
    let mut options = options(&args).networks(user_networks(&args.structure_files)?);
    options.validate().map_err(|e| crate::args::setting(&e))?;
    let mut table = Table::read(&args.data, &args.read)?;
    options.gains_calendar = identify::gains::Calendar::of(table.timestamps);
    in_seconds(&mut table, args.time_unit)?;
    let ts = table.sampling_time()?;
    warn_short_step(&table, ts);
    let file = table.path.display().to_string();
    let whole = args.validate.as_deref() == Some("none");
    Select::resolve(args.select, whole).map_err(|e| anyhow!(e.line(&file)))?;
    let windows = windows_of(&table, &args)?;
    let bar = Bar {
        bar: crate::progress::bar(0, "fitting", args.quiet),
        file: file.clone(),
    };
    let fitted = building::fit_building(&table, ts, &windows, &options, &bar)
        .map_err(|e| anyhow!(e.line_named(&file, &crate::args::flag)))?;
    bar.bar.finish_and_clear();
    let mut model = fitted.model;
    model.fsid_version = env!("CARGO_PKG_VERSION").to_string();
    model.data = source(&table)?;
    if !args.quiet {
        let truth = crate::gains_report::truth(&table, args.truth_building.as_deref())?;
        for (zone, z) in &model.zones {
            print_table(zone, windows.train.len(), ts, z, whole);
            crate::gains_report::print(zone, z, model.gains.as_ref(), truth.as_ref());
        }
        if let Some(aggregate) = &model.aggregate {
            print_aggregate(aggregate);
        }
    }
    modelfile::write_atomic(&args.output, &model)?;
    if !args.quiet {
        println!("wrote {}", args.output.display());
    }
    Ok(())
}

/// The rows fitted and scored, as `--train` and `--validate` say: each
/// window given turned into rows here, the rules (the default halves, the
/// rest beside one window, the validation window's length) the
/// application layer's.
pub fn windows_of(table: &Table, args: &FitArgs) -> Result<Windows> {
    // The data's own faults (a value that is no number) before the windows'
    // (too few rows for them): the first tells what to mend in the file. Each
    // column is parsed once, so the fit reads these numbers again for free.
    for name in table.names().filter(|n| is_signal(n)) {
        table.column(name)?;
    }
    let file = table.path.display().to_string();
    let whole = args.validate.as_deref() == Some("none");
    let train = args
        .train
        .as_deref()
        .map(|t| table.window(t, "--train"))
        .transpose()?;
    let validate = match args.validate.as_deref() {
        Some(v) if !whole => Some(table.window(v, "--validate")?),
        _ => None,
    };
    if let (Some(t), Some(v)) = (&train, &validate) {
        table.check_apart(v, t, "the training window")?;
    }
    let request = fsid_app::windows::WindowRequest {
        rows: table.len(),
        train,
        validate,
        whole,
        train_label: "--train".into(),
        validate_label: match &args.validate {
            Some(v) => format!("--validate {v}"),
            None => "--validate".into(),
        },
    };
    let windows = fsid_app::windows::resolve(&request).map_err(|e| anyhow!(e.line(&file, "")))?;
    if let Some(v) = &windows.validate {
        table.check_apart(v, &windows.train, "the training window")?;
    }
    Ok(windows)
}

/// The library's options from the command line's.
pub fn options(args: &FitArgs) -> FitOptions {
    FitOptions {
        zones: args.zones.clone(),
        structures: args.structures.clone(),
        networks: Vec::new(),
        envelope_aperture: args.envelope_aperture,
        coupled: args.coupled,
        settings: args.settings.clone(),
        select: args.select,
        alpha: args.alpha,
        gain_columns: args.gain_columns.clone(),
        x0_sigma: args.x0_sigma,
        holds: args.holds.clone(),
        parallel: true,
        gains: args.gains,
        gains_calendar: identify::gains::Calendar::default(),
    }
}

/// The networks of `--structure-file`s, read and checked: one line naming
/// the file and the node or key.
pub fn user_networks(
    files: &[PathBuf],
) -> Result<Vec<identify::structures::file::NetworkStructure>> {
    files
        .iter()
        .map(|f| {
            let text = std::fs::read_to_string(f)
                .with_context(|| format!("{}: cannot read the network file", f.display()))?;
            identify::structures::file::parse(&text).map_err(|e| anyhow!("{}: {e}", f.display()))
        })
        .collect()
}

/// The fit's progress on the command line's bar.
struct Bar {
    bar: ProgressBar,
    /// Named before each warning.
    file: String,
}

impl FitProgress for Bar {
    fn warning(&self, line: &str) {
        self.bar
            .suspend(|| eprintln!("warning: {}: {line}", self.file));
    }
    fn planned(&self, fits: usize) {
        self.bar.set_length(fits as u64);
    }
    fn zone(&self, zone: &str) {
        self.bar.set_message(zone.to_string());
    }
    fn done(&self, n: usize) {
        self.bar.inc(n as u64);
    }
}

/// Whether a column is one the fit reads: a zone's signal or a boundary.
fn is_signal(name: &str) -> bool {
    use fsid_base::signals::{parse, AMBIENT, SOLAR};
    name == AMBIENT || name == SOLAR || parse(name).is_some()
}

/// A numeric time column given in `unit` seconds (`--time-unit`) made seconds.
pub fn in_seconds(table: &mut Table, unit: f64) -> Result<()> {
    if unit != 1.0 {
        if table.timestamps {
            bail!(
                "{}: --time-unit applies to a numeric time column; this one holds timestamps",
                table.path.display()
            );
        }
        table.time.iter_mut().for_each(|t| *t *= unit);
    }
    Ok(())
}

/// A step below a second is no building's sampling: most likely a time column in hours.
fn warn_short_step(table: &Table, ts: f64) {
    if ts < 1.0 {
        eprintln!(
            "warning: {}: samples every {ts} s: if the time column is in hours (or minutes), say so with --time-unit h (or min); capacities fitted on this time scale come out 3600 times too small",
            table.path.display()
        );
    }
}

fn source(table: &Table) -> Result<DataSource> {
    let mut hasher = Sha256::new();
    let mut f = std::fs::File::open(&table.path)
        .with_context(|| format!("{}: cannot open", table.path.display()))?;
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            break;
        }
        hasher.update(&buf[..n]);
    }
    Ok(DataSource {
        file: table
            .path
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default(),
        sha256: format!("{:x}", hasher.finalize()),
        rows: table.len(),
    })
}

/// A zone's attempts as a table, the chosen one starred.
fn print_table(zone: &str, samples: usize, ts: f64, z: &modelfile::Zone, whole: bool) {
    let (attempts, chosen, criterion): (&[Attempt], &str, &str) =
        (&z.attempts, &z.chosen, &z.criterion);
    println!("zone {zone} ({samples} samples every {ts} s)");
    let sim = if whole { "sim in" } else { "sim val" };
    // As wide as the longest name (a user network's, TiTeThTsAe).
    let w = attempts
        .iter()
        .map(|a| a.structure.len())
        .max()
        .unwrap_or(0)
        .max(9);
    println!(
        "  {:<w$} {:>6} {:>6} {:>11} {:>11} {:>11} {:>9} {:>9} {:>8}  flags",
        "structure", "states", "params", "lnL", "AIC", "BIC", "1-step", sim, "time [s]"
    );
    for a in attempts {
        let mark = if a.structure == chosen { "*" } else { " " };
        println!(
            "{mark} {:<w$} {:>6} {:>6} {:>11.1} {:>11.1} {:>11.1} {:>9.4} {:>9.4} {:>8.2}  {}",
            a.structure,
            a.n_states,
            a.n_parameters,
            a.log_likelihood,
            a.aic,
            a.bic,
            a.one_step_rmse,
            a.scores.rmse_sim_validation,
            a.seconds,
            flag_summary(&a.flags)
        );
    }
    if whole {
        println!("  lnL, AIC, BIC, 1-step and sim in [K] on the training data (sim in: a pure simulation of it, in-sample)");
    } else {
        println!("  lnL, AIC, BIC and 1-step RMSE [K] on the training window; sim val: RMSE [K] of a pure simulation of the validation window");
    }
    let how = match criterion {
        "rmse_sim_validation" => "the simplest within 2 % of the lowest sim val".to_string(),
        "bic" => "the lowest BIC".to_string(),
        lr => format!("forward selection by likelihood-ratio tests from Ti, {lr}"),
    };
    println!("  * chosen: {how}");
    if z.worse_than_mean {
        println!("  ! {chosen} simulates the {} data worse than their mean does (RMSE above their standard deviation)", if whole { "training" } else { "validation" });
    }
}

fn print_aggregate(agg: &Aggregate) {
    let c = &agg.controllability;
    println!(
        "aggregate: {} states, {} inputs, {} outputs; {} (PBH margin {:.2e}, tolerance {:.0e})",
        agg.n_states,
        agg.state_space.n_inputs(),
        agg.state_space.n_outputs(),
        if c.controllable {
            "controllable"
        } else {
            "NOT controllable"
        },
        c.margin,
        c.tolerance
    );
}

fn flag_summary(flags: &[Flag]) -> String {
    flags
        .iter()
        .map(|f| match f {
            Flag::NotConverged { .. } => "not converged".to_string(),
            Flag::SingularHessian => "singular Hessian".to_string(),
            Flag::Unidentifiable { parameter } => format!("{parameter} unidentified"),
            Flag::AtBound { parameter } => format!("{parameter} at bound"),
            Flag::Ridge { parameters, .. } => format!("ridge {}~{}", parameters[0], parameters[1]),
            Flag::LargeStdErr { parameter } => format!("{parameter} se>value"),
            Flag::BelowNested { nested, deficit } => {
                format!("NESTING: lnL {deficit:.3} below {nested}")
            }
            Flag::OtherOptima { log_likelihoods } => format!(
                "{} other optima within {} lnL",
                log_likelihoods.len(),
                identify::estimate::NEAR_OPTIMUM
            ),
            Flag::NoiseAtUpperBound {
                parameter, cost, ..
            } => {
                format!("{parameter} at its upper bound (costs lnL {cost:.3})")
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}
