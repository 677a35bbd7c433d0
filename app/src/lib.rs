//! fsid's application layer: what both front ends (the `fsid` binary and
//! the Python package) call, so that the rules they share are written once.
//! Per command a typed request in and a typed result out; the front ends
//! only turn their arguments (clap's flags, pyo3's keywords) into the
//! request and the result into their outputs, and name the fields of an
//! error by their own flag or keyword.
//!
//! - [`table`]: the one CSV/Parquet reader (delimiter sniffing, shape
//!   checks, renames, scales, time columns, the sampling time).
//! - [`windows`]: the training and validation rows (the default halves, the
//!   rest beside one window given, overlap and length checks).
//! - [`validate`]: the validate loop (every zone scored, its diagnostics).
//! - [`fleet_excite`]: the synthetic fleet's design (the houses drawn from
//!   the seed, their truth, their data), as `fsid fleet excite` and
//!   `fsid.fleet.excite` make it.
//! - [`memory`]: what a deploy-mpc run would take in memory, and the
//!   refusal of one too large.
//! - [`sweep`]: the probability sweep's rules (folders, the featured run,
//!   runs side by side, the trade-off table).
//! - [`days`]: `MM-DD` or a day of the year, as `--start` and `start=` take it.

pub mod days;
pub mod fleet_excite;
pub mod memory;
pub mod sweep;
pub mod table;
pub mod validate;
pub mod windows;

/// An error of the application layer, by what it is about, so that each
/// front end names the file (or nothing) before it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AppError {
    /// About the data: the front end names the data file before it.
    #[error("{0}")]
    Data(String),
    /// About the model: the front end names the model file before it.
    #[error("{0}")]
    Model(String),
    /// A column could not be read: the reader's message, whole.
    #[error("{0}")]
    Column(String),
    /// About the arguments, whatever the data (a Python `ValueError`, the CLI's exit 2).
    #[error("{0}")]
    Argument(String),
}

impl AppError {
    /// The one line a user reads, with the data's and the model's names.
    pub fn line(&self, data: &str, model: &str) -> String {
        match self {
            AppError::Data(m) if !data.is_empty() => format!("{data}: {m}"),
            AppError::Model(m) if !model.is_empty() => format!("{model}: {m}"),
            AppError::Data(m)
            | AppError::Model(m)
            | AppError::Column(m)
            | AppError::Argument(m) => m.clone(),
        }
    }
}
