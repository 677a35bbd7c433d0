//! `fsid fleet fit INPUT --out models.parquet`: every building of a folder
//! (one CSV or Parquet file each, named by its file stem) or of one
//! long-format Parquet file (a `building` column), fitted with the same
//! options as `fsid fit` by [`identify::fleet`] on every core, into one
//! Parquet table of one row per building and zone. A building that fails
//! gets its error in its row. The table is written atomically, again every
//! [`CHECKPOINT`] while the fleet runs, so a rerun after an interruption
//! skips the buildings already fitted (failed ones are tried again).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use anyhow::{anyhow, bail, Context, Result};
use identify::building::Select;
use identify::fleet::{self, BuildingResult, FleetProgress, Loaded, Row};
use indicatif::{ProgressBar, ProgressStyle};
use polars::prelude::*;

use crate::fit::{self, FitArgs};
use crate::table::{is_parquet, Table};

/// How often the table is rewritten while the fleet runs.
const CHECKPOINT: Duration = Duration::from_secs(30);

pub struct FleetArgs {
    pub input: PathBuf,
    pub building_column: String,
    pub out: PathBuf,
    /// The fit's options; `data` unused.
    pub fit: FitArgs,
}

/// Where one building's data is.
enum Source {
    File(PathBuf),
    /// Its rows of a long-format file, the building column dropped.
    Frame(DataFrame),
}

pub fn run(args: FleetArgs) -> Result<()> {
    let whole = args.fit.validate.as_deref() == Some("none");
    Select::resolve(args.fit.select, whole).map_err(|e| anyhow!(e.line("")))?;
    crate::fit::options(&args.fit)
        .validate()
        .map_err(|e| crate::args::setting(&e))?;
    let buildings = buildings(&args)?;
    let previous = previous_rows(&args.out)?;
    // A building whose file is gone since the earlier run is gone from the table.
    let done: BTreeSet<&str> = previous
        .iter()
        .filter(|r| r.error.is_empty() && buildings.contains_key(&r.building))
        .map(|r| r.building.as_str())
        .collect();
    let kept: Vec<Row> = previous
        .iter()
        .filter(|r| done.contains(r.building.as_str()))
        .cloned()
        .collect();
    let todo: Vec<String> = buildings
        .keys()
        .filter(|b| !done.contains(b.as_str()))
        .cloned()
        .collect();
    if !args.fit.quiet && !done.is_empty() {
        eprintln!(
            "{}: {} buildings already fitted, {} to go",
            args.out.display(),
            done.len(),
            todo.len()
        );
    }
    let progress = Progress::new(&args, todo.len(), kept);
    let load = |name: &str| load(&buildings[name], name, &args.input, &args.fit);
    let options = fit::options(&args.fit).networks(fit::user_networks(&args.fit.structure_files)?);
    let results = fleet::fit_fleet(&todo, load, &options, &progress);
    progress.bar.finish_and_clear();
    let rows = progress.rows.into_inner().expect("no panic holds it");
    write_rows(&args.out, &rows)?;
    if !args.fit.quiet {
        summary(&results, &args.out);
    }
    every_building_failed(&results, done.len(), &args.out)
}

/// A fleet whose every building failed, those of earlier runs included
/// (`kept` of them fitted), is a failed run (exit 1), its table written all
/// the same: each row holds its building's error. A rerun that retries only
/// the buildings that failed before is no failure while the others stand.
fn every_building_failed(results: &[BuildingResult], kept: usize, out: &Path) -> Result<()> {
    let first = results.iter().find_map(|r| r.outcome.as_ref().err());
    match first {
        Some(e) if kept == 0 && results.iter().all(|r| r.outcome.is_err()) => bail!(
            "{}: every one of the {} buildings failed (each row holds its error); the first: {e}",
            out.display(),
            results.len()
        ),
        _ => Ok(()),
    }
}

fn summary(results: &[BuildingResult], out: &Path) {
    let failed = results.iter().filter(|r| r.outcome.is_err()).count();
    let seconds: f64 = results.iter().map(|r| r.seconds).sum();
    println!(
        "{} buildings fitted, {failed} failed (their error is in the `error` column); {:.2} s of fitting per building; wrote {}",
        results.len() - failed,
        seconds / results.len().max(1) as f64,
        out.display()
    );
}

/// The fleet's buildings by name: the files of a folder, or the groups of a long file.
fn buildings(args: &FleetArgs) -> Result<BTreeMap<String, Source>> {
    let input = &args.input;
    let name = input.display();
    if input.is_dir() {
        let mut out = BTreeMap::new();
        let entries = std::fs::read_dir(input).with_context(|| format!("{name}: cannot list"))?;
        for entry in entries {
            let path = entry
                .with_context(|| format!("{name}: cannot list"))?
                .path();
            let data = path.extension().is_some_and(|e| {
                e.eq_ignore_ascii_case("csv") || e.eq_ignore_ascii_case("parquet")
            });
            // A folder, FIFO or dangling link named `*.csv` is kept: its
            // building's row then says what it is, rather than nothing.
            if !data || same_file(&path, &args.out) {
                continue;
            }
            let stem = path
                .file_stem()
                .map(|s| s.to_string_lossy().to_string())
                .unwrap_or_default();
            if let Some(Source::File(other)) = out.insert(stem.clone(), Source::File(path.clone()))
            {
                bail!(
                    "{name}: {} and {} are both building `{stem}`: keep one",
                    other.display(),
                    path.display()
                );
            }
        }
        if out.is_empty() {
            bail!("{name}: no .csv or .parquet file in the folder");
        }
        return Ok(out);
    }
    if !input.is_file() {
        bail!("{name}: no such file or folder");
    }
    if !is_parquet(input) {
        bail!(
            "{name}: a fleet is a folder of data files or one long-format Parquet file (.parquet)"
        );
    }
    long_format(input, &args.building_column)
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// The buildings of a long-format Parquet file, split on `column`.
fn long_format(path: &Path, column: &str) -> Result<BTreeMap<String, Source>> {
    let name = path.display();
    let file = std::fs::File::open(path).with_context(|| format!("{name}: cannot open"))?;
    let df = ParquetReader::new(file)
        .finish()
        .map_err(|e| anyhow!("{name}: not a readable Parquet file: {e}"))?;
    if !df.columns().iter().any(|c| c.name() == column) {
        bail!("{name}: no building column `{column}` (name it with --building-column)");
    }
    let ids = df
        .column(column)?
        .cast(&DataType::String)
        .map_err(|e| anyhow!("{name}: column `{column}`: {e}"))?;
    let ids = ids.str()?;
    if let Some(row) = ids.iter().position(|v| v.is_none()) {
        bail!(
            "{name}: column `{column}`, row {}: no building named",
            row + 1
        );
    }
    let mut groups: BTreeMap<String, Vec<IdxSize>> = BTreeMap::new();
    for (row, id) in ids.iter().enumerate() {
        let id = id.expect("checked above").to_string();
        groups.entry(id).or_default().push(row as IdxSize);
    }
    let rest = df.drop(column)?;
    groups
        .into_iter()
        .map(|(id, rows)| {
            let idx = IdxCa::from_vec("rows".into(), rows);
            Ok((id, Source::Frame(rest.take(&idx)?)))
        })
        .collect()
}

/// One building read and made ready as `fsid fit` would read it.
fn load(source: &Source, name: &str, input: &Path, fit: &FitArgs) -> Result<Loaded<Table>, String> {
    let read = || -> Result<Loaded<Table>> {
        let mut table = match source {
            Source::File(path) => Table::read(path, &fit.read)?,
            Source::Frame(df) => {
                Table::from_frame(&input.join(format!("[{name}]")), df, &fit.read)?
            }
        };
        fit::in_seconds(&mut table, fit.time_unit)?;
        let ts = table.sampling_time()?;
        let windows = fit::windows_of(&table, fit)?;
        Ok(Loaded {
            source: table.path.display().to_string(),
            data: table,
            ts,
            windows,
        })
    };
    read().map_err(|e| format!("{e:#}"))
}

/// Rows gathered as buildings finish, the bar moved, the table checkpointed.
struct Progress<'a> {
    bar: ProgressBar,
    rows: Mutex<Vec<Row>>,
    last: Mutex<Instant>,
    out: &'a Path,
}

impl<'a> Progress<'a> {
    fn new(args: &'a FleetArgs, n: usize, kept: Vec<Row>) -> Self {
        let bar = if args.fit.quiet {
            ProgressBar::hidden()
        } else {
            ProgressBar::new(n as u64)
        };
        bar.set_style(
            ProgressStyle::with_template(
                "{spinner} fitting [{bar:30}] {pos}/{len} buildings, {per_sec}, ETA {eta} {msg}",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        Progress {
            bar,
            rows: Mutex::new(kept),
            last: Mutex::new(Instant::now()),
            out: &args.out,
        }
    }
}

impl FleetProgress for Progress<'_> {
    fn finished(&self, result: &BuildingResult) {
        self.bar.set_message(result.building.clone());
        self.bar.inc(1);
        let mut rows = self.rows.lock().expect("no panic holds it");
        rows.extend(fleet::rows(result));
        let mut last = self.last.lock().expect("no panic holds it");
        if last.elapsed() >= CHECKPOINT {
            // A failed checkpoint is not the fleet's failure: the final write reports.
            if let Err(e) = write_rows(self.out, &rows) {
                self.bar.suspend(|| eprintln!("warning: checkpoint: {e:#}"));
            }
            *last = Instant::now();
        }
    }
}

/// The fixed columns of the table; then `<parameter>` and `<parameter>_se` for every parameter.
const TEXT: [&str; 5] = ["building", "zone", "structure", "flags", "error"];
const NUMBERS: [&str; 7] = [
    "log_likelihood",
    "aic",
    "bic",
    "rmse_sim_validation",
    "rmse_one_step",
    "ncpbes",
    "seconds",
];

fn numbers_of(r: &Row) -> [f64; 7] {
    [
        r.log_likelihood,
        r.aic,
        r.bic,
        r.rmse_sim_validation,
        r.rmse_one_step,
        r.ncpbes,
        r.seconds,
    ]
}

fn texts_of(r: &Row) -> [&str; 5] {
    [&r.building, &r.zone, &r.structure, &r.flags, &r.error]
}

/// The rows as a Parquet table in building and zone order, written whole or not at all.
fn write_rows(path: &Path, rows: &[Row]) -> Result<()> {
    let mut rows = rows.to_vec();
    rows.sort_by(|a, b| (&a.building, &a.zone).cmp(&(&b.building, &b.zone)));
    let rows = rows.as_slice();
    let mut columns: Vec<Column> = Vec::new();
    for (j, name) in TEXT.iter().enumerate() {
        let v: Vec<&str> = rows.iter().map(|r| texts_of(r)[j]).collect();
        columns.push(Column::new((*name).into(), v));
    }
    for (j, name) in NUMBERS.iter().enumerate() {
        let v: Vec<f64> = rows.iter().map(|r| numbers_of(r)[j]).collect();
        columns.push(Column::new((*name).into(), v));
    }
    for p in fleet::parameter_names(rows) {
        let (value, se): (Vec<f64>, Vec<f64>) = rows
            .iter()
            .map(|r| {
                r.parameters
                    .iter()
                    .find(|(n, _, _)| *n == p)
                    .map_or((f64::NAN, f64::NAN), |(_, v, s)| (*v, *s))
            })
            .unzip();
        columns.push(Column::new(p.as_str().into(), value));
        columns.push(Column::new(format!("{p}_se").into(), se));
    }
    let mut df = DataFrame::new(rows.len(), columns)?;
    let mut bytes = Vec::new();
    ParquetWriter::new(&mut bytes).finish(&mut df)?;
    crate::outputs::write_file_atomic(path, &bytes)
}

/// The rows of an earlier run's table, to resume it; none if there is no table yet.
fn previous_rows(path: &Path) -> Result<Vec<Row>> {
    if !path.is_file() {
        return Ok(Vec::new());
    }
    let name = path.display();
    let file = std::fs::File::open(path).with_context(|| format!("{name}: cannot open"))?;
    let df = ParquetReader::new(file).finish().map_err(|e| {
        anyhow!("{name}: not a fleet table to resume ({e}); remove it or choose another --out")
    })?;
    let not_ours = |what: &str| {
        anyhow!("{name}: not a fleet table to resume ({what}); remove it or choose another --out")
    };
    let text = |c: &str| -> Result<Vec<String>> {
        let col = df
            .column(c)
            .map_err(|_| not_ours(&format!("no column `{c}`")))?;
        let s = col.str().map_err(|_| not_ours(&format!("column `{c}`")))?;
        Ok(s.iter().map(|v| v.unwrap_or("").to_string()).collect())
    };
    let number = |c: &str| -> Result<Vec<f64>> {
        let col = df
            .column(c)
            .map_err(|_| not_ours(&format!("no column `{c}`")))?;
        let s = col.f64().map_err(|_| not_ours(&format!("column `{c}`")))?;
        Ok(s.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
    };
    let texts: Vec<Vec<String>> = TEXT.iter().map(|c| text(c)).collect::<Result<_>>()?;
    let nums: Vec<Vec<f64>> = NUMBERS.iter().map(|c| number(c)).collect::<Result<_>>()?;
    let params: Vec<(String, Vec<f64>, Vec<f64>)> = df
        .columns()
        .iter()
        .map(|c| c.name().to_string())
        .filter(|c| !TEXT.contains(&c.as_str()) && !NUMBERS.contains(&c.as_str()))
        .filter(|c| !c.ends_with("_se"))
        .map(|c| Ok((c.clone(), number(&c)?, number(&format!("{c}_se"))?)))
        .collect::<Result<_>>()?;
    Ok((0..df.height())
        .map(|i| Row {
            building: texts[0][i].clone(),
            zone: texts[1][i].clone(),
            structure: texts[2][i].clone(),
            flags: texts[3][i].clone(),
            error: texts[4][i].clone(),
            log_likelihood: nums[0][i],
            aic: nums[1][i],
            bic: nums[2][i],
            rmse_sim_validation: nums[3][i],
            rmse_one_step: nums[4][i],
            ncpbes: nums[5][i],
            seconds: nums[6][i],
            parameters: params
                .iter()
                .filter(|(_, v, _)| v[i].is_finite())
                .map(|(n, v, s)| (n.clone(), v[i], s[i]))
                .collect(),
        })
        .collect())
}
