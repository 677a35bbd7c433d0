//! Time-series tables in, as users have them: CSV (any delimiter) or Parquet,
//! a time column in seconds or ISO 8601 timestamps, columns renamed and scaled
//! on the way in. Every defect is reported with the file, the column and the
//! row (1-based data rows, header excluded), so the user can find it.
//! A CSV's shape is checked before polars sees it (a ragged row, an
//! unterminated quote, a repeated header name: one line each), and its
//! delimiter sniffed from the header when not given. A number larger than
//! [`LARGEST`] is refused as no measurement: it would turn every sum into
//! infinity downstream.
//!
//! polars lives here (the application layer's data I/O) and nowhere below
//! it: the library crates take plain vectors. Both front ends read through
//! this one reader: the CLI's files, the Python package's fleet files.

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use anyhow::{anyhow, bail, Context, Result};
use chrono::DateTime;
use identify::building::Columns;
use identify::data::parse_timestamp;
use polars::prelude::*;

/// The largest magnitude a measured value may have (1e9 W is a power plant,
/// 1e9 degC nothing at all); a larger one is a damaged cell.
pub const LARGEST: f64 = 1e9;
/// The largest time in seconds (about year 5000 since the epoch).
const LATEST: f64 = 1e11;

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
/// numbers when first asked for (a column nobody uses may hold anything),
/// once: the numbers, or the error, are kept for the next ask.
pub struct Table {
    pub path: PathBuf,
    /// Seconds; since the Unix epoch when the file had timestamps.
    pub time: Vec<f64>,
    /// Whether `time` came from timestamps.
    pub timestamps: bool,
    columns: Vec<NamedColumn>,
    scales: Vec<(String, f64)>,
}

/// A column as read, and its numbers (or why it has none) once parsed.
struct NamedColumn {
    name: String,
    text: Column,
    parsed: OnceLock<Result<Vec<f64>, String>>,
}

impl Table {
    pub fn read(path: &Path, options: &ReadOptions) -> Result<Table> {
        check_kind(path)?;
        if is_parquet(path) {
            let (df, refused) = read_parquet(path)?;
            return Table::from_parts(path, &df, refused, options);
        }
        let df = read_csv_as_text(path, options.delimiter)?;
        Table::from_frame(path, &df, options)
    }

    /// A table from columns already read (one building of a long-format
    /// fleet file); `path` names it in messages.
    pub fn from_frame(path: &Path, df: &DataFrame, options: &ReadOptions) -> Result<Table> {
        Table::from_parts(path, df, Vec::new(), options)
    }

    /// A table from the columns read and those that could not be, each with
    /// why: a refused column is an error only when somebody asks for it.
    fn from_parts(
        path: &Path,
        df: &DataFrame,
        refused: Vec<(String, String)>,
        options: &ReadOptions,
    ) -> Result<Table> {
        let name = path.display();
        if df.height() == 0 {
            bail!("{name}: no data rows (only a header)");
        }
        let mut header: Vec<String> = df.columns().iter().map(|c| c.name().to_string()).collect();
        header.extend(refused.iter().map(|(c, _)| c.clone()));
        check_renames(path, &header, &options.renames)?;
        let time_name = options.time.clone().unwrap_or_else(|| "time".into());
        if options.time.is_some() && !header.contains(&time_name) {
            bail!("{name}: --time {time_name}: no such column");
        }
        let renamed = |original: &str| {
            options
                .renames
                .iter()
                .find(|(old, _)| old == original)
                .map_or(original.to_string(), |(_, new)| new.clone())
        };
        let mut time = None;
        let mut columns = Vec::new();
        for (original, why) in refused {
            if original == time_name || (options.time.is_none() && renamed(&original) == "time") {
                bail!("{why}");
            }
            columns.push(NamedColumn {
                name: renamed(&original),
                text: Column::new_empty(original.as_str().into(), &DataType::Null),
                parsed: OnceLock::from(Err(why)),
            });
        }
        for col in df.columns() {
            let original = col.name().to_string();
            let renamed = renamed(&original);
            if original == time_name || (options.time.is_none() && renamed == "time") {
                time = Some(time_column(path, &original, col)?);
            } else {
                columns.push(NamedColumn {
                    name: renamed,
                    text: col.clone(),
                    parsed: OnceLock::new(),
                });
            }
        }
        let (time, timestamps) = time.ok_or_else(|| {
            anyhow!("{name}: no time column `{time_name}`: name it `time` or pass --time COLUMN")
        })?;
        check_time(path, &time_name, &time)?;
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
        self.columns.iter().map(|c| c.name.as_str())
    }

    pub fn has(&self, name: &str) -> bool {
        self.columns.iter().any(|c| c.name == name)
    }

    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether the table has no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Column `name` as numbers (empty cells and `NaN`/`NA` are NaN), scaled as asked.
    pub fn column(&self, name: &str) -> Result<Vec<f64>> {
        let col = self
            .columns
            .iter()
            .find(|c| c.name == name)
            .ok_or_else(|| anyhow!("{}: missing column `{name}`", self.path.display()))?;
        col.parsed
            .get_or_init(|| self.parse(name, &col.text).map_err(|e| format!("{e:#}")))
            .clone()
            .map_err(|e| anyhow!(e))
    }

    /// The numbers of `col`, checked and scaled: done once per column.
    fn parse(&self, name: &str, col: &Column) -> Result<Vec<f64>> {
        let file = self.path.display();
        let mut values = numbers(&self.path, name, col)?;
        if let Some(row) = values.iter().position(|v| v.abs() > LARGEST) {
            bail!(
                "{file}: column `{name}`, row {}: {:e} is no measurement (larger than {LARGEST:e})",
                row + 1,
                values[row]
            );
        }
        for (column, factor) in &self.scales {
            if column == name {
                values.iter_mut().for_each(|v| *v *= factor);
                // Scaled, a measurement must still be one.
                if let Some(row) = values.iter().position(|v| v.abs() > LARGEST) {
                    bail!(
                        "{file}: column `{name}`, row {}: {:e} after --scale {name}={factor:e} is no measurement (larger than {LARGEST:e})",
                        row + 1,
                        values[row]
                    );
                }
            }
        }
        Ok(values)
    }

    /// Column `name` with no missing value (a forecast, a price): a gap is
    /// refused with its row rather than carried into every step.
    pub fn complete_column(&self, name: &str) -> Result<Vec<f64>> {
        let values = self.column(name)?;
        if let Some(row) = values.iter().position(|v| !v.is_finite()) {
            bail!(
                "{}: column `{name}`, row {}: missing value; this column must be complete",
                self.path.display(),
                row + 1
            );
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

    /// The sampling time, if the samples are regular (within 1 % of the
    /// median step): identify's one check, the file named before its line.
    pub fn sampling_time(&self) -> Result<f64> {
        identify::building::sampling_time(&self.time)
            .map_err(|e| anyhow!(e.line(&self.path.display().to_string())))
    }
}

/// A table's columns parsed as the fit asks for them.
impl Columns for Table {
    fn time(&self) -> &[f64] {
        &self.time
    }
    fn names(&self) -> Vec<String> {
        Table::names(self).map(str::to_string).collect()
    }
    fn has(&self, name: &str) -> bool {
        Table::has(self, name)
    }
    fn column(&self, name: &str) -> Result<Vec<f64>, String> {
        Table::column(self, name).map_err(|e| format!("{e:#}"))
    }
}

/// A path that names a regular file (through any symbolic links), or the
/// one line saying what it names instead: a folder, a FIFO, a device, a
/// link to nothing or a loop of links, nothing at all.
pub fn check_kind(path: &Path) -> Result<()> {
    use std::os::unix::fs::FileTypeExt;
    let name = path.display();
    let kind = match std::fs::metadata(path) {
        Ok(m) => m.file_type(),
        // ELOOP: too many levels of symbolic links.
        Err(e) if e.raw_os_error() == Some(40) => {
            bail!("{name}: a symbolic link that loops (too many levels of links), not a data file")
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            if std::fs::symlink_metadata(path).is_ok() {
                bail!("{name}: a symbolic link to nothing (its target does not exist)");
            }
            bail!("{name}: no such file");
        }
        Err(e) => bail!("{name}: cannot read: {e}"),
    };
    if kind.is_dir() {
        bail!("{name}: is a folder, not a data file");
    }
    if kind.is_fifo() {
        bail!("{name}: is a FIFO (a named pipe), not a data file; write the data to a file");
    }
    if kind.is_socket() || kind.is_block_device() || kind.is_char_device() {
        bail!("{name}: is a socket or a device, not a data file");
    }
    Ok(())
}

/// Text fsid cannot read as UTF-8, by name: UTF-16 (with its byte-order
/// mark, or told by the zero bytes of its ASCII), or UTF-32. A UTF-8
/// byte-order mark (a spreadsheet's "CSV UTF-8") is left out and read.
fn check_encoding<'a>(path: &Path, bytes: &'a [u8]) -> Result<&'a [u8]> {
    let name = path.display();
    let utf16 = |what: &str| {
        anyhow!("{name}: {what} text: fsid reads UTF-8 (or ASCII); save the file as UTF-8 CSV")
    };
    if bytes.starts_with(&[0xFF, 0xFE, 0, 0]) || bytes.starts_with(&[0, 0, 0xFE, 0xFF]) {
        return Err(utf16("UTF-32"));
    }
    if bytes.starts_with(&[0xFF, 0xFE]) || bytes.starts_with(&[0xFE, 0xFF]) {
        return Err(utf16("UTF-16 (a byte-order mark)"));
    }
    let head = &bytes[..bytes.len().min(512)];
    if head.len() >= 4 && head.iter().filter(|&&b| b == 0).count() * 4 >= head.len() {
        return Err(utf16("UTF-16 (zero bytes between its characters)"));
    }
    Ok(bytes.strip_prefix(&[0xEF, 0xBB, 0xBF]).unwrap_or(bytes))
}

/// Renames of columns the file has, onto names no other column keeps.
fn check_renames(path: &Path, header: &[String], renames: &[(String, String)]) -> Result<()> {
    let name = path.display();
    fn after<'a>(renames: &'a [(String, String)], col: &'a str) -> &'a str {
        renames
            .iter()
            .find(|(old, _)| old == col)
            .map_or(col, |(_, new)| new.as_str())
    }
    for (i, (old, new)) in renames.iter().enumerate() {
        if !header.iter().any(|h| h == old) {
            bail!(
                "{name}: --rename {old}={new}: the file has no column `{old}` (its columns: {})",
                header.join(", ")
            );
        }
        if renames[..i].iter().any(|(o, _)| o == old) {
            bail!("{name}: --rename {old}={new}: column `{old}` is renamed twice");
        }
        let clash = header
            .iter()
            .find(|h| *h != old && after(renames, h) == new);
        if let Some(other) = clash {
            bail!("{name}: --rename {old}={new}: column `{other}` has that name too (after renames); each column needs its own name");
        }
    }
    Ok(())
}

/// A Parquet file's columns that polars reads here, and those it cannot
/// (with why, naming the column). fsid's polars is built without the 8- and
/// 16-bit integer, decimal and struct types (their code would add to every
/// cold build); reading such a column would fail the whole file or panic,
/// so the schema is looked at first and those columns are left out.
fn read_parquet(path: &Path) -> Result<(DataFrame, Vec<(String, String)>)> {
    let name = path.display();
    let open = || std::fs::File::open(path).with_context(|| format!("{name}: cannot open"));
    let schema = ParquetReader::new(open()?)
        .schema()
        .map_err(|e| anyhow!("{name}: not a readable Parquet file: {e}"))?;
    let (mut read, mut refused) = (Vec::new(), Vec::new());
    for field in schema.iter_values() {
        match unreadable(&field.dtype) {
            None => read.push(field.name.to_string()),
            Some(kind) => refused.push((
                field.name.to_string(),
                format!(
                    "{name}: column `{}` is a Parquet {kind} column, which fsid does not read; store it as float64 (or int64)",
                    field.name
                ),
            )),
        }
    }
    let df = ParquetReader::new(open()?)
        .with_columns(Some(read))
        .finish()
        .map_err(|e| anyhow!("{name}: not a readable Parquet file: {e}"))?;
    Ok((df, refused))
}

/// What a Parquet column's type is called, if fsid's polars cannot read it.
fn unreadable(dtype: &ArrowDataType) -> Option<String> {
    use ArrowDataType as A;
    match dtype {
        A::Null
        | A::Boolean
        | A::Int32
        | A::Int64
        | A::UInt32
        | A::UInt64
        | A::Float32
        | A::Float64
        | A::Timestamp(..)
        | A::Date32
        | A::Date64
        | A::Time32(_)
        | A::Time64(_)
        | A::Duration(_)
        | A::Binary
        | A::LargeBinary
        | A::BinaryView
        | A::Utf8
        | A::LargeUtf8
        | A::Utf8View => None,
        A::Dictionary(_, values, _) => unreadable(values),
        A::List(inner) | A::LargeList(inner) => unreadable(&inner.dtype),
        A::Int8 | A::UInt8 => Some(format!("8-bit integer ({dtype:?})")),
        A::Int16 | A::UInt16 => Some(format!("16-bit integer ({dtype:?})")),
        A::Decimal(p, s) | A::Decimal256(p, s) => Some(format!("decimal({p}, {s})")),
        A::Struct(_) => Some("struct".into()),
        other => Some(format!("{other:?}").to_lowercase()),
    }
}

/// Whether a path names a Parquet file (`.parquet`, any case).
pub fn is_parquet(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("parquet"))
}

fn read_csv_as_text(path: &Path, delimiter: Option<u8>) -> Result<DataFrame> {
    let name = path.display();
    let bytes = std::fs::read(path).with_context(|| format!("{name}: cannot read"))?;
    let bytes = check_encoding(path, &bytes)?;
    let separator = delimiter.unwrap_or_else(|| sniff_delimiter(bytes));
    let shape = CsvShape::scan(bytes, separator);
    check_shape(path, &shape)?;
    let bytes = without_blank_lines(bytes);
    // Everything as text: then a bad cell is reported with its row, not as a dtype clash.
    CsvReadOptions::default()
        .with_has_header(true)
        .with_infer_schema_length(Some(0))
        .map_parse_options(|p| p.with_separator(separator))
        .into_reader_with_file_handle(std::io::Cursor::new(bytes))
        .finish()
        .map_err(|e| {
            anyhow!(
                "{name}: not a readable CSV file: {}",
                first_line(&e.to_string())
            )
        })
}

fn first_line(s: &str) -> &str {
    s.lines().next().unwrap_or_default()
}

/// The delimiter of a CSV whose user did not say: the most frequent of `,`
/// `;` and tab in the header line (outside quotes); `,` when none is there.
fn sniff_delimiter(bytes: &[u8]) -> u8 {
    let mut counts = [(b',', 0usize), (b';', 0), (b'\t', 0)];
    let mut quoted = false;
    for &b in bytes.iter().take_while(|&&b| b != b'\n') {
        if b == b'"' {
            quoted = !quoted;
        } else if !quoted {
            if let Some(c) = counts.iter_mut().find(|(d, _)| *d == b) {
                c.1 += 1;
            }
        }
    }
    counts
        .iter()
        .filter(|(_, n)| *n > 0)
        .max_by_key(|(_, n)| *n)
        .map_or(b',', |(d, _)| *d)
}

/// The bytes with the empty lines between records left out (polars would
/// read each as a row of missing values, time included).
fn without_blank_lines(bytes: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(bytes.len());
    let (mut quoted, mut line_start) = (false, true);
    for (i, &b) in bytes.iter().enumerate() {
        let blank = b == b'\n' || (b == b'\r' && bytes.get(i + 1) == Some(&b'\n'));
        if line_start && !quoted && blank {
            continue;
        }
        quoted ^= b == b'"';
        line_start = b == b'\n';
        out.push(b);
    }
    out
}

/// What a scan of a CSV's records found: the header's names and the first defect.
#[derive(Debug, Default, PartialEq)]
struct CsvShape {
    header: Vec<String>,
    /// `(data row, fields)` of the first record whose field count differs from the header's.
    ragged: Option<(usize, usize)>,
    /// The data row (0: the header) where a quote opens that never closes.
    open_quote: Option<usize>,
}

impl CsvShape {
    /// One pass over the bytes, quote-aware (`""` inside quotes is a quote); empty lines skipped.
    fn scan(bytes: &[u8], separator: u8) -> CsvShape {
        let mut scan = Scan {
            shape: CsvShape::default(),
            row: 0,
            fields: 1,
            empty: true,
            field: Vec::new(),
        };
        let (mut quoted, mut quote_row) = (false, 0);
        for &b in bytes {
            if quoted {
                quoted = b != b'"';
                if quoted {
                    scan.push(b);
                }
                continue;
            }
            match b {
                b'"' => (quoted, quote_row, scan.empty) = (true, scan.row, false),
                b'\n' => scan.end_record(),
                b'\r' => {}
                _ if b == separator => {
                    scan.end_field();
                    (scan.fields, scan.empty) = (scan.fields + 1, false);
                }
                _ => {
                    scan.push(b);
                    scan.empty = false;
                }
            }
        }
        if quoted {
            scan.shape.open_quote = Some(quote_row);
        } else {
            scan.end_record();
        }
        scan.shape
    }
}

/// The state of [`CsvShape::scan`]: the record being read.
struct Scan {
    shape: CsvShape,
    /// 0 for the header, then the data rows from 1.
    row: usize,
    fields: usize,
    empty: bool,
    /// The header field being read (data fields are only counted).
    field: Vec<u8>,
}

impl Scan {
    fn push(&mut self, b: u8) {
        if self.row == 0 {
            self.field.push(b);
        }
    }

    fn end_field(&mut self) {
        if self.row == 0 {
            let name = String::from_utf8_lossy(&self.field).trim().to_string();
            self.shape.header.push(name);
        }
        self.field.clear();
    }

    fn end_record(&mut self) {
        if !self.empty {
            if self.row == 0 {
                self.end_field();
            } else if self.fields != self.shape.header.len() && self.shape.ragged.is_none() {
                self.shape.ragged = Some((self.row, self.fields));
            }
            self.row += 1;
        }
        self.field.clear();
        (self.fields, self.empty) = (1, true);
    }
}

/// A CSV defect as one line with its row or column.
fn check_shape(path: &Path, shape: &CsvShape) -> Result<()> {
    let name = path.display();
    let row = |r: usize| {
        if r == 0 {
            "the header".to_string()
        } else {
            format!("row {r}")
        }
    };
    if let Some(r) = shape.open_quote {
        bail!("{name}: {}: a quote opens that is never closed", row(r));
    }
    for (j, h) in shape.header.iter().enumerate() {
        if let Some(k) = shape.header[..j].iter().position(|g| g == h) {
            bail!(
                "{name}: the header names column `{h}` twice (columns {} and {}); each column needs its own name",
                k + 1,
                j + 1
            );
        }
    }
    if let Some((r, fields)) = shape.ragged {
        bail!(
            "{name}: row {r}: {fields} fields, but the header has {}; every row needs one value per column (or pass --delimiter)",
            shape.header.len()
        );
    }
    Ok(())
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
    identify::data::parse_time_column(text.iter().map(|cell| cell.unwrap_or_default().trim()))
        .map_err(|e| anyhow!("{file}: column `{name}`, {e}"))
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

fn check_time(path: &Path, name: &str, time: &[f64]) -> Result<()> {
    if let Some(row) = time.iter().position(|t| t.abs() > LATEST) {
        bail!(
            "{}: column `{name}`, row {}: time {:e} s is past any record (at most {LATEST:e} s)",
            path.display(),
            row + 1,
            time[row]
        );
    }
    for (k, w) in time.windows(2).enumerate() {
        if w[1] <= w[0] {
            let what = if w[1] == w[0] {
                "repeats"
            } else {
                "goes backwards"
            };
            bail!(
                "{}: column `{name}`, row {}: time {what} ({} after {}); rows must be in increasing time",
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

    fn read_text(text: &str, options: &ReadOptions) -> Result<Table> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.csv");
        std::fs::write(&path, text).unwrap();
        Table::read(&path, options)
    }

    fn error(text: &str) -> String {
        match read_text(text, &ReadOptions::default()) {
            Ok(_) => panic!("read: {text}"),
            Err(e) => format!("{e:#}"),
        }
    }

    /// Polars panicked on a file with only its header.
    #[test]
    fn a_header_alone_is_an_error() {
        assert!(error("time,Ta\n").contains("no data rows"));
        assert!(error("time,Ta").contains("no data rows"));
    }

    #[test]
    fn semicolons_and_tabs_are_sniffed() {
        for sep in [";", "\t", ","] {
            let text = format!("time{sep}Ta\n0{sep}1\n60{sep}2\n");
            let t = read_text(&text, &ReadOptions::default()).unwrap();
            assert_eq!(t.column("Ta").unwrap(), [1.0, 2.0], "{sep:?}");
        }
        // A comma inside quotes is not a delimiter.
        assert_eq!(sniff_delimiter(b"\"a,b\";c;d\n"), b';');
        assert_eq!(sniff_delimiter(b"time\n"), b',');
    }

    /// Each defect is one line with its row or column, never polars' dump.
    #[test]
    fn ragged_rows_open_quotes_and_repeated_names_are_one_line() {
        let e = error("time,Ta,Isol\n0,1,2\n60,1\n");
        assert!(e.contains("row 2: 2 fields, but the header has 3"), "{e}");
        let e = error("time,Ta\n0,1\n60,\"2\n120,3\n");
        assert!(
            e.contains("row 2: a quote opens that is never closed"),
            "{e}"
        );
        assert_eq!(e.lines().count(), 1);
        let e = error("time,T_a,T_a\n0,1,2\n");
        assert!(e.contains("column `T_a` twice (columns 2 and 3)"), "{e}");
        // Quoted fields with delimiters and doubled quotes are whole fields.
        let t = read_text(
            "time,name,Ta\n0,\"a,\"\"b\"\"\",1\n",
            &ReadOptions::default(),
        )
        .unwrap();
        assert_eq!(t.column("Ta").unwrap(), [1.0]);
        // Blank lines between rows are no rows.
        let t = read_text("time,Ta\n0,1\n\n60,2\n", &ReadOptions::default()).unwrap();
        assert_eq!(t.len(), 2);
    }

    #[test]
    fn absurd_numbers_and_times_are_refused_with_their_row() {
        let t = read_text("time,Ta\n0,1\n60,1e300\n", &ReadOptions::default()).unwrap();
        let e = format!("{:#}", t.column("Ta").unwrap_err());
        assert!(
            e.contains("column `Ta`, row 2: 1e300 is no measurement"),
            "{e}"
        );
        let e = error("time,Ta\n0,1\n1e300,1\n");
        assert!(e.contains("row 2: time 1e300 s is past any record"), "{e}");
        assert!(!e.contains("000000000"), "{e}");
    }

    /// `--time` names the column it takes, and one that is not there is an error.
    #[test]
    fn the_time_column_is_the_one_named() {
        let time = |name: &str| ReadOptions {
            time: Some(name.into()),
            ..Default::default()
        };
        let e = format!(
            "{:#}",
            read_text("time,Ta\n0,5\n60,4\n", &time("Ta"))
                .err()
                .unwrap()
        );
        assert!(e.contains("column `Ta`, row 2: time goes backwards"), "{e}");
        let e = format!(
            "{:#}",
            read_text("time,Ta\n0,5\n", &time("nope")).err().unwrap()
        );
        assert!(e.contains("--time nope: no such column"), "{e}");
    }

    #[test]
    fn a_complete_column_has_no_gap() {
        let t = read_text("time,Ta\n0,1\n60,\n", &ReadOptions::default()).unwrap();
        let e = format!("{:#}", t.complete_column("Ta").unwrap_err());
        assert!(e.contains("column `Ta`, row 2: missing value"), "{e}");
    }

    /// `f` run on a thread that must finish within `seconds`: a hang fails the test.
    fn within<T: Send + 'static>(seconds: u64, f: impl FnOnce() -> T + Send + 'static) -> T {
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let _ = tx.send(f());
        });
        rx.recv_timeout(std::time::Duration::from_secs(seconds))
            .expect("finished in time (no hang) and without a panic")
    }

    /// A read of `bytes` as CSV: an error, or a table whose times are finite
    /// and whose every column is an error or finite-or-missing numbers.
    fn read_is_sound(bytes: Vec<u8>, delimiter: Option<u8>) -> bool {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.csv");
        std::fs::write(&path, bytes).unwrap();
        let options = ReadOptions {
            delimiter,
            ..Default::default()
        };
        let Ok(t) = Table::read(&path, &options) else {
            return true;
        };
        let names: Vec<String> = t.names().map(String::from).collect();
        t.time.iter().all(|x| x.is_finite())
            && names.iter().all(|n| match t.column(n) {
                Err(_) => true,
                Ok(v) => v.iter().all(|x| x.is_nan() || x.abs() <= LARGEST),
            })
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]

        /// Arbitrary bytes never panic or hang the reader.
        #[test]
        fn arbitrary_bytes_read_soundly(bytes in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..400)) {
            proptest::prop_assert!(within(10, move || read_is_sound(bytes, None)));
        }

        /// Text made of a CSV's own characters (the inputs that get furthest).
        #[test]
        fn csv_like_text_reads_soundly(
            cells in proptest::collection::vec(
                proptest::sample::select(vec!["time", "Ta", "0", "60", "1e300", "-3.5", "NaN", "", "\"", "x", ",", ";", "\t", "\n", "\r\n", "2021-11-22 09:00"]),
                0..60,
            ),
        ) {
            let text = format!("time,Ta\n{}", cells.concat());
            proptest::prop_assert!(within(10, move || read_is_sound(text.into_bytes(), None)));
        }
    }
}
