//! `model.json` on disk: the types and their checks are the library's
//! ([`identify::controller_model`]); this module writes them atomically (a
//! temporary file renamed over the target), so a failed run never leaves half a file.

use std::path::Path;

use anyhow::Result;
use serde::Serialize;

pub use identify::controller_model::{
    Aggregate, Attempt, ControllerModel as ModelFile, DataSource, Window, Zone,
};

/// Write `value` as pretty JSON to `path`, atomically.
pub fn write_atomic<T: Serialize>(path: &Path, value: &T) -> Result<()> {
    let mut text = serde_json::to_vec_pretty(value)?;
    text.push(b'\n');
    write_file_atomic(path, &text)
}

/// Write `bytes` to `path` whole or not at all (see [`crate::outputs`]).
pub fn write_file_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    crate::outputs::write_file_atomic(path, bytes)
}
