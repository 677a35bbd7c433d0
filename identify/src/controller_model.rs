//! The controller model, `model.json`: what a fit yields and what validation
//! and the MPC read, one set of serde types for every crate. Documented field
//! by field in `docs/reference/model-json.md`; versioned by [`FORMAT`]; checked on load
//! ([`ControllerModel::from_json`]: shapes, finite entries, stable dynamics,
//! positive semidefinite covariances), so a hand-edited or damaged file fails
//! with a line, not in the numerics. The aggregate is discretized here, once,
//! when it is made ([`Aggregate::of`]). Reading and writing files is the caller's job.

use std::collections::BTreeMap;

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::discretize::Hold;
use crate::estimate::{Flag, Parameter, Start};
use crate::validation::{self, Controllability, Scores};
use crate::StateSpace;
use fsid_base::signals::Kind;

/// The model.json layout this fsid writes (docs/reference/model-json.md). 2: the
/// holds, the nesting flags, the lnL convention and whole-record fits; 3:
/// the aggregate's air nodes and the floor under an attempt's process noise;
/// 4: the learned gains profiles (`gains`, each zone's `gains_profile` and
/// `measured_gains_profile`).
pub const FORMAT: u32 = 4;

fn format_one() -> u32 {
    1
}

/// A model.json: how the data was fitted, every zone's attempts and choice,
/// and the chosen models aggregated into the MPC's controller model.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ControllerModel {
    /// The layout of this file: 1 before the field existed, [`FORMAT`] now.
    #[serde(default = "format_one")]
    pub format: u32,
    /// The fsid that wrote the file (`CARGO_PKG_VERSION`), for a report.
    pub fsid_version: String,
    /// The data file the models were fitted on.
    pub data: DataSource,
    /// Seconds between samples.
    pub sampling_time: f64,
    /// The rows fitted (the estimator's training window).
    pub train: Window,
    /// `null` for a fit on the whole record (`--validate none`).
    pub validate: Option<Window>,
    /// What the reported `log_likelihood`s mean: the initial state's prior.
    #[serde(default)]
    pub log_likelihood: LikelihoodConvention,
    /// Every fitted zone by name (`living` for `T_living`).
    pub zones: BTreeMap<String, Zone>,
    /// The chosen zone models as one controller model.
    pub aggregate: Option<Aggregate>,
    /// The gains profiles' signals and calendar (`fsid fit --gains`, or the
    /// measured gains' regression); absent before format 4 and without them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gains: Option<crate::gains::GainsSpec>,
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
    /// fsid's convention for `--x0-sigma` (K): the unmeasured states at
    /// `sqrt(P0)` = 1 K, the 2 pi constant included.
    pub fn of(x0_sigma: f64) -> Self {
        Self {
            x0_sigma,
            x0_sigma_unmeasured: crate::model::P0.sqrt(),
            includes_2pi: true,
        }
    }
}

impl Default for LikelihoodConvention {
    fn default() -> Self {
        Self::of(crate::model::P0.sqrt())
    }
}

/// The data file behind a model: validate refuses to score the model on
/// other data unless asked (`rows` and `sha256` must match).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct DataSource {
    /// Its path as given to `fsid fit`.
    pub file: String,
    /// SHA-256 of the file's bytes, hex.
    pub sha256: String,
    /// Its number of samples (rows after the header).
    pub rows: usize,
}

/// A time window in the data file's own time (seconds; since the Unix epoch for timestamps).
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct Window {
    /// First time of the window, s.
    pub from: f64,
    /// End of the window (exclusive), s.
    pub to: f64,
}

/// One zone's fit: every structure attempted and the one chosen.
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
    /// Every structure fitted, in nesting order.
    pub attempts: Vec<Attempt>,
    /// The chosen attempt's learned profile of heat no column measures (`fsid fit --gains`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gains_profile: Option<crate::gains::ZoneProfile>,
    /// The measured `Qg_<zone>` column's regression on the profile's signals:
    /// what deploy-mpc forecasts it with where no `--gains` file is given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measured_gains_profile: Option<crate::gains::ZoneProfile>,
}

fn yes() -> bool {
    true
}

/// One structure fitted to one zone: the best of its starts, its
/// likelihood, information criteria, scores and the identified model.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Attempt {
    /// The structure's name (`Ti`, `TiTe`, ... or a user network's).
    pub structure: String,
    /// Its number of states (thermal capacities).
    pub n_states: usize,
    /// ln L including the 2 pi constant, comparable with CTSM-R and pySIP.
    pub log_likelihood: f64,
    /// Estimated parameters (fixed ones not counted).
    pub n_parameters: usize,
    /// Akaike's criterion `2k - 2 ln L`, `k` the estimated parameters.
    pub aic: f64,
    /// The Bayesian criterion `k ln n - 2 ln L`, `n` the measured samples.
    pub bic: f64,
    /// RMS of the one-step-ahead prediction errors on the training data, K.
    pub one_step_rmse: f64,
    /// The paper's figure 4 (simulation on training and validation, one-step and Kalman-updated on validation), K.
    pub scores: Scores,
    /// Wall time of the fit, all starts, s.
    pub seconds: f64,
    /// Every parameter by name (`Ria`, `Ci`, `sigma_i`, `x0_Ti`, ...):
    /// value in SI units, standard error, bounds, whether fixed.
    pub parameters: BTreeMap<String, Parameter>,
    /// The estimated parameters' correlation; `None` if the Hessian was singular.
    pub correlation: Option<Correlation>,
    /// What makes the estimate doubtful (not converged, at a bound, a ridge, ...).
    pub flags: Vec<Flag>,
    /// Each initial guess's outcome: `-ln L`, iterations, convergence.
    pub starts: Vec<Start>,
    /// Continuous-time model, states `Ti_<zone>`..., inputs as the data columns, output `T_<zone>`.
    pub state_space: StateSpace,
    /// How each input (data column) is held between samples: `zoh` or `foh`;
    /// an input not listed (or a file without the field) is `zoh`.
    #[serde(default)]
    pub hold: BTreeMap<String, Hold>,
    /// The identified noise and initial state of the Kalman filter.
    pub noise: Noise,
}

/// The correlation matrix of the estimated parameters not at a bound
/// (from the inverse Hessian of `-ln L`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Correlation {
    /// The parameters of the rows and columns, in order.
    pub names: Vec<String>,
    /// Correlations, symmetric with a unit diagonal.
    #[serde(with = "crate::rows")]
    pub matrix: DMatrix<f64>,
}

/// An attempt's stochastic part as model.json stores it: the Kalman filter's
/// process and measurement noise and initial state (the estimator's
/// [`crate::model::FilterNoise`] under model.json's field names).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Noise {
    /// Continuous process-noise covariance, K^2/s, as the filter runs it
    /// (the estimate's, but for a `floor`).
    #[serde(with = "crate::rows")]
    pub process_covariance: DMatrix<f64>,
    /// Measurement-noise variance, K^2.
    pub measurement_variance: f64,
    /// Initial state, degC.
    pub x0: Vec<f64>,
    /// Initial state covariance, K^2.
    #[serde(with = "crate::rows")]
    pub p0: DMatrix<f64>,
    /// Where the air node's process noise in `process_covariance` is a
    /// floor above the estimate ([`crate::floor`]): the estimate and why.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floor: Option<crate::floor::NoiseFloor>,
}

/// The controller model: the chosen zone models side by side.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Aggregate {
    /// The total number of states, every zone's.
    pub n_states: usize,
    /// `(zone, structure)` in state order.
    pub zones: Vec<(String, String)>,
    /// Continuous; inputs `Q_<zone>` (or `Thm_<zone>`) for every zone, then `Ta`, `Isol`; outputs `T_<zone>`.
    pub state_space: StateSpace,
    /// The same, discretized for the data's sampling time, with its process noise.
    pub discrete: Discrete,
    /// Continuous process-noise covariance, K^2/s.
    #[serde(with = "crate::rows")]
    pub process_covariance: DMatrix<f64>,
    /// Measurement-noise covariance of the outputs, K^2.
    #[serde(with = "crate::rows")]
    pub measurement_covariance: DMatrix<f64>,
    /// Initial state, degC, for the observer (every zone's estimated `x0`).
    pub x0: Vec<f64>,
    /// Its covariance, K^2 (block diagonal, the zones' `P0`).
    #[serde(with = "crate::rows")]
    pub p0: DMatrix<f64>,
    /// The PBH test of `(A, B)`: whether the heat inputs reach every state.
    pub controllability: Controllability,
    /// Each zone's air node, where heat the data do not measure enters
    /// (the MPC's disturbance states). Files before it was written get it
    /// on load from the zones' `Ci` ([`ControllerModel::from_json`]).
    #[serde(default)]
    pub air_nodes: Vec<AirNode>,
}

/// A zone's air node: the state that unmeasured heat (people, appliances,
/// sun the pyranometer does not see) warms, and its heat capacity, so that
/// such heat is in W: `dT/dt = q / capacity`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AirNode {
    /// The zone.
    pub zone: String,
    /// The aggregate's state of its air, `Ti_<zone>`.
    pub state: String,
    /// The air node's heat capacity `Ci`, J/K (relative to the data's scale
    /// for a zone fitted on a heating medium temperature or signal).
    pub capacity: f64,
}

impl AirNode {
    /// Every zone's air node: its state `Ti_<zone>` and its chosen attempt's
    /// `Ci`, in the order of `zones`; `None` if a zone has neither.
    pub fn of(zones: &BTreeMap<String, Zone>) -> Option<Vec<AirNode>> {
        zones
            .iter()
            .map(|(zone, z)| {
                let a = z.chosen_attempt();
                let state = format!("Ti_{zone}");
                a.state_space.states.contains(&state).then_some(())?;
                Some(AirNode {
                    zone: zone.clone(),
                    state,
                    capacity: a.parameters.get("Ci")?.value,
                })
            })
            .collect()
    }
}

/// The aggregate discretized for one sampling time, zero-order hold:
/// `x[k+1] = A x[k] + B u[k]` with process noise of covariance `Qd`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Discrete {
    /// The sampling time, s.
    pub ts: f64,
    /// `Ad = exp(A ts)`.
    #[serde(with = "crate::rows")]
    pub a: DMatrix<f64>,
    /// `Bd`, the zero-order-hold input matrix.
    #[serde(with = "crate::rows")]
    pub b: DMatrix<f64>,
    /// Discrete process-noise covariance `Qd`, K^2.
    #[serde(with = "crate::rows")]
    pub process_covariance: DMatrix<f64>,
}

impl Aggregate {
    /// The chosen attempt of every zone, side by side.
    pub fn of(zones: &BTreeMap<String, Zone>, ts: f64) -> Aggregate {
        let chosen: Vec<(&String, &Attempt)> = zones
            .iter()
            .map(|(name, z)| (name, z.chosen_attempt()))
            .collect();
        let noises: Vec<crate::model::FilterNoise> =
            chosen.iter().map(|(_, a)| a.noise.identified()).collect();
        let parts: Vec<_> = chosen
            .iter()
            .zip(&noises)
            .map(|((_, a), n)| (&a.state_space, n))
            .collect();
        let agg = validation::aggregate(&parts);
        let ss = agg.state_space;
        let d = crate::discretize::discretize(&ss.a, &ss.b, &agg.process_covariance, ts);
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
            air_nodes: AirNode::of(zones).unwrap_or_default(),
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
    /// The attempt of the chosen structure (the check on load guarantees it).
    pub fn chosen_attempt(&self) -> &Attempt {
        self.attempts
            .iter()
            .find(|a| a.structure == self.chosen)
            .expect("the chosen structure is one of the attempts")
    }
}

impl Noise {
    /// As the `identify` crate takes it.
    pub fn identified(&self) -> crate::model::FilterNoise {
        crate::model::FilterNoise {
            qc: self.process_covariance.clone(),
            r: self.measurement_variance,
            x0: self.x0.clone(),
            p0: self.p0.clone(),
        }
    }
}

/// Why a model.json cannot be used; the caller puts the file's name before it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct ModelError(pub String);

fn bad<T>(message: impl Into<String>) -> Result<T, ModelError> {
    Err(ModelError(message.into()))
}

/// The largest magnitude a model's entry may have squared: the data reader
/// refuses measurements past 1e9, a model's rates, gains and covariances are
/// far smaller, and past it products overflow.
const LARGEST: f64 = 1e9;

impl ControllerModel {
    /// Parse and check a model.json text: a newer [`FORMAT`] is refused, a
    /// file without the field is format 1; every zone's chosen attempt and the
    /// aggregate are checked as [`check_attempt`] and [`check_aggregate`] say.
    pub fn from_json(text: &str) -> Result<ControllerModel, ModelError> {
        let not_ours = |what: String| {
            ModelError(format!(
                "not an fsid model file ({what}); make one with `fsid fit`"
            ))
        };
        let mut keys = serde_json::Deserializer::from_str(text);
        serde_path_to_error::deserialize::<_, UniqueKeys>(&mut keys)
            .map_err(|e| not_ours(at_path(&e)))?;
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| not_ours(e.to_string()))?;
        if let Some(format) = value.get("format").and_then(serde_json::Value::as_u64) {
            if format > u64::from(FORMAT) {
                return bad(format!(
                    "model.json format {format}, written by a newer fsid (this one reads formats 1 to {FORMAT}): update fsid"
                ));
            }
        }
        let mut model: ControllerModel =
            serde_path_to_error::deserialize(value).map_err(|e| not_ours(at_path(&e)))?;
        model.check()?;
        if let Some(agg) = &mut model.aggregate {
            if agg.air_nodes.is_empty() {
                agg.air_nodes = AirNode::of(&model.zones).unwrap_or_default();
            }
        }
        Ok(model)
    }

    /// The model as pretty JSON, ending in a newline, as `fsid fit` writes it.
    pub fn to_json(&self) -> String {
        let mut text = serde_json::to_string_pretty(self).expect("a model serializes");
        text.push('\n');
        text
    }

    /// Everything [`ControllerModel::from_json`] checks after parsing.
    pub fn check(&self) -> Result<(), ModelError> {
        for (zone, z) in &self.zones {
            let Some(a) = z.attempts.iter().find(|a| a.structure == z.chosen) else {
                return bad(format!(
                    "zone `{zone}` chose `{}`, which is not among its attempts",
                    z.chosen
                ));
            };
            check_attempt(a).map_err(|e| {
                ModelError(format!("zone `{zone}`, structure `{}`: {e}", a.structure))
            })?;
            let measured = Kind::Temperature.of(zone);
            if a.state_space.outputs != [measured.as_str()] {
                return bad(format!(
                    "zone `{zone}`: its model's output is {:?}, not `{measured}`: the zone's name and its model disagree",
                    a.state_space.outputs
                ));
            }
        }
        if self.zones.is_empty() {
            return bad("the model has no zones");
        }
        if !(self.sampling_time.is_finite() && self.sampling_time > 0.0) {
            return bad(format!(
                "sampling_time must be a positive number of seconds, not {}",
                self.sampling_time
            ));
        }
        if let Some(agg) = &self.aggregate {
            check_aggregate(agg).map_err(|e| ModelError(format!("aggregate: {e}")))?;
            let mut outputs = agg.state_space.outputs.clone();
            outputs.sort();
            let zones: Vec<String> = self.zones.keys().map(|z| Kind::Temperature.of(z)).collect();
            if outputs != zones {
                return bad(format!(
                    "aggregate: its outputs {outputs:?} are not the zones' {zones:?}"
                ));
            }
        }
        Ok(())
    }
}

/// A serde error with where in the file it is: `zones.living.noise: ...`.
fn at_path<E: std::fmt::Display>(e: &serde_path_to_error::Error<E>) -> String {
    match e.path().to_string().as_str() {
        "." => e.inner().to_string(),
        path => format!("`{path}`: {}", e.inner()),
    }
}

/// Any JSON value, walked to refuse an object that names a key twice
/// (serde_json keeps the last one silently: a hand-merged file would lose a zone).
struct UniqueKeys;

impl<'de> Deserialize<'de> for UniqueKeys {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(UniqueKeys)
    }
}

impl<'de> serde::de::Visitor<'de> for UniqueKeys {
    type Value = UniqueKeys;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E>(self, _: bool) -> Result<Self, E> {
        Ok(self)
    }
    fn visit_i64<E>(self, _: i64) -> Result<Self, E> {
        Ok(self)
    }
    fn visit_u64<E>(self, _: u64) -> Result<Self, E> {
        Ok(self)
    }
    fn visit_f64<E>(self, _: f64) -> Result<Self, E> {
        Ok(self)
    }
    fn visit_str<E>(self, _: &str) -> Result<Self, E> {
        Ok(self)
    }
    fn visit_unit<E>(self) -> Result<Self, E> {
        Ok(self)
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Self, A::Error> {
        while seq.next_element::<UniqueKeys>()?.is_some() {}
        Ok(self)
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Self, A::Error> {
        let mut seen = std::collections::BTreeSet::new();
        while let Some(key) = map.next_key::<String>()? {
            if !seen.insert(key.clone()) {
                return Err(serde::de::Error::custom(format!(
                    "the key `{key}` is given twice"
                )));
            }
            map.next_value::<UniqueKeys>()?;
        }
        Ok(self)
    }
}

/// One zone's model: shapes that agree, one output, finite entries, stable
/// dynamics, a positive measurement variance, covariances as covariances are.
pub fn check_attempt(a: &Attempt) -> Result<(), ModelError> {
    let ss = &a.state_space;
    check_shapes(ss)?;
    let n = ss.n_states();
    let noise = &a.noise;
    if noise.process_covariance.shape() != (n, n)
        || noise.p0.shape() != (n, n)
        || noise.x0.len() != n
    {
        return bad(format!("the noise terms do not match its {n} states"));
    }
    if ss.n_outputs() != 1 {
        return bad(format!(
            "a zone model has one output, this one {}",
            ss.n_outputs()
        ));
    }
    if !(noise.measurement_variance.is_finite() && noise.measurement_variance > 0.0) {
        return bad(format!(
            "measurement_variance must be positive, not {}",
            noise.measurement_variance
        ));
    }
    check_state_space(ss)?;
    check_parameters(&a.parameters)?;
    covariance("noise.process_covariance", &noise.process_covariance, n)?;
    covariance("noise.p0", &noise.p0, n)?;
    finite_vector("noise.x0", &noise.x0)
}

/// Parameters finite, and capacities and resistances (named `C...`, `R...`,
/// as docs/reference/network-toml.md says) positive.
fn check_parameters(parameters: &BTreeMap<String, Parameter>) -> Result<(), ModelError> {
    for (name, p) in parameters {
        if !p.value.is_finite() {
            return bad(format!("parameters.{name}: {} is not a number", p.value));
        }
        let kind = match name.chars().next() {
            Some('C') => "a capacity (J/K)",
            Some('R') => "a resistance (K/W)",
            _ => continue,
        };
        if p.value <= 0.0 {
            return bad(format!(
                "parameters.{name}: {kind} must be positive, not {}",
                p.value
            ));
        }
    }
    Ok(())
}

/// The controller model: consistent shapes, finite entries, covariances
/// positive semidefinite, as the observer and the LP need them.
pub fn check_aggregate(agg: &Aggregate) -> Result<(), ModelError> {
    let ss = &agg.state_space;
    check_shapes(ss)?;
    check_state_space(ss)?;
    let (n, m, p) = (ss.n_states(), ss.n_inputs(), ss.n_outputs());
    if agg.n_states != n || agg.x0.len() != n {
        return bad(format!("n_states and x0 do not match its {n} states"));
    }
    let d = &agg.discrete;
    if d.a.shape() != (n, n) || d.b.shape() != (n, m) {
        return bad(format!(
            "discrete.a and discrete.b must be {n}x{n} and {n}x{m}"
        ));
    }
    if !(d.ts.is_finite() && d.ts > 0.0) {
        return bad(format!("discrete.ts must be positive, not {}", d.ts));
    }
    finite_matrix("discrete.a", &d.a)?;
    finite_matrix("discrete.b", &d.b)?;
    covariance("discrete.process_covariance", &d.process_covariance, n)?;
    covariance("process_covariance", &agg.process_covariance, n)?;
    covariance("measurement_covariance", &agg.measurement_covariance, p)?;
    if agg
        .measurement_covariance
        .diagonal()
        .iter()
        .any(|v| *v <= 0.0)
    {
        return bad("measurement_covariance: every output needs a positive variance");
    }
    covariance("p0", &agg.p0, n)?;
    finite_vector("x0", &agg.x0)?;
    for node in &agg.air_nodes {
        if !ss.states.contains(&node.state) {
            return bad(format!(
                "air_nodes: zone `{}`'s state {} is not among the states",
                node.zone, node.state
            ));
        }
        if !(node.capacity.is_finite() && node.capacity > 0.0) {
            return bad(format!(
                "air_nodes: zone `{}`'s capacity must be a positive number of J/K, not {}",
                node.zone, node.capacity
            ));
        }
    }
    Ok(())
}

/// The matrices' shapes agree with each other and with the names, as
/// `StateSpace::new` requires (serde fills the fields without it).
pub fn check_shapes(ss: &StateSpace) -> Result<(), ModelError> {
    StateSpace::new(
        ss.a.clone(),
        ss.b.clone(),
        ss.c.clone(),
        ss.d.clone(),
        ss.states.clone(),
        ss.inputs.clone(),
        ss.outputs.clone(),
    )
    .map_err(|e| ModelError(e.to_string()))?;
    Ok(())
}

/// Finite entries, and no growing mode: an RC network always leaks its heat.
fn check_state_space(ss: &StateSpace) -> Result<(), ModelError> {
    if ss.n_states() == 0 {
        return bad("state_space has no states");
    }
    for (what, m) in [("A", &ss.a), ("B", &ss.b), ("C", &ss.c), ("D", &ss.d)] {
        finite_matrix(&format!("state_space {what}"), m)?;
    }
    if let Some(l) = ss.a.complex_eigenvalues().iter().find(|l| l.re > 0.0) {
        return bad(format!(
            "state_space A has an eigenvalue {:.3e} with a positive real part: the model is unstable, no RC network is",
            l.re
        ));
    }
    Ok(())
}

fn finite_matrix(what: &str, m: &DMatrix<f64>) -> Result<(), ModelError> {
    finite_vector(what, m.as_slice())
}

fn finite_vector(what: &str, v: &[f64]) -> Result<(), ModelError> {
    let limit = LARGEST * LARGEST;
    match v.iter().find(|x| !(x.is_finite() && x.abs() <= limit)) {
        Some(x) => bad(format!("{what}: entry {x:e} is not a usable number")),
        None => Ok(()),
    }
}

/// A covariance: `n x n`, finite, symmetric and positive semidefinite.
fn covariance(what: &str, m: &DMatrix<f64>, n: usize) -> Result<(), ModelError> {
    if m.shape() != (n, n) {
        return bad(format!(
            "{what} must be {n}x{n}, not {}x{}",
            m.nrows(),
            m.ncols()
        ));
    }
    finite_matrix(what, m)?;
    let scale = m.amax().max(f64::MIN_POSITIVE);
    if (m - m.transpose()).amax() > 1e-9 * scale {
        return bad(format!("{what} is not symmetric"));
    }
    let lowest = m.clone().symmetric_eigenvalues().min();
    if lowest < -1e-9 * scale {
        return bad(format!("{what} is not positive semidefinite (an eigenvalue {lowest:e}): variances cannot be negative"));
    }
    Ok(())
}
