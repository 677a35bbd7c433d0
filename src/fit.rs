//! `fsid fit`: every zone of a data file, every structure asked for, by
//! maximum likelihood on the training window; each attempt scored on the
//! validation window by the RMSE of a pure simulation (the paper's
//! criterion), the best chosen per zone, and the chosen zone models
//! aggregated into one controller model. A table on screen, `model.json` on disk.

use std::collections::BTreeMap;
use std::io::Read;
use std::path::PathBuf;
use std::sync::Mutex;

use anyhow::{anyhow, bail, Context, Result};
use identify::data::DataError;
use identify::discretize::Hold;
use identify::estimate::{Estimate, Flag};
use identify::scales::Scales;
use identify::structures::{self, Heating, Options, Structure};
use identify::{nesting, selection, validation};
use identify::{Settings, StateSpace, ZoneData, ZoneModel};
use rayon::prelude::*;
use sha2::{Digest, Sha256};

use crate::modelfile::{
    self, Aggregate, Attempt, Correlation, DataSource, ModelFile, Noise, Window,
};
use crate::table::{ReadOptions, Table};

/// What `fsid fit` was asked to do.
pub struct FitArgs {
    pub data: PathBuf,
    pub read: ReadOptions,
    /// Seconds per unit of a numeric time column (`--time-unit`).
    pub time_unit: f64,
    pub zones: Vec<String>,
    pub structures: Vec<String>,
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
    pub output: PathBuf,
    pub quiet: bool,
}

/// `--select`: how a zone's structure is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Select {
    /// The paper's: the simplest within 2 % of the lowest validation simulation RMSE.
    Cv,
    /// Forward selection by likelihood-ratio tests along the nesting, from Ti.
    Lr,
    /// The lowest BIC.
    Bic,
}

impl Select {
    pub const NAMES: [&'static str; 3] = ["cv", "lr", "bic"];

    pub fn parse(s: &str) -> Option<Select> {
        match s {
            "cv" => Some(Select::Cv),
            "lr" => Some(Select::Lr),
            "bic" => Some(Select::Bic),
            _ => None,
        }
    }
}

/// One zone's data as the estimator takes it, with where it came from.
struct ZoneJob {
    zone: String,
    /// The whole record; the estimator sees the training rows of it (`data`).
    record: ZoneData,
    data: ZoneData,
    /// Bounds and start ranges from the training data, shared by every structure.
    scales: Scales,
    options: Options,
    /// Neighbour temperature inputs of a coupled model (`T_<zone>`).
    neighbours: Vec<String>,
    columns: BTreeMap<String, String>,
}

pub fn run(args: FitArgs) -> Result<()> {
    let mut table = Table::read(&args.data, &args.read)?;
    in_seconds(&mut table, args.time_unit)?;
    let ts = table.sampling_time()?;
    warn_short_step(&table, ts);
    let whole = args.validate.as_deref() == Some("none");
    let select = match (args.select, whole) {
        (Some(Select::Cv), true) => {
            bail!("--select cv needs a validation window: with --validate none choose --select lr or bic")
        }
        (Some(s), _) => s,
        (None, true) => Select::Lr,
        (None, false) => Select::Cv,
    };
    let (rows, validate) = if whole {
        (train_rows(&table, args.train.as_deref())?, None)
    } else {
        let (t, v) = windows(&table, args.train.as_deref(), args.validate.as_deref())?;
        (t, Some(v))
    };
    // Without a validation window the scores are taken on the training rows, in-sample.
    let scored = validate.clone().unwrap_or(rows.clone());
    let zones = zones(&table, &args.zones)?;
    check_gain_columns(&table, &zones, &args.gain_columns)?;
    let structures = chosen_structures(&args.structures)?;
    let jobs: Vec<ZoneJob> = zones
        .iter()
        .map(|z| {
            let neighbours = if args.coupled {
                all_zones(&table)
                    .into_iter()
                    .filter(|o| o != z)
                    .map(|o| format!("T_{o}"))
                    .collect()
            } else {
                Vec::new()
            };
            zone_job(
                &table,
                z,
                ts,
                rows.clone(),
                args.envelope_aperture,
                &args.gain_columns,
                neighbours,
            )
        })
        .collect::<Result<_>>()?;
    check_holds(&table, &jobs, &args.holds)?;
    for job in &jobs {
        let names: Vec<String> = job.columns.keys().cloned().collect();
        job.record
            .input_matrix(&names)
            .map_err(|e| data_error(&table, job, 0, e))?;
        warn_constant_inputs(&table, job);
    }
    let bar = crate::progress::bar(jobs.len() * structures.len(), "fitting", args.quiet);
    let failure = Mutex::new(None);
    let per_zone: Vec<Vec<Attempt>> = jobs
        .par_iter()
        .map(|job| {
            let models: Vec<ZoneModel> = structures
                .iter()
                .map(|s| {
                    ZoneModel::coupled(*s, job.options, &job.neighbours, &job.scales)
                        .x0_sigma(args.x0_sigma)
                        .held(|input| hold_of(&args.holds, input, &job.columns[input]))
                })
                .collect();
            bar.set_message(job.zone.clone());
            let results = nesting::fit_nested(&models, &job.data, &args.settings);
            bar.inc(models.len() as u64);
            let mut attempts = Vec::new();
            for (model, result) in models.iter().zip(results) {
                match result {
                    Ok(est) => {
                        attempts.push(attempt(job, model, &est, rows.clone(), scored.clone()))
                    }
                    Err(e) => {
                        failure
                            .lock()
                            .unwrap()
                            .get_or_insert_with(|| data_error(&table, job, rows.start, e));
                    }
                }
            }
            attempts
        })
        .collect();
    bar.finish_and_clear();
    if let Some(e) = failure.into_inner().unwrap() {
        return Err(e);
    }
    let window = |r: &std::ops::Range<usize>| Window {
        from: table.time[r.start],
        to: table.time[r.end - 1] + ts,
    };
    let mut file = ModelFile {
        format: crate::modelfile::FORMAT,
        fsid_version: env!("CARGO_PKG_VERSION").to_string(),
        data: source(&table)?,
        sampling_time: ts,
        train: window(&rows),
        validate: validate.as_ref().map(window),
        log_likelihood: modelfile::LikelihoodConvention::of(args.x0_sigma),
        zones: BTreeMap::new(),
        aggregate: None,
    };
    for (job, attempts) in jobs.iter().zip(per_zone) {
        let (chosen, criterion) = choose(&attempts, select, args.alpha);
        let worse_than_mean = worse_than_mean(&attempts, &chosen, &job.record.y[scored.clone()]);
        let nesting_ok = !attempts
            .iter()
            .flat_map(|a| &a.flags)
            .any(|f| matches!(f, Flag::BelowNested { .. }));
        if !args.quiet {
            print_table(job, &attempts, &chosen, &criterion, whole);
            if worse_than_mean {
                println!("  ! {chosen} simulates the {} data worse than their mean does (RMSE above their standard deviation)", if whole { "training" } else { "validation" });
            }
        }
        file.zones.insert(
            job.zone.clone(),
            modelfile::Zone {
                chosen,
                criterion,
                columns: job.columns.clone(),
                measured: format!("T_{}", job.zone),
                nesting_ok,
                worse_than_mean,
                attempts,
            },
        );
    }
    let aggregate = Aggregate::of(&file.zones, ts);
    if !args.quiet {
        print_aggregate(&aggregate);
    }
    file.aggregate = Some(aggregate);
    modelfile::write_atomic(&args.output, &file)?;
    if !args.quiet {
        println!("wrote {}", args.output.display());
    }
    Ok(())
}

/// The training and validation rows. By default the first and second half;
/// with one window given, the other is the rest after it (or before it).
fn windows(
    table: &Table,
    train: Option<&str>,
    validate: Option<&str>,
) -> Result<(std::ops::Range<usize>, std::ops::Range<usize>)> {
    let file = table.path.display();
    let n = table.len();
    let rest = |w: &std::ops::Range<usize>, flag: &str| -> Result<std::ops::Range<usize>> {
        if w.end < n {
            Ok(w.end..n)
        } else if w.start > 0 {
            Ok(0..w.start)
        } else {
            bail!("{file}: {flag} covers all the data: give the other window too")
        }
    };
    let (t, v) = match (train, validate) {
        (None, None) => (0..n / 2, n / 2..n),
        (Some(t), None) => {
            let t = table.window(t, "--train")?;
            let v = rest(&t, "--train")?;
            (t, v)
        }
        (None, Some(v)) => {
            let v = table.window(v, "--validate")?;
            (rest(&v, "--validate")?, v)
        }
        (Some(t), Some(v)) => (table.window(t, "--train")?, table.window(v, "--validate")?),
    };
    table.check_apart(&v, &t, "the training window")?;
    check_validation_rows(table, &v, validate)?;
    Ok((t, v))
}

/// A `--validate` window of at least the samples validate's scores need
/// (the residuals' autocorrelation over its lags), as `fsid validate` asks.
/// The default split (the second half) is left to the data's length.
fn check_validation_rows(
    table: &Table,
    v: &std::ops::Range<usize>,
    validate: Option<&str>,
) -> Result<()> {
    let least = crate::validate::MIN_VALIDATION_SAMPLES;
    if let Some(w) = validate.filter(|_| v.len() < least) {
        bail!(
            "{}: --validate {w} holds {} samples, at least {least} needed for the validation scores; give a longer window",
            table.path.display(),
            v.len()
        );
    }
    Ok(())
}

/// The hold of one input: the last `--hold` that names it (by input or
/// column name) or names none; zero-order by default.
fn hold_of(holds: &[(Option<String>, Hold)], input: &str, column: &str) -> Hold {
    holds
        .iter()
        .rev()
        .find(|(name, _)| name.as_deref().is_none_or(|n| n == input || n == column))
        .map_or(Hold::Zoh, |(_, h)| *h)
}

/// `--hold NAME=...` must name an input of the zones fitted.
fn check_holds(table: &Table, jobs: &[ZoneJob], holds: &[(Option<String>, Hold)]) -> Result<()> {
    for name in holds.iter().filter_map(|(n, _)| n.as_ref()) {
        let known = jobs
            .iter()
            .any(|j| j.columns.iter().any(|(i, c)| i == name || c == name));
        if !known {
            let inputs: std::collections::BTreeSet<&String> =
                jobs.iter().flat_map(|j| j.columns.values()).collect();
            bail!(
                "{}: --hold {name}=...: no input of that name (inputs: {})",
                table.path.display(),
                inputs.into_iter().cloned().collect::<Vec<_>>().join(", ")
            );
        }
    }
    Ok(())
}

/// The rows of `--train`, or all of them: a fit on the whole record.
fn train_rows(table: &Table, train: Option<&str>) -> Result<std::ops::Range<usize>> {
    match train {
        Some(t) => table.window(t, "--train"),
        None => Ok(0..table.len()),
    }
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

/// The zones: every `T_<zone>` column, or those named by `--zone`.
fn zones(table: &Table, asked: &[String]) -> Result<Vec<String>> {
    let file = table.path.display();
    let found = all_zones(table);
    if found.is_empty() {
        bail!("{file}: no zone temperature column `T_<zone>`; rename yours, e.g. --rename yTi=T_living");
    }
    if asked.is_empty() {
        return Ok(found);
    }
    for z in asked {
        if !found.contains(z) {
            bail!(
                "{file}: --zone {z}: no column `T_{z}` (zones in the file: {})",
                found.join(", ")
            );
        }
    }
    Ok(asked.to_vec())
}

fn all_zones(table: &Table) -> Vec<String> {
    table
        .names()
        .filter_map(|n| n.strip_prefix("T_"))
        .map(str::to_string)
        .collect()
}

fn chosen_structures(asked: &[String]) -> Result<Vec<&'static dyn Structure>> {
    if asked.is_empty() {
        return Ok(structures::all());
    }
    asked
        .iter()
        .map(|name| {
            structures::by_name(name).ok_or_else(|| {
                anyhow!(
                    "--structure {name}: unknown structure (known: {})",
                    structures::names().join(", ")
                )
            })
        })
        .collect()
}

fn zone_job(
    table: &Table,
    zone: &str,
    ts: f64,
    rows: std::ops::Range<usize>,
    envelope_aperture: bool,
    gain_columns: &[String],
    neighbours: Vec<String>,
) -> Result<ZoneJob> {
    let (heat_column, heating) = heating_column(table, zone, gain_columns)?;
    let heat_input = match heating {
        Heating::Power => "Q",
        Heating::Medium => "Thm",
        Heating::Gain => "U",
    };
    let mut columns = BTreeMap::new();
    columns.insert("Ta".to_string(), "Ta".to_string());
    columns.insert("Isol".to_string(), "Isol".to_string());
    columns.insert(heat_input.to_string(), heat_column);
    for n in &neighbours {
        columns.insert(n.clone(), n.clone());
    }
    let y = table.column(&format!("T_{zone}"))?;
    let mut inputs = Vec::new();
    for (input, column) in &columns {
        inputs.push((input.clone(), table.column(column)?));
    }
    let record = ZoneData { ts, y, inputs };
    let data = record.slice(rows);
    Ok(ZoneJob {
        zone: zone.to_string(),
        scales: Scales::from_data(&data),
        data,
        record,
        options: Options {
            heating,
            envelope_aperture,
        },
        neighbours,
        columns,
    })
}

/// The zone's heating column and how it enters: `U_<zone>`, or a `Q_<zone>`
/// or `Thm_<zone>` named by `--gain`, through an estimated gain; else
/// `Q_<zone>` as a heat flow, `Thm_<zone>` as a medium temperature.
fn heating_column(table: &Table, zone: &str, gain_columns: &[String]) -> Result<(String, Heating)> {
    let file = table.path.display();
    let (q, thm, u) = (
        format!("Q_{zone}"),
        format!("Thm_{zone}"),
        format!("U_{zone}"),
    );
    if let Some(c) = [&q, &thm].into_iter().find(|c| gain_columns.contains(c)) {
        return Ok((c.clone(), Heating::Gain));
    }
    Ok(if table.has(&u) {
        (u, Heating::Gain)
    } else if table.has(&q) {
        (q, Heating::Power)
    } else if table.has(&thm) {
        (thm, Heating::Medium)
    } else {
        bail!("{file}: zone `{zone}` has no heating column: expected `Q_{zone}` (W), `Thm_{zone}` (degC) or `U_{zone}` (a heating signal of unknown gain)");
    })
}

/// `--gain` must name heating columns of the zones fitted.
fn check_gain_columns(table: &Table, zones: &[String], gain_columns: &[String]) -> Result<()> {
    let file = table.path.display();
    for c in gain_columns {
        let known = zones
            .iter()
            .any(|z| *c == format!("Q_{z}") || *c == format!("Thm_{z}"));
        if !known {
            let why = if table.has(c) {
                "it is not the heating column `Q_<zone>` or `Thm_<zone>` of a zone fitted"
            } else {
                "the file has no such column (after renames)"
            };
            bail!("{file}: --gain {c}: {why}");
        }
    }
    Ok(())
}

fn warn_constant_inputs(table: &Table, job: &ZoneJob) {
    for input in job.data.constant_inputs() {
        let what = match input.as_str() {
            "Isol" => "the solar aperture Aw",
            "Ta" => "the resistances to ambient",
            n if n.starts_with("T_") => "the coupling resistance",
            _ => "the heating parameters",
        };
        eprintln!(
            "warning: {}: column `{}` never changes in the training window: {what} cannot be identified",
            table.path.display(),
            job.columns[&input]
        );
    }
}

/// An estimator data error as a line naming file, column and row.
fn data_error(table: &Table, job: &ZoneJob, first_row: usize, e: DataError) -> anyhow::Error {
    let file = table.path.display();
    match e {
        DataError::InputGap { name, index } => anyhow!(
            "{file}: column `{}`, row {}: missing value in an input; inputs must be complete (only temperatures may have gaps)",
            job.columns[&name],
            first_row + index + 1
        ),
        DataError::TooShort { got, needed, params } => anyhow!(
            "{file}: zone `{}`: too little data: {got} measured samples of `T_{}` in the training window, at least {needed} needed for {params} parameters",
            job.zone,
            job.zone
        ),
        other => anyhow!("{file}: zone `{}`: {other}", job.zone),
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

fn attempt(
    job: &ZoneJob,
    model: &ZoneModel,
    est: &Estimate,
    train: std::ops::Range<usize>,
    validate: std::ops::Range<usize>,
) -> Attempt {
    let noise = model.noise(&est.theta);
    let ss = model.state_space(&est.theta);
    let u = job
        .record
        .input_matrix(model.network.inputs())
        .expect("inputs checked before fitting");
    let scores = validation::scores(
        &ss,
        &noise,
        model.holds(),
        job.data.ts,
        &u,
        &job.record.y,
        train,
        validate,
    )
    .expect("the estimate's likelihood was finite, so its filter runs")
    .scores;
    let hold = model
        .network
        .inputs()
        .iter()
        .zip(model.holds())
        .map(|(i, h)| (job.columns[i].clone(), *h))
        .collect();
    let one_step_rmse = model
        .filter_run(&est.theta, &job.data)
        .map(|run| validation::rms(run.innovations.as_slice()))
        .expect("inputs checked before fitting");
    Attempt {
        structure: est.structure.clone(),
        n_states: model.n_states(),
        log_likelihood: est.log_likelihood,
        n_parameters: est.n_free,
        aic: est.aic,
        bic: est.bic,
        one_step_rmse,
        scores,
        seconds: est.seconds,
        parameters: est
            .names
            .iter()
            .cloned()
            .zip(est.parameters.iter().cloned())
            .collect(),
        correlation: est.correlation.as_ref().map(|m| Correlation {
            names: est.free_names.clone(),
            matrix: m.clone(),
        }),
        flags: est.flags.clone(),
        starts: est.starts.clone(),
        state_space: zone_names(ss, job),
        hold,
        noise: Noise {
            process_covariance: noise.qc,
            measurement_variance: noise.r,
            x0: noise.x0,
            p0: noise.p0,
        },
    }
}

/// The structure's generic names made the zone's: `Ti` -> `Ti_living`, `Q` -> `Q_living`, output `T_living`.
fn zone_names(mut ss: StateSpace, job: &ZoneJob) -> StateSpace {
    ss.states = ss
        .states
        .iter()
        .map(|s| format!("{s}_{}", job.zone))
        .collect();
    ss.inputs = ss.inputs.iter().map(|i| job.columns[i].clone()).collect();
    ss.outputs = vec![format!("T_{}", job.zone)];
    ss
}

/// Validation RMSEs within this share of the best count as equally good.
const PARSIMONY: f64 = 0.02;

/// The structure chosen by `select`, and the criterion as model.json records it.
fn choose(attempts: &[Attempt], select: Select, alpha: f64) -> (String, String) {
    match select {
        Select::Cv => (choose_cv(attempts), "rmse_sim_validation".into()),
        Select::Lr => {
            let (chosen, _) = selection::forward_lr(&candidates(attempts), alpha);
            (name_of(attempts, chosen), format!("lr (alpha {alpha})"))
        }
        Select::Bic => (
            name_of(attempts, selection::min_bic(&candidates(attempts))),
            "bic".into(),
        ),
    }
}

fn name_of(attempts: &[Attempt], i: Option<usize>) -> String {
    i.map(|i| attempts[i].structure.clone())
        .unwrap_or_else(|| choose_cv(attempts))
}

fn candidates(attempts: &[Attempt]) -> Vec<selection::Candidate> {
    attempts
        .iter()
        .map(|a| selection::Candidate {
            structure: a.structure.clone(),
            states: a.state_space.states.clone(),
            log_likelihood: a.log_likelihood,
            n_free: a.n_parameters,
            bic: a.bic,
            failed: a.flags.iter().any(Flag::is_failure),
        })
        .collect()
}

/// The cross-validated choice: among attempts whose estimation did not fail
/// (among all, if every one did), the simplest one (fewest states, then fewest
/// parameters) whose validation simulation RMSE is within 2 % of the best. A
/// structure that nests the truth fits as well to the last decimal; this keeps
/// the choice from turning on noise.
fn choose_cv(attempts: &[Attempt]) -> String {
    let ok = |a: &&Attempt| !a.flags.iter().any(Flag::is_failure);
    let pool: Vec<&Attempt> = if attempts.iter().any(|a| ok(&a)) {
        attempts.iter().filter(ok).collect()
    } else {
        attempts.iter().collect()
    };
    let rmse = |a: &&Attempt| a.scores.rmse_sim_validation;
    let best = pool.iter().map(rmse).fold(f64::INFINITY, f64::min);
    pool.iter()
        .filter(|a| rmse(a) <= best * (1.0 + PARSIMONY))
        .min_by(|a, b| {
            (a.n_states, a.n_parameters)
                .cmp(&(b.n_states, b.n_parameters))
                .then(rmse(a).total_cmp(&rmse(b)))
        })
        .map(|a| a.structure.clone())
        .unwrap_or_default()
}

/// Whether the chosen structure's simulation RMSE exceeds the standard
/// deviation of the measured data it is scored on: predicting their mean would do better.
fn worse_than_mean(attempts: &[Attempt], chosen: &str, measured: &[f64]) -> bool {
    let y: Vec<f64> = measured.iter().copied().filter(|v| v.is_finite()).collect();
    if y.len() < 2 {
        return false;
    }
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    let sd = (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / y.len() as f64).sqrt();
    attempts
        .iter()
        .find(|a| a.structure == chosen)
        .is_some_and(|a| a.scores.rmse_sim_validation > sd)
}

fn print_table(job: &ZoneJob, attempts: &[Attempt], chosen: &str, criterion: &str, whole: bool) {
    println!(
        "zone {} ({} samples every {} s)",
        job.zone,
        job.data.len(),
        job.data.ts
    );
    let sim = if whole { "sim in" } else { "sim val" };
    println!(
        "  {:<9} {:>6} {:>6} {:>11} {:>11} {:>11} {:>9} {:>9} {:>8}  flags",
        "structure", "states", "params", "lnL", "AIC", "BIC", "1-step", sim, "time [s]"
    );
    for a in attempts {
        let mark = if a.structure == chosen { "*" } else { " " };
        println!(
            "{mark} {:<9} {:>6} {:>6} {:>11.1} {:>11.1} {:>11.1} {:>9.4} {:>9.4} {:>8.2}  {}",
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
            Flag::AtBound { parameter } => format!("{parameter} at bound"),
            Flag::Ridge { parameters, .. } => format!("ridge {}~{}", parameters[0], parameters[1]),
            Flag::LargeStdErr { parameter } => format!("{parameter} se>value"),
            Flag::BelowNested { nested, deficit } => {
                format!("NESTING: lnL {deficit:.3} below {nested}")
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}
