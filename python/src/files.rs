//! A fleet's CSV files read in Rust, one building each: the path a Dask or
//! Ray worker hands to the fleet fit, so that a worker's time goes to the
//! fits and not to pandas. The CLI reads with polars, which this crate does
//! not link (minutes of build); a fleet file is plain numbers, so a small
//! reader does: the delimiter sniffed from the header (`,`, `;` or tab),
//! a `time` column in seconds or ISO 8601 timestamps, every other cell a
//! number, or empty, `NaN`, `NA` or `null` for a missing value. A column
//! that is not numeric is kept as the line saying why, raised only if the
//! fit needs the column, as the DataFrame path does.

use std::path::Path;

use identify::data::parse_time_column;

use crate::Frame;

/// A building's file as the fit reads it; the error is the one line of the
/// fleet table's `error` column, naming the file, the column and the row.
pub fn read_csv(path: &Path) -> Result<Frame, String> {
    let file = path.display();
    let text = std::fs::read_to_string(path).map_err(|e| format!("{file}: cannot read: {e}"))?;
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header = lines.next().ok_or_else(|| format!("{file}: empty file"))?;
    let delimiter = sniff_delimiter(header);
    let names: Vec<String> = header.split(delimiter).map(unquote).collect();
    let cells = cells_by_column(&file, lines, delimiter, names.len())?;
    let mut time = None;
    let mut columns = Vec::with_capacity(names.len());
    for (name, col) in names.into_iter().zip(cells) {
        if name == "time" {
            time = Some(time_column(&file, &col)?);
        } else {
            let numbers = numbers(&file, &name, &col);
            columns.push((name, numbers));
        }
    }
    let time = time.ok_or_else(|| format!("{file}: missing column `time`"))?;
    Ok(Frame { time, columns })
}

/// The delimiter the header uses most of, comma when it has none.
fn sniff_delimiter(header: &str) -> char {
    [',', ';', '\t']
        .into_iter()
        .max_by_key(|&d| (header.matches(d).count(), d == ','))
        .unwrap_or(',')
}

fn unquote(cell: &str) -> String {
    let c = cell.trim();
    c.strip_prefix('"')
        .and_then(|c| c.strip_suffix('"'))
        .unwrap_or(c)
        .to_string()
}

/// The cells column by column; a row with another count than the header is
/// the file's error (1-based data rows, header excluded, as the CLI counts).
fn cells_by_column<'a>(
    file: &impl std::fmt::Display,
    lines: impl Iterator<Item = &'a str>,
    delimiter: char,
    width: usize,
) -> Result<Vec<Vec<&'a str>>, String> {
    let mut cols: Vec<Vec<&str>> = vec![Vec::new(); width];
    for (row, line) in lines.enumerate() {
        let mut count = 0;
        for (j, cell) in line.split(delimiter).enumerate() {
            if let Some(c) = cols.get_mut(j) {
                c.push(cell.trim().trim_matches('"'));
            }
            count = j + 1;
        }
        if count != width {
            return Err(format!(
                "{file}: row {}: {count} cells, the header has {width}",
                row + 1
            ));
        }
    }
    Ok(cols)
}

/// A column's numbers, or the line naming its first cell that is not one.
fn numbers(file: &impl std::fmt::Display, name: &str, col: &[&str]) -> Result<Vec<f64>, String> {
    col.iter()
        .enumerate()
        .map(|(row, cell)| {
            parse_number(cell).ok_or_else(|| {
                format!(
                    "{file}: column `{name}`, row {}: `{cell}` is not a number",
                    row + 1
                )
            })
        })
        .collect()
}

/// A cell as a number (Rust's parse: the exact float, as the CLI reads it);
/// empty, `NaN`, `NA` and `null` are missing values.
fn parse_number(cell: &str) -> Option<f64> {
    if cell.is_empty() || ["nan", "na", "null"].contains(&cell.to_ascii_lowercase().as_str()) {
        return Some(f64::NAN);
    }
    cell.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// Time in seconds: numbers, or timestamps when the first cell is not one.
fn time_column(file: &impl std::fmt::Display, col: &[&str]) -> Result<Vec<f64>, String> {
    parse_time_column(col.iter().copied())
        .map(|(times, _)| times)
        .map_err(|e| format!("{file}: column `time`, {e}"))
}
