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
use identify::estimate::{Estimate, Flag};
use identify::scales::Scales;
use identify::structures::{self, Heating, Options, Structure};
use identify::validation;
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
    pub zones: Vec<String>,
    pub structures: Vec<String>,
    pub envelope_aperture: bool,
    /// Couple every zone's air to the other zones' measured temperatures.
    pub coupled: bool,
    pub settings: Settings,
    pub train: Option<String>,
    pub validate: Option<String>,
    pub output: PathBuf,
    pub quiet: bool,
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
    let table = Table::read(&args.data, &args.read)?;
    let ts = table.sampling_time()?;
    let (rows, validate) = windows(&table, args.train.as_deref(), args.validate.as_deref())?;
    let zones = zones(&table, &args.zones)?;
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
                neighbours,
            )
        })
        .collect::<Result<_>>()?;
    for job in &jobs {
        let names: Vec<String> = job.columns.keys().cloned().collect();
        job.record
            .input_matrix(&names)
            .map_err(|e| data_error(&table, job, 0, e))?;
        warn_constant_inputs(&table, job);
    }
    let tasks: Vec<(usize, &'static dyn Structure)> = (0..jobs.len())
        .flat_map(|j| structures.iter().map(move |s| (j, *s)))
        .collect();
    let bar = crate::progress::bar(tasks.len(), "fitting", args.quiet);
    let failure = Mutex::new(None);
    let attempts: Vec<Option<(usize, Attempt)>> = tasks
        .par_iter()
        .map(|&(j, s)| {
            let job = &jobs[j];
            let model = ZoneModel::coupled(s, job.options, &job.neighbours, &job.scales);
            bar.set_message(format!("{} {}", job.zone, s.name()));
            let result = identify::fit(&model, &job.data, &args.settings);
            bar.inc(1);
            match result {
                Ok(est) => Some((
                    j,
                    attempt(job, &model, &est, rows.clone(), validate.clone()),
                )),
                Err(e) => {
                    failure
                        .lock()
                        .unwrap()
                        .get_or_insert_with(|| data_error(&table, job, rows.start, e));
                    None
                }
            }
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
        fsid_version: env!("CARGO_PKG_VERSION").to_string(),
        data: source(&table)?,
        sampling_time: ts,
        train: window(&rows),
        validate: window(&validate),
        zones: BTreeMap::new(),
        aggregate: None,
    };
    for (j, job) in jobs.iter().enumerate() {
        let attempts: Vec<Attempt> = attempts
            .iter()
            .flatten()
            .filter(|(k, _)| *k == j)
            .map(|(_, a)| a.clone())
            .collect();
        let chosen = choose(&attempts);
        if !args.quiet {
            print_table(job, &attempts, &chosen);
        }
        file.zones.insert(
            job.zone.clone(),
            modelfile::Zone {
                chosen,
                criterion: "rmse_sim_validation".into(),
                columns: job.columns.clone(),
                measured: format!("T_{}", job.zone),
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
    Ok((t, v))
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
    neighbours: Vec<String>,
) -> Result<ZoneJob> {
    let file = table.path.display();
    let (heat_column, heating) = if table.has(&format!("Q_{zone}")) {
        (format!("Q_{zone}"), Heating::Power)
    } else if table.has(&format!("Thm_{zone}")) {
        (format!("Thm_{zone}"), Heating::Medium)
    } else {
        bail!("{file}: zone `{zone}` has no heating column: expected `Q_{zone}` (W) or `Thm_{zone}` (degC)");
    };
    let heat_input = match heating {
        Heating::Power => "Q",
        Heating::Medium => "Thm",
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
    let scores = validation::scores(&ss, &noise, job.data.ts, &u, &job.record.y, train, validate)
        .expect("the estimate's likelihood was finite, so its filter runs")
        .scores;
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

/// The cross-validated choice: among attempts whose estimation did not fail
/// (among all, if every one did), the simplest one (fewest states, then fewest
/// parameters) whose validation simulation RMSE is within 2 % of the best. A
/// structure that nests the truth fits as well to the last decimal; this keeps
/// the choice from turning on noise.
fn choose(attempts: &[Attempt]) -> String {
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

fn print_table(job: &ZoneJob, attempts: &[Attempt], chosen: &str) {
    println!(
        "zone {} ({} samples every {} s)",
        job.zone,
        job.data.len(),
        job.data.ts
    );
    println!(
        "  {:<9} {:>6} {:>6} {:>11} {:>11} {:>11} {:>9} {:>9} {:>8}  flags",
        "structure", "states", "params", "lnL", "AIC", "BIC", "1-step", "sim val", "time [s]"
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
    println!("  lnL, AIC, BIC and 1-step RMSE [K] on the training window; sim val: RMSE [K] of a pure simulation of the validation window");
    println!("  * chosen: the simplest within 2 % of the lowest sim val");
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
        })
        .collect::<Vec<_>>()
        .join(", ")
}
