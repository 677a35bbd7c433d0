//! Time-series tables in, as users have them: CSV (any delimiter) or Parquet,
//! a time column in seconds or ISO 8601 timestamps, columns renamed and scaled
//! on the way in. Every defect is reported with the file, the column and the
//! row (1-based data rows, header excluded), so the user can find it.
//!
//! polars lives here and nowhere else: the library crates take plain vectors.

use std::ops::Range;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use chrono::{DateTime, NaiveDateTime};
use polars::prelude::*;

/// How to read a file: `--delimiter`, `--time`, `--rename`, `--scale`.
#[derive(Debug, Clone, Default)]
pub struct ReadOptions {
    pub delimiter: Option<u8>,
    /// The name of the time column in the file; default `time`.
    pub time: Option<String>,
    /// `(old, new)` column renames, applied first.
    pub renames: Vec<(String, String)>,
    /// `(column, factor)` multiplications of the renamed columns.
    pub scales: Vec<(String, f64)>,
}

/// A table read from a file: time in seconds and named columns, parsed to
/// numbers when first asked for (a column nobody uses may hold anything).
pub struct Table {
    pub path: PathBuf,
    /// Seconds; since the Unix epoch when the file had timestamps.
    pub time: Vec<f64>,
    /// Whether `time` came from timestamps.
    pub timestamps: bool,
    columns: Vec<(String, Column)>,
    scales: Vec<(String, f64)>,
}

impl Table {
    pub fn read(path: &Path, options: &ReadOptions) -> Result<Table> {
        let name = path.display();
        if !path.is_file() {
            bail!("{name}: no such file");
        }
        let is_parquet = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("parquet"));
        let df = if is_parquet {
            let file = std::fs::File::open(path).with_context(|| format!("{name}: cannot open"))?;
            ParquetReader::new(file)
                .finish()
                .map_err(|e| anyhow!("{name}: not a readable Parquet file: {e}"))?
        } else {
            read_csv_as_text(path, options.delimiter)?
        };
        let time_name = options.time.clone().unwrap_or_else(|| "time".into());
        let mut time = None;
        let mut columns = Vec::new();
        for col in df.columns() {
            let original = col.name().to_string();
            let renamed = options
                .renames
                .iter()
                .find(|(old, _)| *old == original)
                .map_or(original.clone(), |(_, new)| new.clone());
            if original == time_name || renamed == "time" {
                time = Some(time_column(path, &original, col)?);
            } else {
                columns.push((renamed, col.clone()));
            }
        }
        let (time, timestamps) = time.ok_or_else(|| {
            anyhow!("{name}: no time column `{time_name}`: name it `time` or pass --time COLUMN")
        })?;
        check_time(path, &time)?;
        let table = Table {
            path: path.to_path_buf(),
            time,
            timestamps,
            columns,
            scales: options.scales.clone(),
        };
        for (column, _) in &options.scales {
            if !table.has(column) {
                bail!("{name}: --scale names column `{column}`, which the file does not have (after renames)");
            }
        }
        Ok(table)
    }

    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.columns.iter().map(|(n, _)| n.as_str())
    }

    pub fn has(&self, name: &str) -> bool {
        self.columns.iter().any(|(n, _)| n == name)
    }

    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Column `name` as numbers (empty cells and `NaN`/`NA` are NaN), scaled as asked.
    pub fn column(&self, name: &str) -> Result<Vec<f64>> {
        let file = self.path.display();
        let (_, col) = self
            .columns
            .iter()
            .find(|(n, _)| n == name)
            .ok_or_else(|| anyhow!("{file}: missing column `{name}`"))?;
        let mut values = numbers(&self.path, name, col)?;
        for (column, factor) in &self.scales {
            if column == name {
                values.iter_mut().for_each(|v| *v *= factor);
            }
        }
        Ok(values)
    }

    /// The rows of a window `FROM..TO` given with `flag` (either end may be open):
    /// seconds of the time column, or timestamps when the file has them.
    pub fn window(&self, spec: &str, flag: &str) -> Result<Range<usize>> {
        let file = self.path.display();
        let (from, to) = spec.split_once("..").ok_or_else(|| {
            anyhow!(
                "{flag} `{spec}`: expected FROM..TO, such as 0..1209600 or 2021-11-22..2021-12-06"
            )
        })?;
        let bound = |s: &str, open: f64| -> Result<f64> {
            if s.trim().is_empty() {
                return Ok(open);
            }
            parse_time(s, self.timestamps).ok_or_else(|| {
                anyhow!("{flag} `{spec}`: `{s}` is not a time of this file (seconds, or a timestamp when the file has them)")
            })
        };
        let (t0, t1) = (bound(from, f64::NEG_INFINITY)?, bound(to, f64::INFINITY)?);
        self.rows_between(t0, t1).ok_or_else(|| {
            anyhow!(
                "{file}: {flag} `{spec}` holds no rows: the data runs from {} to {}",
                self.show_time(self.time[0]),
                self.show_time(self.time[self.len() - 1])
            )
        })
    }

    /// The rows with `t0 <= time < t1`, if there are any.
    pub fn rows_between(&self, t0: f64, t1: f64) -> Option<Range<usize>> {
        let start = self.time.partition_point(|&t| t < t0);
        let end = self.time.partition_point(|&t| t < t1);
        (start < end).then_some(start..end)
    }

    /// Refuse a validation window that overlaps the training window: the
    /// validation must be on data the fit has not seen. `training` names it in
    /// the message ("the training window", "the model's training window").
    pub fn check_apart(
        &self,
        validation: &Range<usize>,
        train: &Range<usize>,
        training: &str,
    ) -> Result<()> {
        if validation.start < train.end && train.start < validation.end {
            bail!(
                "{}: the validation window ({} to {}) overlaps {training} ({} to {}): validate on data the fit has not seen",
                self.path.display(),
                self.show_time(self.time[validation.start]),
                self.show_time(self.time[validation.end - 1]),
                self.show_time(self.time[train.start]),
                self.show_time(self.time[train.end - 1])
            );
        }
        Ok(())
    }

    /// A time as the file wrote it: a timestamp or seconds.
    pub fn show_time(&self, t: f64) -> String {
        if self.timestamps {
            DateTime::from_timestamp_millis((t * 1e3) as i64)
                .map_or(t.to_string(), |d| d.format("%Y-%m-%d %H:%M:%S").to_string())
        } else {
            t.to_string()
        }
    }

    /// The sampling time, if the samples are regular (within 1 % of the median step).
    pub fn sampling_time(&self) -> Result<f64> {
        let file = self.path.display();
        if self.time.len() < 2 {
            bail!("{file}: {} rows: too little data", self.time.len());
        }
        let mut steps: Vec<f64> = self.time.windows(2).map(|w| w[1] - w[0]).collect();
        let mut sorted = steps.clone();
        sorted.sort_by(f64::total_cmp);
        let ts = sorted[sorted.len() / 2];
        if let Some(k) = steps.iter_mut().position(|s| (*s - ts).abs() > 0.01 * ts) {
            bail!(
                "{file}: row {}: irregular sampling: {} s since the previous row, but the usual step is {ts} s; resample the file to a fixed step (fsid needs regular samples)",
                k + 2,
                steps[k]
            );
        }
        Ok(ts)
    }
}

/// Columns of numbers, written whole or not at all: Parquet where the name
/// ends in `.parquet`, else CSV (polars writes each float's shortest exact form).
pub fn write_numbers(path: &Path, names: &[String], rows: &[Vec<f64>]) -> Result<()> {
    let columns: Vec<Column> = names
        .iter()
        .enumerate()
        .map(|(j, name)| {
            Column::new(
                name.as_str().into(),
                rows.iter().map(|r| r[j]).collect::<Vec<f64>>(),
            )
        })
        .collect();
    let mut df = DataFrame::new(rows.len(), columns)?;
    let mut bytes = Vec::new();
    let parquet = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("parquet"));
    if parquet {
        ParquetWriter::new(&mut bytes).finish(&mut df)?;
    } else {
        CsvWriter::new(&mut bytes).finish(&mut df)?;
    }
    crate::modelfile::write_file_atomic(path, &bytes)
}

fn read_csv_as_text(path: &Path, delimiter: Option<u8>) -> Result<DataFrame> {
    let name = path.display();
    // Everything as text: then a bad cell is reported with its row, not as a dtype clash.
    CsvReadOptions::default()
        .with_has_header(true)
        .with_infer_schema_length(Some(0))
        .map_parse_options(|p| p.with_separator(delimiter.unwrap_or(b',')))
        .try_into_reader_with_file_path(Some(path.to_path_buf()))
        .and_then(|r| r.finish())
        .map_err(|e| anyhow!("{name}: not a readable CSV file: {e}"))
}

fn numbers(path: &Path, name: &str, col: &Column) -> Result<Vec<f64>> {
    let file = path.display();
    match col.dtype() {
        DataType::String => {
            let text = col.str().expect("a string column");
            text.iter()
                .enumerate()
                .map(|(row, cell)| {
                    parse_number(cell).ok_or_else(|| {
                        anyhow!(
                            "{file}: column `{name}`, row {}: `{}` is not a number",
                            row + 1,
                            cell.unwrap_or_default()
                        )
                    })
                })
                .collect()
        }
        dt if dt.is_primitive_numeric() => {
            let cast = col
                .cast(&DataType::Float64)
                .map_err(|e| anyhow!("{file}: column `{name}`: {e}"))?;
            Ok(cast
                .f64()
                .expect("cast to f64")
                .iter()
                .map(|v| v.unwrap_or(f64::NAN))
                .collect())
        }
        other => bail!("{file}: column `{name}` holds {other}, expected numbers"),
    }
}

/// A cell as a number; empty, `NaN`, `NA` and `null` are missing values.
fn parse_number(cell: Option<&str>) -> Option<f64> {
    let s = cell.unwrap_or("").trim();
    if s.is_empty() || ["nan", "na", "null"].contains(&s.to_ascii_lowercase().as_str()) {
        return Some(f64::NAN);
    }
    s.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// Time in seconds, and whether it came from timestamps.
fn time_column(path: &Path, name: &str, col: &Column) -> Result<(Vec<f64>, bool)> {
    let file = path.display();
    if let DataType::Datetime(unit, _) = col.dtype() {
        let per_second = match unit {
            TimeUnit::Milliseconds => 1e3,
            TimeUnit::Microseconds => 1e6,
            TimeUnit::Nanoseconds => 1e9,
        };
        let ints = col
            .cast(&DataType::Int64)
            .map_err(|e| anyhow!("{file}: column `{name}`: {e}"))?;
        let values = ints.i64().expect("cast to i64");
        let out = values
            .iter()
            .enumerate()
            .map(|(row, v)| {
                v.map(|v| v as f64 / per_second).ok_or_else(|| {
                    anyhow!("{file}: column `{name}`, row {}: missing time", row + 1)
                })
            })
            .collect::<Result<_>>()?;
        return Ok((out, true));
    }
    if col.dtype() != &DataType::String {
        let v = numbers(path, name, col)?;
        if let Some(row) = v.iter().position(|x| !x.is_finite()) {
            bail!("{file}: column `{name}`, row {}: missing time", row + 1);
        }
        return Ok((v, false));
    }
    let text = col.str().expect("a string column");
    let first = text.get(0).unwrap_or_default().trim().to_string();
    let stamps = first.parse::<f64>().is_err();
    let out = text
        .iter()
        .enumerate()
        .map(|(row, cell)| {
            let s = cell.unwrap_or_default().trim();
            let t = if stamps {
                parse_timestamp(s)
            } else {
                s.parse::<f64>().ok()
            };
            t.filter(|t| t.is_finite()).ok_or_else(|| {
                let expected = if stamps {
                    "an ISO 8601 timestamp such as 2021-11-22 09:00:00"
                } else {
                    "seconds"
                };
                anyhow!(
                    "{file}: column `{name}`, row {}: `{s}` is not a time (expected {expected})",
                    row + 1
                )
            })
        })
        .collect::<Result<_>>()?;
    Ok((out, stamps))
}

/// A time given on the command line: a timestamp for files with timestamps,
/// else seconds in the file's own time.
pub fn parse_time(s: &str, timestamps: bool) -> Option<f64> {
    let s = s.trim();
    if timestamps {
        parse_timestamp(s).or_else(|| {
            chrono::NaiveDate::parse_from_str(s, "%Y-%m-%d")
                .ok()
                .and_then(|d| d.and_hms_opt(0, 0, 0))
                .map(|t| t.and_utc().timestamp() as f64)
        })
    } else {
        s.parse::<f64>().ok().filter(|t| t.is_finite())
    }
}

/// Seconds since the Unix epoch of `2021-11-22 09:00:00`, `2021-11-22T09:00`,
/// or RFC 3339 with an offset; timestamps without an offset are taken as UTC.
fn parse_timestamp(s: &str) -> Option<f64> {
    if let Ok(t) = DateTime::parse_from_rfc3339(s) {
        return Some(t.timestamp_millis() as f64 / 1e3);
    }
    const FORMATS: [&str; 4] = [
        "%Y-%m-%d %H:%M:%S%.f",
        "%Y-%m-%dT%H:%M:%S%.f",
        "%Y-%m-%d %H:%M",
        "%Y-%m-%dT%H:%M",
    ];
    FORMATS.iter().find_map(|f| {
        NaiveDateTime::parse_from_str(s, f)
            .ok()
            .map(|t| t.and_utc().timestamp_millis() as f64 / 1e3)
    })
}

fn check_time(path: &Path, time: &[f64]) -> Result<()> {
    for (k, w) in time.windows(2).enumerate() {
        if w[1] <= w[0] {
            let what = if w[1] == w[0] {
                "repeats"
            } else {
                "goes backwards"
            };
            bail!(
                "{}: column `time`, row {}: time {what} ({} after {}); rows must be in increasing time",
                path.display(),
                k + 2,
                w[1],
                w[0]
            );
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timestamps_parse_in_the_usual_forms() {
        let t0 = parse_timestamp("2021-11-22 09:00:00").unwrap();
        assert_eq!(parse_timestamp("2021-11-22T09:15:00").unwrap() - t0, 900.0);
        assert_eq!(parse_timestamp("2021-11-22 09:30").unwrap() - t0, 1800.0);
        assert_eq!(parse_timestamp("2021-11-22T10:00:00+01:00").unwrap(), t0);
        assert_eq!(parse_timestamp("2021-11-22 09:00:00.5").unwrap() - t0, 0.5);
        assert!(parse_timestamp("22/11/2021").is_none());
    }

    /// A Parquet file with a datetime column reads as a CSV would.
    #[test]
    fn parquet_with_timestamps_reads_to_seconds_and_numbers() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("data.parquet");
        let ms: Vec<i64> = (0..4).map(|k| 1_637_571_600_000 + k * 900_000).collect();
        let time = Series::new("time".into(), ms)
            .cast(&DataType::Datetime(TimeUnit::Milliseconds, None))
            .unwrap();
        let mut df = DataFrame::new(
            4,
            vec![
                time.into(),
                Series::new("Ta".into(), [1.0f64, 2.0, 3.0, 4.0]).into(),
                Series::new("Q_a".into(), [0i32, 3000, 3000, 0]).into(),
            ],
        )
        .unwrap();
        ParquetWriter::new(std::fs::File::create(&path).unwrap())
            .finish(&mut df)
            .unwrap();
        let options = ReadOptions {
            scales: vec![("Ta".into(), 2.0)],
            ..Default::default()
        };
        let table = Table::read(&path, &options).unwrap();
        assert!(table.timestamps);
        assert_eq!(table.time[0], 1_637_571_600.0);
        assert_eq!(table.sampling_time().unwrap(), 900.0);
        assert_eq!(table.column("Ta").unwrap(), [2.0, 4.0, 6.0, 8.0]);
        assert_eq!(table.column("Q_a").unwrap(), [0.0, 3000.0, 3000.0, 0.0]);
        assert_eq!(table.show_time(table.time[1]), "2021-11-22 09:15:00");
    }

    #[test]
    fn missing_cells_are_nan_and_words_are_errors() {
        assert!(parse_number(Some("")).unwrap().is_nan());
        assert!(parse_number(Some("NaN")).unwrap().is_nan());
        assert_eq!(parse_number(Some(" 2.5 ")), Some(2.5));
        assert_eq!(parse_number(Some("warm")), None);
    }
}
