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
use identify::validation::{Scores, Validation};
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
    /// `--report-week`: the first time of the week the report shows (a time
    /// of the data file); none: the first week of the validation window.
    pub report_week: Option<String>,
    pub quiet: bool,
}

/// An updated-output RMSE below this (K) means a measurement noise estimated at zero, not a good filter.
const DEGENERATE: f64 = 5e-5;

use fsid_app::validate::LJUNG_BOX_LAGS;

pub use crate::report::validation::{Truth, ZoneReport};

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
/// Scores every zone; with `--out`, writes validate.json, the plots and report.html.
pub fn run(args: ValidateArgs) -> Result<crate::report::validation::Validation> {
    let model = read_model(&args.model)?;
    let mut table = Table::read(&args.data, &args.read)?;
    crate::fit::in_seconds(&mut table, args.time_unit)?;
    let file = table.path.display().to_string();
    let ts = table.sampling_time()?;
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
    let model_name = args.model.display().to_string();
    let scored = fsid_app::validate::run(&fsid_app::validate::ValidateRequest {
        model: &model,
        model_name: &model_name,
        data: &table,
        ts,
        train: train.clone(),
        validate: validate.clone(),
    })
    .map_err(|e| anyhow!(e.line(&file, &model_name)))?;
    let mut reports = BTreeMap::new();
    let mut series = Vec::new();
    for (zone, z) in scored {
        reports.insert(zone.clone(), z.report);
        series.push((zone, z.measured, z.validation));
    }
    if !args.quiet {
        if args.in_sample {
            println!("in-sample: every score below is taken on the model's own training window");
        }
        print_table(&reports);
    }
    let shown = shown(&table, &args, validate.clone(), reports.clone(), &series)?;
    if let Some(out) = &args.out {
        let staged = crate::outputs::OutDir::begin(out)?;
        let dir = staged.path();
        for (zone, _, v) in &series {
            let stem = crate::outputs::file_stem(zone);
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
        shown.figures(dir)?;
        crate::report::fit_section(&mut html, &model);
        shown.section(&mut html, dir)?;
        crate::report::fit_details(&mut html, &model);
        html.write(&dir.join("report.html"))?;
        staged.finish()?;
        if !args.quiet {
            println!(
                "wrote {} and report.html",
                out.join("validate.json").display()
            );
        }
    }
    Ok(shown)
}

/// What the report shows of the validation window, and which week.
fn shown(
    table: &Table,
    args: &ValidateArgs,
    window: Range<usize>,
    zones: BTreeMap<String, ZoneReport>,
    series: &[(String, Vec<f64>, Validation)],
) -> Result<crate::report::validation::Validation> {
    let time = table.time[window].to_vec();
    let week = match &args.report_week {
        Some(spec) => {
            let t = crate::table::parse_time(spec, table.timestamps).ok_or_else(|| {
                crate::args::Usage(format!(
                    "--report-week `{spec}`: not a time of {} (seconds, or a timestamp when the file has them)",
                    args.data.display()
                ))
            })?;
            if !(time.first().is_some_and(|a| t >= *a) && time.last().is_some_and(|b| t <= *b)) {
                return Err(crate::args::Usage(format!(
                    "--report-week {spec}: not inside the validation window of {}",
                    args.data.display()
                ))
                .into());
            }
            t
        }
        None => time.first().copied().unwrap_or(0.0),
    };
    Ok(crate::report::validation::Validation {
        zones,
        clock: if table.timestamps {
            crate::calendar::Clock::epoch()
        } else {
            crate::calendar::Clock::year_seconds()
        },
        time,
        series: series
            .iter()
            .map(
                |(zone, measured, v)| crate::report::validation::ZoneSeries {
                    zone: zone.clone(),
                    measured: measured.clone(),
                    simulated: v.simulated.clone(),
                },
            )
            .collect(),
        week,
    })
}

pub fn read_model(path: &Path) -> Result<ModelFile> {
    let name = path.display();
    let text = std::fs::read_to_string(path).with_context(|| format!("{name}: cannot read"))?;
    ModelFile::from_json(&text).map_err(|e| anyhow!("{name}: {e}"))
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
    print_against_truth(reports);
}

/// The observer against the noise-free temperature, for the zones whose data hold it.
fn print_against_truth(reports: &BTreeMap<String, ZoneReport>) {
    let rows: Vec<(&String, &Truth)> = reports
        .iter()
        .filter_map(|(z, r)| r.against_truth.as_ref().map(|t| (z, t)))
        .collect();
    if rows.is_empty() {
        return;
    }
    println!("against the noise-free temperature (Ttrue_<zone>), validation window:");
    println!("{:<12} {:>10} {:>10}", "zone", "updated", "measured");
    for (zone, t) in rows {
        println!(
            "{:<12} {:>10.4} {:>10.4}",
            zone, t.scores.rmse_kalman_updated, t.scores.rmse_measured
        );
    }
    println!("RMSE in K: the Kalman-updated output, and the measurement itself (the noise drawn)");
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use identify::validation;
    use nalgebra::DMatrix;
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
