//! `model.json`: what `fsid fit` writes and later commands read. Documented
//! field by field in `docs/model-json.md`; written atomically (a temporary
//! file renamed over the target), so a failed run never leaves half a file.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Result;
use identify::discretize::Hold;
use identify::estimate::{Flag, Parameter, Start};
use identify::validation::{self, Controllability, Scores};
use identify::StateSpace;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// The model.json layout this fsid writes (docs/model-json.md). 2: the
/// holds, the nesting flags, the lnL convention and whole-record fits.
pub const FORMAT: u32 = 2;

fn format_one() -> u32 {
    1
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ModelFile {
    /// The layout of this file: 1 before the field existed, [`FORMAT`] now.
    #[serde(default = "format_one")]
    pub format: u32,
    pub fsid_version: String,
    pub data: DataSource,
    /// Seconds between samples.
    pub sampling_time: f64,
    pub train: Window,
    /// `null` for a fit on the whole record (`--validate none`).
    pub validate: Option<Window>,
    /// What the reported `log_likelihood`s mean: the initial state's prior.
    #[serde(default)]
    pub log_likelihood: LikelihoodConvention,
    pub zones: BTreeMap<String, Zone>,
    /// The chosen zone models as one controller model.
    pub aggregate: Option<Aggregate>,
}

/// The initial state of the filter behind every `ln L`: `x0` estimated (its
/// mean is a parameter), `P0` diagonal, the measured state's variance
/// `x0_sigma^2` (`--x0-sigma`), every other state's 1 K^2.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LikelihoodConvention {
    /// Standard deviation of the measured state's initial value, K.
    pub x0_sigma: f64,
    /// Standard deviation of the other states' initial values, K.
    pub x0_sigma_unmeasured: f64,
    /// Whether `ln L` includes the `-0.5 ln(2 pi)` per sample (CTSM-R and pySIP do).
    pub includes_2pi: bool,
}

impl LikelihoodConvention {
    pub fn of(x0_sigma: f64) -> Self {
        Self {
            x0_sigma,
            x0_sigma_unmeasured: identify::model::P0.sqrt(),
            includes_2pi: true,
        }
    }
}

impl Default for LikelihoodConvention {
    fn default() -> Self {
        Self::of(identify::model::P0.sqrt())
    }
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
    /// How it was chosen: `rmse_sim_validation`, the simplest attempt (fewest
    /// states, then parameters) within 2 % of the lowest RMSE of a pure
    /// simulation of the validation window, among the attempts that did not fail.
    pub criterion: String,
    /// Which data columns feed the model's inputs, by input name (`Ta`, `Isol`, `Q` or `Thm`).
    pub columns: BTreeMap<String, String>,
    /// The measured column.
    pub measured: String,
    /// No attempt's `ln L` is more than 1e-3 below that of a structure it
    /// nests (else that attempt has a `below_nested` flag).
    #[serde(default = "yes")]
    pub nesting_ok: bool,
    /// The chosen structure simulates the validation data (the training data
    /// without a validation window) worse than their mean predicts them.
    #[serde(default)]
    pub worse_than_mean: bool,
    pub attempts: Vec<Attempt>,
}

fn yes() -> bool {
    true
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
    /// The paper's figure 4 (simulation on training and validation, one-step and Kalman-updated on validation), K.
    pub scores: Scores,
    pub seconds: f64,
    pub parameters: BTreeMap<String, Parameter>,
    pub correlation: Option<Correlation>,
    pub flags: Vec<Flag>,
    pub starts: Vec<Start>,
    /// Continuous-time model, states `Ti_<zone>`..., inputs as the data columns, output `T_<zone>`.
    pub state_space: StateSpace,
    /// How each input (data column) is held between samples: `zoh` or `foh`;
    /// an input not listed (or a file without the field) is `zoh`.
    #[serde(default)]
    pub hold: BTreeMap<String, Hold>,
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

/// The controller model: the chosen zone models side by side.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Aggregate {
    pub n_states: usize,
    /// `(zone, structure)` in state order.
    pub zones: Vec<(String, String)>,
    /// Continuous; inputs `Q_<zone>` (or `Thm_<zone>`) for every zone, then `Ta`, `Isol`; outputs `T_<zone>`.
    pub state_space: StateSpace,
    /// The same, discretized for the data's sampling time, with its process noise.
    pub discrete: Discrete,
    /// Continuous process-noise covariance, K^2/s.
    #[serde(with = "identify::rows")]
    pub process_covariance: DMatrix<f64>,
    /// Measurement-noise covariance of the outputs, K^2.
    #[serde(with = "identify::rows")]
    pub measurement_covariance: DMatrix<f64>,
    /// Initial state (degC) and its covariance (K^2), for the observer.
    pub x0: Vec<f64>,
    #[serde(with = "identify::rows")]
    pub p0: DMatrix<f64>,
    pub controllability: Controllability,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Discrete {
    pub ts: f64,
    #[serde(with = "identify::rows")]
    pub a: DMatrix<f64>,
    #[serde(with = "identify::rows")]
    pub b: DMatrix<f64>,
    /// Discrete process-noise covariance `Qd`, K^2.
    #[serde(with = "identify::rows")]
    pub process_covariance: DMatrix<f64>,
}

impl Aggregate {
    /// The chosen attempt of every zone, side by side.
    pub fn of(zones: &BTreeMap<String, Zone>, ts: f64) -> Aggregate {
        let chosen: Vec<(&String, &Attempt)> = zones
            .iter()
            .map(|(name, z)| (name, z.chosen_attempt()))
            .collect();
        let noises: Vec<identify::model::Noise> =
            chosen.iter().map(|(_, a)| a.noise.identified()).collect();
        let parts: Vec<_> = chosen
            .iter()
            .zip(&noises)
            .map(|((_, a), n)| (&a.state_space, n))
            .collect();
        let agg = validation::aggregate(&parts);
        let ss = agg.state_space;
        let d = identify::discretize::discretize(&ss.a, &ss.b, &agg.process_covariance, ts);
        Aggregate {
            n_states: ss.n_states(),
            zones: chosen
                .iter()
                .map(|(z, a)| ((*z).clone(), a.structure.clone()))
                .collect(),
            controllability: validation::controllability(&ss.a, &ss.b),
            discrete: Discrete {
                ts,
                a: d.ad,
                b: d.bd,
                process_covariance: d.qd,
            },
            state_space: ss,
            process_covariance: agg.process_covariance,
            measurement_covariance: agg.measurement_covariance,
            x0: agg.x0,
            p0: agg.p0,
        }
    }
}

impl Attempt {
    /// The hold of every input of `state_space`, in its order.
    pub fn holds(&self) -> Vec<Hold> {
        self.state_space
            .inputs
            .iter()
            .map(|i| self.hold.get(i).copied().unwrap_or_default())
            .collect()
    }
}

impl Zone {
    pub fn chosen_attempt(&self) -> &Attempt {
        self.attempts
            .iter()
            .find(|a| a.structure == self.chosen)
            .expect("the chosen structure is one of the attempts")
    }
}

impl Noise {
    /// As the `identify` crate takes it.
    pub fn identified(&self) -> identify::model::Noise {
        identify::model::Noise {
            qc: self.process_covariance.clone(),
            r: self.measurement_variance,
            x0: self.x0.clone(),
            p0: self.p0.clone(),
        }
    }
}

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
