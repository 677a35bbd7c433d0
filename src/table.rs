//! The CLI's tables: read by the application layer's one reader
//! ([`fsid_app::table`]), written here through the CLI's atomic outputs.

use std::path::Path;

use anyhow::Result;
use polars::prelude::*;

pub use fsid_app::table::{is_parquet, parse_time, ReadOptions, Table};

/// Columns of numbers, written whole or not at all: Parquet where the name
/// ends in `.parquet`, else CSV (polars writes each float's shortest exact form).
pub fn write_numbers(path: &Path, names: &[String], rows: &[Vec<f64>]) -> Result<()> {
    // NaN is a value not known (a gap, no plan at a fallback step) and reads
    // back as one; an infinity is no measurement and no result.
    for (r, row) in rows.iter().enumerate() {
        if let Some(j) = row.iter().position(|v| v.is_infinite()) {
            anyhow::bail!(
                "{}: row {}, column `{}` would be {}: nothing written (a result that diverged)",
                path.display(),
                r + 1,
                names[j],
                row[j]
            );
        }
    }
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
    if is_parquet(path) {
        ParquetWriter::new(&mut bytes).finish(&mut df)?;
    } else {
        CsvWriter::new(&mut bytes).finish(&mut df)?;
    }
    crate::modelfile::write_file_atomic(path, &bytes)
}
