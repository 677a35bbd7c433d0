//! Fitting a fleet: many buildings, each with [`building::fit_building`], the
//! buildings spread over as many threads as rayon's pool has and each
//! building's own fit on one thread (no nested over-subscription). A building that cannot be loaded or
//! fitted yields an error row; it never stops the fleet. The rows, one per
//! building and zone, are plain structs: writing them (Parquet) is the caller's.

use std::collections::BTreeSet;
use std::time::Instant;

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use crate::building::{self, Columns, FitOptions, Silent, Windows};
use crate::controller_model::{Attempt, ControllerModel};
use crate::diagnostics;
use crate::estimate::Flag;
use crate::validation;

/// One building of a fleet made ready: its data, sampling time and windows.
pub struct Loaded<C> {
    /// Named before a data error (its file).
    pub source: String,
    /// Its columns (time and the zones' data).
    pub data: C,
    /// Its sampling time, s.
    pub ts: f64,
    /// The rows fitted and scored.
    pub windows: Windows,
}

/// What became of one building.
#[derive(Debug, Clone)]
pub struct BuildingResult {
    /// The building's name (its file's stem, or its key in a long table).
    pub building: String,
    /// Loading and fitting, s.
    pub seconds: f64,
    /// The model and the nCPBES of each zone's chosen structure, or the one-line error.
    pub outcome: Result<(ControllerModel, Vec<f64>), String>,
}

/// Told as buildings finish, for a progress bar (from any thread).
pub trait FleetProgress: Sync {
    /// A building was fitted or failed.
    fn finished(&self, _result: &BuildingResult) {}
}

impl FleetProgress for Silent {}

/// Fit every building of `names`, loading each with `load` (on the thread
/// that fits it). As many worker threads as rayon's pool has (so
/// `RAYON_NUM_THREADS` sets it), each with a rayon pool of one thread in
/// which its buildings are fitted one after another: the estimator's own
/// parallel loops stay on that thread, and no worker takes up a second
/// building while one waits (as a rayon worker would). Results come in the
/// order of `names`.
pub fn fit_fleet<C, L>(
    names: &[String],
    load: L,
    options: &FitOptions,
    progress: &dyn FleetProgress,
) -> Vec<BuildingResult>
where
    C: Columns,
    L: Fn(&str) -> Result<Loaded<C>, String> + Sync,
{
    let options = options.clone().parallel(false);
    let next = AtomicUsize::new(0);
    let done: Mutex<Vec<Option<BuildingResult>>> = Mutex::new(vec![None; names.len()]);
    let workers = rayon::current_num_threads().min(names.len()).max(1);
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(1)
                    .build()
                    .expect("a pool of one thread");
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(name) = names.get(i) else { break };
                    let result = pool.install(|| fit_one(name, &load, &options));
                    progress.finished(&result);
                    done.lock().expect("no panic holds it")[i] = Some(result);
                }
            });
        }
    });
    done.into_inner()
        .expect("no panic holds it")
        .into_iter()
        .map(|r| r.expect("every building fitted"))
        .collect()
}

fn fit_one<C: Columns, L: Fn(&str) -> Result<Loaded<C>, String>>(
    name: &str,
    load: &L,
    options: &FitOptions,
) -> BuildingResult {
    let clock = Instant::now();
    let outcome = load(name).and_then(|l| {
        let fitted = building::fit_building(&l.data, l.ts, &l.windows, options, &Silent)
            .map_err(|e| e.line(&l.source))?;
        let ncpbes = ncpbes(&fitted.model, &l.data, &l.windows);
        Ok((fitted.model, ncpbes))
    });
    BuildingResult {
        building: name.to_string(),
        seconds: clock.elapsed().as_secs_f64(),
        outcome,
    }
}

/// The nCPBES of the one-step residuals of each zone's chosen structure on
/// the rows scored (the validation window, else the training rows).
fn ncpbes(model: &ControllerModel, data: &impl Columns, windows: &Windows) -> Vec<f64> {
    let scored = windows.validate.clone().unwrap_or(windows.train.clone());
    model
        .zones
        .values()
        .map(|zone| {
            let a = zone.chosen_attempt();
            residuals(
                a,
                &zone.measured,
                data,
                model.sampling_time,
                windows.train.clone(),
                scored.clone(),
            )
            .map_or(f64::NAN, |r| diagnostics::cumulated_periodogram(&r).ncpbes)
        })
        .collect()
}

fn residuals(
    a: &Attempt,
    measured: &str,
    data: &impl Columns,
    ts: f64,
    train: std::ops::Range<usize>,
    scored: std::ops::Range<usize>,
) -> Option<Vec<f64>> {
    let y = data.column(measured).ok()?;
    let ss = &a.state_space;
    let mut u = nalgebra::DMatrix::zeros(ss.n_inputs(), y.len());
    for (row, name) in ss.inputs.iter().enumerate() {
        let v = data.column(name).ok()?;
        u.row_mut(row).copy_from_slice(&v);
    }
    let noise = a.noise.identified();
    validation::scores(ss, &noise, &a.holds(), ts, &u, &y, train, scored)
        .ok()
        .map(|v| v.one_step_residuals)
}

/// One row of a fleet's table: a building's zone, or a building that failed.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The building's name.
    pub building: String,
    /// Empty for a building that failed.
    pub zone: String,
    /// The zone's chosen structure (empty for a failed building).
    pub structure: String,
    /// Its `ln L`, the 2 pi constant included.
    pub log_likelihood: f64,
    /// Its AIC, `2k - 2 ln L`.
    pub aic: f64,
    /// Its BIC, `k ln n - 2 ln L`.
    pub bic: f64,
    /// RMSE of a pure simulation of the validation window (in-sample without one), K.
    pub rmse_sim_validation: f64,
    /// RMSE of the one-step-ahead predictions of the scored rows, K.
    pub rmse_one_step: f64,
    /// The normalised cumulated periodogram's largest excursion beyond the
    /// 95 % band of its one-step residuals (0: white).
    pub ncpbes: f64,
    /// The chosen attempt's flags, `; `-separated (`at_bound:Rea`, ...).
    pub flags: String,
    /// The building's loading and fitting, s.
    pub seconds: f64,
    /// Empty when the building was fitted.
    pub error: String,
    /// `(name, value, standard error)` of each parameter of the chosen structure.
    pub parameters: Vec<(String, f64, f64)>,
}

/// The rows of one building: one per zone, or one error row.
pub fn rows(result: &BuildingResult) -> Vec<Row> {
    let empty = || Row {
        building: result.building.clone(),
        zone: String::new(),
        structure: String::new(),
        log_likelihood: f64::NAN,
        aic: f64::NAN,
        bic: f64::NAN,
        rmse_sim_validation: f64::NAN,
        rmse_one_step: f64::NAN,
        ncpbes: f64::NAN,
        flags: String::new(),
        seconds: result.seconds,
        error: String::new(),
        parameters: Vec::new(),
    };
    match &result.outcome {
        Err(e) => vec![Row {
            error: e.clone(),
            ..empty()
        }],
        Ok((model, ncpbes)) => model
            .zones
            .iter()
            .zip(ncpbes)
            .map(|((name, zone), &ncpbes)| {
                let a = zone.chosen_attempt();
                Row {
                    zone: name.clone(),
                    structure: a.structure.clone(),
                    log_likelihood: a.log_likelihood,
                    aic: a.aic,
                    bic: a.bic,
                    rmse_sim_validation: a.scores.rmse_sim_validation,
                    rmse_one_step: a.scores.rmse_one_step,
                    ncpbes,
                    flags: flag_names(&a.flags),
                    parameters: a
                        .parameters
                        .iter()
                        .map(|(n, p)| (n.clone(), p.value, p.std_err.unwrap_or(f64::NAN)))
                        .collect(),
                    ..empty()
                }
            })
            .collect(),
    }
}

/// The names of every parameter in `rows`, sorted: the table's parameter columns.
pub fn parameter_names(rows: &[Row]) -> Vec<String> {
    let names: BTreeSet<&String> = rows
        .iter()
        .flat_map(|r| r.parameters.iter().map(|(n, _, _)| n))
        .collect();
    names.into_iter().cloned().collect()
}

/// Flags as short words: `not_converged`, `singular_hessian`, `at_bound:Rea`,
/// `ridge:Ci~Rea`, `large_std_err:Aw`, `below_nested:Ti`.
pub fn flag_names(flags: &[Flag]) -> String {
    flags
        .iter()
        .map(|f| match f {
            Flag::NotConverged { .. } => "not_converged".to_string(),
            Flag::SingularHessian => "singular_hessian".to_string(),
            Flag::Unidentifiable { parameter } => format!("unidentifiable:{parameter}"),
            Flag::AtBound { parameter } => format!("at_bound:{parameter}"),
            Flag::Ridge { parameters, .. } => {
                format!("ridge:{}~{}", parameters[0], parameters[1])
            }
            Flag::LargeStdErr { parameter } => format!("large_std_err:{parameter}"),
            Flag::BelowNested { nested, .. } => format!("below_nested:{nested}"),
            Flag::OtherOptima { .. } => "other_optima".to_string(),
            Flag::NoiseAtUpperBound { parameter, .. } => {
                format!("noise_at_upper_bound:{parameter}")
            }
        })
        .collect::<Vec<_>>()
        .join("; ")
}
