//! `model.json`: what `fsid fit` writes and later commands read. Documented
//! field by field in `docs/model-json.md`; written atomically (a temporary
//! file renamed over the target), so a failed run never leaves half a file.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};
use identify::estimate::{Flag, Parameter, Start};
use identify::StateSpace;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ModelFile {
    pub fsid_version: String,
    pub data: DataSource,
    /// Seconds between samples.
    pub sampling_time: f64,
    pub train: Window,
    pub zones: BTreeMap<String, Zone>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct DataSource {
    pub file: String,
    pub sha256: String,
    pub rows: usize,
}

/// A time window in the data file's own time (seconds; since the Unix epoch for timestamps).
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct Window {
    pub from: f64,
    pub to: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Zone {
    /// The structure chosen for this zone.
    pub chosen: String,
    /// How it was chosen: `bic` (lowest BIC among the attempts that did not fail).
    pub criterion: String,
    /// Which data columns feed the model's inputs, by input name (`Ta`, `Isol`, `Q` or `Thm`).
    pub columns: BTreeMap<String, String>,
    /// The measured column.
    pub measured: String,
    pub attempts: Vec<Attempt>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Attempt {
    pub structure: String,
    pub n_states: usize,
    /// ln L including the 2 pi constant, comparable with CTSM-R and pySIP.
    pub log_likelihood: f64,
    /// Estimated parameters (fixed ones not counted).
    pub n_parameters: usize,
    pub aic: f64,
    pub bic: f64,
    /// RMS of the one-step-ahead prediction errors on the training data, K.
    pub one_step_rmse: f64,
    pub seconds: f64,
    pub parameters: BTreeMap<String, Parameter>,
    pub correlation: Option<Correlation>,
    pub flags: Vec<Flag>,
    pub starts: Vec<Start>,
    /// Continuous-time model, states `Ti_<zone>`..., inputs as the data columns, output `T_<zone>`.
    pub state_space: StateSpace,
    pub noise: Noise,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Correlation {
    pub names: Vec<String>,
    #[serde(with = "identify::rows")]
    pub matrix: DMatrix<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Noise {
    /// Continuous process-noise covariance, K^2/s.
    #[serde(with = "identify::rows")]
    pub process_covariance: DMatrix<f64>,
    /// Measurement-noise variance, K^2.
    pub measurement_variance: f64,
    /// Initial state, degC.
    pub x0: Vec<f64>,
    /// Initial state covariance, K^2.
    #[serde(with = "identify::rows")]
    pub p0: DMatrix<f64>,
}

/// Write `value` as pretty JSON to `path` through a temporary file in the same folder.
pub fn write_atomic<T: Serialize>(path: &Path, value: &T) -> Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let write = || -> Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        serde_json::to_writer_pretty(&mut f, value)?;
        f.write_all(b"\n")?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)?;
        Ok(())
    };
    write()
        .map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            e
        })
        .with_context(|| format!("{}: cannot write", path.display()))
}
