//! `fsid validate model.json data.csv`: how good is the model. Per zone the
//! paper's figure 4 (RMSE of pure simulation on the training and validation
//! windows, of the one-step prediction, of the Kalman-updated output) and the
//! residual diagnostics (autocorrelation, Ljung-Box, cumulated periodogram and
//! nCPBES); a table on screen, and with `--out DIR` `validate.json` and plots.

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use identify::diagnostics;
use identify::validation::{self, Scores, Validation};
use nalgebra::DMatrix;
use serde::Serialize;

use crate::modelfile::{self, ModelFile, Window};
use crate::plots;
use crate::table::{ReadOptions, Table};

pub struct ValidateArgs {
    pub model: PathBuf,
    pub data: PathBuf,
    pub read: ReadOptions,
    /// Seconds per unit of a numeric time column (`--time-unit`).
    pub time_unit: f64,
    pub from: Option<String>,
    pub to: Option<String>,
    /// Score the model on its own training window, labelled in-sample.
    pub in_sample: bool,
    pub out: Option<PathBuf>,
    pub quiet: bool,
}

/// An updated-output RMSE below this (K) means a measurement noise estimated at zero, not a good filter.
const DEGENERATE: f64 = 5e-5;

/// Lags of the residual autocorrelation shown, and of the Ljung-Box test.
const ACF_LAGS: usize = 48;
const LJUNG_BOX_LAGS: usize = 24;

/// What `validate.json` holds for one zone.
#[derive(Debug, Clone, Serialize)]
pub struct ZoneReport {
    pub structure: String,
    pub rmse_sim_train: f64,
    pub rmse_sim_validation: f64,
    pub rmse_one_step: f64,
    pub rmse_kalman_updated: f64,
    /// Autocorrelation of the one-step residuals at lags 0..=48, and the 95 % band half-width.
    pub acf: Vec<f64>,
    pub acf_band: f64,
    pub ljung_box: LjungBox,
    /// Normalised cumulated-periodogram boundary excess sum (Leprince et al. 2022); 0 for white residuals.
    pub ncpbes: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct LjungBox {
    pub lags: usize,
    pub statistic: f64,
    pub p_value: f64,
}

#[derive(Debug, Clone, Serialize)]
struct Report {
    model: String,
    data: String,
    train: Window,
    validate: Window,
    /// The window scored is the training window itself.
    in_sample: bool,
    zones: BTreeMap<String, ZoneReport>,
}

/// Returns the per-zone report; with `--out`, also writes validate.json, the plots and report.html.
pub fn run(args: ValidateArgs) -> Result<BTreeMap<String, ZoneReport>> {
    let model = read_model(&args.model)?;
    let mut table = Table::read(&args.data, &args.read)?;
    crate::fit::in_seconds(&mut table, args.time_unit)?;
    let file = table.path.display();
    let ts = table.sampling_time()?;
    if (ts - model.sampling_time).abs() > 1e-6 * ts {
        bail!(
            "{file}: sampled every {ts} s, but {} was fitted on data sampled every {} s: a model from another data set",
            args.model.display(),
            model.sampling_time
        );
    }
    let train = table
        .rows_between(model.train.from, model.train.to)
        .ok_or_else(|| {
            anyhow!(
                "{file}: holds none of the training window of {} ({} to {})",
                args.model.display(),
                table.show_time(model.train.from),
                table.show_time(model.train.to)
            )
        })?;
    let validate = validation_rows(&table, &model, &args, &train)?;
    let mut reports = BTreeMap::new();
    let mut series = Vec::new();
    for (zone, z) in &model.zones {
        let attempt = z.chosen_attempt();
        let ss = &attempt.state_space;
        let u = inputs(&table, &args.model, zone, &ss.inputs)?;
        if !table.has(&z.measured) {
            bail!("{file}: no column `{}`, which zone `{zone}` of {} measures: a model from another data set", z.measured, args.model.display());
        }
        let y = table.column(&z.measured)?;
        check_measured(&table, &z.measured, &y[validate.clone()])?;
        let v = validation::scores(
            ss,
            &attempt.noise.identified(),
            &attempt.holds(),
            ts,
            &u,
            &y,
            train.clone(),
            validate.clone(),
        )
        .map_err(|e| anyhow!("{}: zone `{zone}`: {e}", args.model.display()))?;
        reports.insert(zone.clone(), report(&attempt.structure, &v));
        series.push((zone.clone(), y[validate.clone()].to_vec(), v));
    }
    if !args.quiet {
        if args.in_sample {
            println!("in-sample: every score below is taken on the model's own training window");
        }
        print_table(&reports);
    }
    if let Some(out) = &args.out {
        let staged = crate::outputs::OutDir::begin(out)?;
        let dir = staged.path();
        let times: Vec<f64> = table.time[validate.clone()]
            .iter()
            .map(|t| (t - table.time[validate.start]) / 3600.0)
            .collect();
        for (zone, measured, v) in &series {
            let stem = crate::outputs::file_stem(zone);
            plots::simulation(
                &dir.join(format!("{stem}_simulation.svg")),
                zone,
                &times,
                measured,
                &v.simulated,
            )?;
            plots::autocorrelation(
                &dir.join(format!("{stem}_acf.svg")),
                zone,
                &reports[zone].acf,
                reports[zone].acf_band,
            )?;
            plots::periodogram(
                &dir.join(format!("{stem}_cpgram.svg")),
                zone,
                &diagnostics::cumulated_periodogram(&v.one_step_residuals),
            )?;
        }
        let bars: Vec<(String, Scores)> = series
            .iter()
            .map(|(z, _, v)| (z.clone(), v.scores))
            .collect();
        plots::rmse_bars(&dir.join("rmse.svg"), &bars)?;
        let report = Report {
            model: args.model.display().to_string(),
            data: args.data.display().to_string(),
            train: model.train,
            validate: Window {
                from: table.time[validate.start],
                to: table.time[validate.end - 1] + ts,
            },
            in_sample: args.in_sample,
            zones: reports.clone(),
        };
        modelfile::write_atomic(&dir.join("validate.json"), &report)?;
        let mut html =
            crate::report::Html::new(&format!("fsid validate: {}", args.model.display()));
        html.paragraph(&format!(
            "Model {}, data {}.",
            args.model.display(),
            args.data.display()
        ));
        crate::report::validate_section(&mut html, dir, &reports)?;
        html.write(&dir.join("report.html"))?;
        staged.finish()?;
        if !args.quiet {
            println!(
                "wrote {} and report.html",
                out.join("validate.json").display()
            );
        }
    }
    Ok(reports)
}

pub fn read_model(path: &Path) -> Result<ModelFile> {
    let name = path.display();
    let text = std::fs::read_to_string(path).with_context(|| format!("{name}: cannot read"))?;
    let not_ours = |e: serde_json::Error| {
        anyhow!("{name}: not an fsid model file ({e}); make one with `fsid fit`")
    };
    let value: serde_json::Value = serde_json::from_str(&text).map_err(not_ours)?;
    if let Some(format) = value.get("format").and_then(serde_json::Value::as_u64) {
        if format > u64::from(crate::modelfile::FORMAT) {
            bail!(
                "{name}: model.json format {format}, written by a newer fsid (this one reads formats 1 to {}): update fsid",
                crate::modelfile::FORMAT
            );
        }
    }
    let model: ModelFile = serde_json::from_value(value).map_err(not_ours)?;
    for (zone, z) in &model.zones {
        let Some(a) = z.attempts.iter().find(|a| a.structure == z.chosen) else {
            bail!(
                "{name}: zone `{zone}` chose `{}`, which is not among its attempts",
                z.chosen
            );
        };
        check_attempt(a)
            .map_err(|e| anyhow!("{name}: zone `{zone}`, structure `{}`: {e}", a.structure))?;
    }
    if model.zones.is_empty() {
        bail!("{name}: the model has no zones");
    }
    if !(model.sampling_time.is_finite() && model.sampling_time > 0.0) {
        bail!(
            "{name}: sampling_time must be a positive number of seconds, not {}",
            model.sampling_time
        );
    }
    if let Some(agg) = &model.aggregate {
        check_aggregate(agg).map_err(|e| anyhow!("{name}: aggregate: {e}"))?;
    }
    Ok(model)
}

/// A hand-edited or damaged model must fail here with a line, not in the numerics.
fn check_attempt(a: &crate::modelfile::Attempt) -> Result<()> {
    let ss = &a.state_space;
    check_shapes(ss)?;
    let n = ss.n_states();
    let noise = &a.noise;
    if noise.process_covariance.shape() != (n, n)
        || noise.p0.shape() != (n, n)
        || noise.x0.len() != n
    {
        bail!("the noise terms do not match its {n} states");
    }
    if ss.n_outputs() != 1 {
        bail!("a zone model has one output, this one {}", ss.n_outputs());
    }
    if !(noise.measurement_variance.is_finite() && noise.measurement_variance > 0.0) {
        bail!(
            "measurement_variance must be positive, not {}",
            noise.measurement_variance
        );
    }
    check_state_space(ss)?;
    covariance("noise.process_covariance", &noise.process_covariance, n)?;
    covariance("noise.p0", &noise.p0, n)?;
    finite_vector("noise.x0", &noise.x0)
}

/// The controller model: consistent shapes, finite entries, covariances
/// positive semidefinite, as the observer and the LP need them.
fn check_aggregate(agg: &crate::modelfile::Aggregate) -> Result<()> {
    let ss = &agg.state_space;
    check_shapes(ss)?;
    check_state_space(ss)?;
    let (n, m, p) = (ss.n_states(), ss.n_inputs(), ss.n_outputs());
    if agg.n_states != n || agg.x0.len() != n {
        bail!("n_states and x0 do not match its {n} states");
    }
    let d = &agg.discrete;
    if d.a.shape() != (n, n) || d.b.shape() != (n, m) {
        bail!("discrete.a and discrete.b must be {n}x{n} and {n}x{m}");
    }
    if !(d.ts.is_finite() && d.ts > 0.0) {
        bail!("discrete.ts must be positive, not {}", d.ts);
    }
    finite_matrix("discrete.a", &d.a)?;
    finite_matrix("discrete.b", &d.b)?;
    covariance("discrete.process_covariance", &d.process_covariance, n)?;
    covariance("process_covariance", &agg.process_covariance, n)?;
    covariance("measurement_covariance", &agg.measurement_covariance, p)?;
    if agg
        .measurement_covariance
        .diagonal()
        .iter()
        .any(|v| *v <= 0.0)
    {
        bail!("measurement_covariance: every output needs a positive variance");
    }
    covariance("p0", &agg.p0, n)?;
    finite_vector("x0", &agg.x0)
}

/// Finite entries, and no growing mode: an RC network always leaks its heat.
/// The matrices' shapes agree with each other and with the names, as
/// `StateSpace::new` requires (serde fills the fields without it).
fn check_shapes(ss: &identify::StateSpace) -> Result<()> {
    identify::StateSpace::new(
        ss.a.clone(),
        ss.b.clone(),
        ss.c.clone(),
        ss.d.clone(),
        ss.states.clone(),
        ss.inputs.clone(),
        ss.outputs.clone(),
    )?;
    Ok(())
}

fn check_state_space(ss: &identify::StateSpace) -> Result<()> {
    if ss.n_states() == 0 {
        bail!("state_space has no states");
    }
    for (what, m) in [("A", &ss.a), ("B", &ss.b), ("C", &ss.c), ("D", &ss.d)] {
        finite_matrix(&format!("state_space {what}"), m)?;
    }
    if let Some(l) = ss.a.complex_eigenvalues().iter().find(|l| l.re > 0.0) {
        bail!(
            "state_space A has an eigenvalue {:.3e} with a positive real part: the model is unstable, no RC network is",
            l.re
        );
    }
    Ok(())
}

/// Finite entries no larger than [`crate::table::LARGEST`] squared: a model's
/// rates, gains and covariances are far smaller, and past it products overflow.
fn finite_matrix(what: &str, m: &nalgebra::DMatrix<f64>) -> Result<()> {
    finite_vector(what, m.as_slice())
}

fn finite_vector(what: &str, v: &[f64]) -> Result<()> {
    let limit = crate::table::LARGEST * crate::table::LARGEST;
    match v.iter().find(|x| !(x.is_finite() && x.abs() <= limit)) {
        Some(x) => bail!("{what}: entry {x:e} is not a usable number"),
        None => Ok(()),
    }
}

/// A covariance: `n x n`, finite, symmetric and positive semidefinite.
fn covariance(what: &str, m: &nalgebra::DMatrix<f64>, n: usize) -> Result<()> {
    if m.shape() != (n, n) {
        bail!("{what} must be {n}x{n}, not {}x{}", m.nrows(), m.ncols());
    }
    finite_matrix(what, m)?;
    let scale = m.amax().max(f64::MIN_POSITIVE);
    if (m - m.transpose()).amax() > 1e-9 * scale {
        bail!("{what} is not symmetric");
    }
    let lowest = m.clone().symmetric_eigenvalues().min();
    if lowest < -1e-9 * scale {
        bail!("{what} is not positive semidefinite (an eigenvalue {lowest:e}): variances cannot be negative");
    }
    Ok(())
}

/// `--from`/`--to`, or the model's own validation window; never overlapping
/// training. With `--in-sample`, the training window itself.
fn validation_rows(
    table: &Table,
    model: &ModelFile,
    args: &ValidateArgs,
    train: &Range<usize>,
) -> Result<Range<usize>> {
    let file = table.path.display();
    let given = args.from.is_some() || args.to.is_some();
    if args.in_sample {
        if given {
            bail!("--in-sample scores the training window: it takes no --from/--to");
        }
        return Ok(train.clone());
    }
    let rows = if given {
        let spec = format!(
            "{}..{}",
            args.from.clone().unwrap_or_default(),
            args.to.clone().unwrap_or_default()
        );
        table.window(&spec, "--from/--to")?
    } else {
        let Some(v) = model.validate else {
            bail!(
                "{}: fitted on the whole record (--validate none): give a window with --from/--to, or score the training data with --in-sample",
                args.model.display()
            );
        };
        table.rows_between(v.from, v.to).ok_or_else(|| {
            anyhow!("{file}: holds none of the validation window of {} ({} to {}); give one with --from/--to", args.model.display(), table.show_time(v.from), table.show_time(v.to))
        })?
    };
    table.check_apart(&rows, train, "the model's training window")?;
    Ok(rows)
}

/// The fewest measured samples a validation window may hold: the residual
/// autocorrelation is drawn over [`ACF_LAGS`] lags and needs more samples than lags.
pub const MIN_VALIDATION_SAMPLES: usize = ACF_LAGS + 1;

/// Enough measurements in the validation window for the scores to mean something.
fn check_measured(table: &Table, column: &str, window: &[f64]) -> Result<()> {
    let measured = window.iter().filter(|v| v.is_finite()).count();
    if measured < MIN_VALIDATION_SAMPLES {
        bail!(
            "{}: column `{column}`: {measured} measured samples in the validation window ({} rows), at least {MIN_VALIDATION_SAMPLES} needed; give a longer window with --from/--to",
            table.path.display(),
            window.len()
        );
    }
    Ok(())
}

/// The inputs a zone model takes, as columns of the data file.
fn inputs(table: &Table, model: &Path, zone: &str, names: &[String]) -> Result<DMatrix<f64>> {
    let file = table.path.display();
    let mut u = DMatrix::zeros(names.len(), table.len());
    for (i, name) in names.iter().enumerate() {
        if !table.has(name) {
            bail!("{file}: no column `{name}`, which zone `{zone}` of {} takes as input: a model from another data set", model.display());
        }
        let v = table.column(name)?;
        if let Some(row) = v.iter().position(|x| !x.is_finite()) {
            bail!("{file}: column `{name}`, row {}: missing value in an input; inputs must be complete", row + 1);
        }
        u.row_mut(i).copy_from_slice(&v);
    }
    Ok(u)
}

fn report(structure: &str, v: &Validation) -> ZoneReport {
    let e = &v.one_step_residuals;
    let (statistic, p_value) = diagnostics::ljung_box_test(e, LJUNG_BOX_LAGS);
    ZoneReport {
        structure: structure.to_string(),
        rmse_sim_train: v.scores.rmse_sim_train,
        rmse_sim_validation: v.scores.rmse_sim_validation,
        rmse_one_step: v.scores.rmse_one_step,
        rmse_kalman_updated: v.scores.rmse_kalman_updated,
        acf: diagnostics::autocorrelation(e, ACF_LAGS),
        acf_band: diagnostics::acf_band(e.iter().filter(|x| x.is_finite()).count()),
        ljung_box: LjungBox {
            lags: LJUNG_BOX_LAGS,
            statistic,
            p_value,
        },
        ncpbes: diagnostics::cumulated_periodogram(e).ncpbes,
    }
}

fn print_table(reports: &BTreeMap<String, ZoneReport>) {
    println!(
        "{:<12} {:<9} {:>10} {:>10} {:>10} {:>10} {:>10} {:>8}",
        "zone", "structure", "sim train", "sim val", "1-step", "updated", "LB p", "nCPBES"
    );
    let mut degenerate = false;
    for (zone, r) in reports {
        let updated = if r.rmse_kalman_updated < DEGENERATE {
            degenerate = true;
            "none (!)".to_string()
        } else {
            format!("{:.4}", r.rmse_kalman_updated)
        };
        println!(
            "{:<12} {:<9} {:>10.4} {:>10.4} {:>10.4} {:>10} {:>10.3} {:>8.4}",
            zone,
            r.structure,
            r.rmse_sim_train,
            r.rmse_sim_validation,
            r.rmse_one_step,
            updated,
            r.ljung_box.p_value,
            r.ncpbes
        );
    }
    if degenerate {
        println!("(!) the measurement noise was estimated at (nearly) zero: the filter copies every measurement, so its updated output has no error to show; refit, or read the one-step RMSE");
    }
    println!("RMSE in K. 1-step and updated on the validation window; LB p: Ljung-Box test of the one-step residuals over {LJUNG_BOX_LAGS} lags (small: not white)");
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use proptest::prelude::*;

    const MODEL: &str = include_str!("../tests/data/bad/model.json");

    /// `f` run on a thread that must finish within `seconds`: a hang fails the test.
    pub fn within<T: Send + 'static>(seconds: u64, f: impl FnOnce() -> T + Send + 'static) -> T {
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let _ = tx.send(f());
        });
        rx.recv_timeout(std::time::Duration::from_secs(seconds))
            .expect("finished in time (no hang) and without a panic")
    }

    fn read_text(text: String) -> Result<ModelFile> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("model.json");
        std::fs::write(&path, text).unwrap();
        read_model(&path)
    }

    /// Every number of the model file, by JSON pointer.
    fn numbers(v: &serde_json::Value, at: String, out: &mut Vec<String>) {
        match v {
            serde_json::Value::Number(_) => out.push(at),
            serde_json::Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    numbers(x, format!("{at}/{i}"), out);
                }
            }
            serde_json::Value::Object(m) => {
                for (k, x) in m {
                    numbers(
                        x,
                        format!("{at}/{}", k.replace('~', "~0").replace('/', "~1")),
                        out,
                    );
                }
            }
            _ => {}
        }
    }

    /// The chosen models of a loaded file scored on a synthetic record: every
    /// score finite, or an error.
    fn scores_are_finite_or_refused(model: &ModelFile) -> bool {
        let n = 200;
        model.zones.values().all(|z| {
            let a = z.chosen_attempt();
            let ss = &a.state_space;
            let u = DMatrix::from_fn(ss.n_inputs(), n, |i, k| ((i + k) % 7) as f64);
            let y: Vec<f64> = (0..n).map(|k| 20.0 + (k as f64 / 9.0).sin()).collect();
            match validation::scores(
                ss,
                &a.noise.identified(),
                &a.holds(),
                model.sampling_time,
                &u,
                &y,
                0..100,
                100..n,
            ) {
                Err(_) => true,
                Ok(v) => {
                    let s = v.scores;
                    [
                        s.rmse_sim_train,
                        s.rmse_sim_validation,
                        s.rmse_one_step,
                        s.rmse_kalman_updated,
                    ]
                    .iter()
                    .all(|x| x.is_finite())
                }
            }
        })
    }

    #[test]
    fn the_fixture_loads_and_scores() {
        let model = read_text(MODEL.to_string()).unwrap();
        assert!(scores_are_finite_or_refused(&model));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        /// Arbitrary bytes: an error, never a panic or a hang.
        #[test]
        fn arbitrary_bytes_are_an_error(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
            let text = String::from_utf8_lossy(&bytes).into_owned();
            prop_assert!(within(10, move || read_text(text).is_err()));
        }

        /// One number of a real model set to anything: refused on load, or a
        /// model whose scores are finite (or whose filter says why not).
        #[test]
        fn any_number_anywhere_is_refused_or_harmless(
            pick in any::<prop::sample::Index>(),
            value in prop_oneof![
                Just(0.0), Just(-1.0), Just(1e308), Just(-1e308), Just(1e-300),
                any::<f64>().prop_filter("JSON holds finite numbers", |v| v.is_finite()),
            ],
        ) {
            let mut json: serde_json::Value = serde_json::from_str(MODEL).unwrap();
            let mut all = Vec::new();
            numbers(&json, String::new(), &mut all);
            let at = &all[pick.index(all.len())];
            if let Some(target) = json.pointer_mut(at) {
                *target = serde_json::json!(value);
            }
            let text = json.to_string();
            let ok = within(20, move || match read_text(text) {
                Err(_) => true,
                Ok(model) => scores_are_finite_or_refused(&model),
            });
            prop_assert!(ok, "{} = {}", at, value);
        }
    }
}
