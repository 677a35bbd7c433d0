//! Fitting one building: every zone of its data, every structure asked for,
//! by maximum likelihood on the training rows; each attempt scored on the
//! validation rows by the RMSE of a pure simulation (the paper's criterion),
//! one structure chosen per zone ([`Select`]), and the chosen zone models
//! aggregated into one [`ControllerModel`]. What `fsid fit`, the fleet fit
//! and the Python package share; reading files, parsing windows and drawing
//! progress are the callers' (progress through a [`FitProgress`]).

use fsid_base::signals::{Kind, GAINS_BASIS};
use std::collections::BTreeMap;
use std::ops::Range;
use std::sync::Mutex;

use rayon::prelude::*;

use crate::controller_model::{
    Aggregate, Attempt, ControllerModel, Correlation, DataSource, LikelihoodConvention, Noise,
    Window, Zone, FORMAT,
};
use crate::data::DataError;
use crate::discretize::Hold;
use crate::estimate::{Estimate, Flag, Settings};
use crate::gains::{Calendar, GainsSpec, Profile, WithBasis, ZoneProfile};
use crate::scales::Scales;
use crate::settings::SettingsError;
use crate::structures::file::NetworkStructure;
use crate::structures::{self, Heating, Options, Structure};
use crate::{floor, nesting, selection, validation, StateSpace, ZoneData, ZoneModel};

/// Why a building could not be fitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// About the data; the caller names the data (its file) before it.
    #[error("{0}")]
    Data(String),
    /// A column could not be read: the column source's message, whole.
    #[error("{0}")]
    Column(String),
    /// About the options, whatever the data.
    #[error("{0}")]
    Argument(String),
    /// A setting out of its range, whatever the data.
    #[error("{0}")]
    Setting(#[from] SettingsError),
    /// An option naming what the data do not hold (`zones`, `holds`,
    /// `gain_columns`), by field: the caller names the data before it and
    /// its own flag or keyword for the field.
    #[error("{field} {value}: {why}")]
    Field {
        /// The option's field in [`FitOptions`].
        field: &'static str,
        /// The value given.
        value: String,
        /// What the data hold instead.
        why: String,
    },
}

impl FitError {
    /// The message as one line, with `source` (a file name) before a data error.
    pub fn line(&self, source: &str) -> String {
        self.line_named(source, &|field| field.to_string())
    }

    /// [`FitError::line`] with each field named as `name` says (a front
    /// end's flag or keyword for it).
    pub fn line_named(&self, source: &str, name: &dyn Fn(&str) -> String) -> String {
        match self {
            FitError::Data(m) => format!("{source}: {m}"),
            FitError::Column(m) | FitError::Argument(m) => m.clone(),
            FitError::Setting(e) => e.named(&name(e.field)),
            FitError::Field { field, value, why } => {
                format!("{source}: {} {value}: {why}", name(field))
            }
        }
    }
}

/// Where a building's columns come from: the CLI's table parses a column
/// when first asked for it (a column nobody uses may hold anything), a
/// [`BuildingData`] holds them parsed.
pub trait Columns: Sync {
    /// Seconds of every row, increasing (since the Unix epoch for timestamps).
    fn time(&self) -> &[f64];
    /// The names of every column beside time, in file order.
    fn names(&self) -> Vec<String>;
    /// Whether a column `name` exists (not whether it parses).
    fn has(&self, name: &str) -> bool {
        self.names().iter().any(|n| n == name)
    }
    /// Column `name` as numbers, NaN where missing; an error is one whole line.
    fn column(&self, name: &str) -> Result<Vec<f64>, String>;
}

/// A building's data as plain vectors: time in seconds and named columns.
#[derive(Debug, Clone, PartialEq)]
pub struct BuildingData {
    /// Seconds of every row, strictly increasing.
    pub time: Vec<f64>,
    /// Named columns in fsid's convention (`T_<zone>`, `Q_<zone>`, `Ta`,
    /// `Isol`, ...), each as long as `time`, NaN where missing.
    pub columns: Vec<(String, Vec<f64>)>,
}

impl BuildingData {
    /// Columns as long as `time`, and `time` strictly increasing; the error names the column or row.
    pub fn new(time: Vec<f64>, columns: Vec<(String, Vec<f64>)>) -> Result<Self, FitError> {
        for (name, v) in &columns {
            if v.len() != time.len() {
                return Err(FitError::Data(format!(
                    "column `{name}` has {} rows, the time column {}",
                    v.len(),
                    time.len()
                )));
            }
        }
        if let Some(k) = time.iter().position(|t| !t.is_finite()) {
            return Err(FitError::Data(format!(
                "column `time`, row {}: missing time",
                k + 1
            )));
        }
        if let Some(k) = time.windows(2).position(|w| w[1] <= w[0]) {
            return Err(FitError::Data(format!(
                "column `time`, row {}: time {} does not come after the previous row's {}; rows must be in time order",
                k + 2,
                time[k + 1],
                time[k]
            )));
        }
        Ok(Self { time, columns })
    }
}

impl Columns for BuildingData {
    fn time(&self) -> &[f64] {
        &self.time
    }
    fn names(&self) -> Vec<String> {
        self.columns.iter().map(|(n, _)| n.clone()).collect()
    }
    fn column(&self, name: &str) -> Result<Vec<f64>, String> {
        self.columns
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.clone())
            .ok_or_else(|| format!("missing column `{name}`"))
    }
}

/// The sampling time of `time`, if the samples are regular (within 1 % of the median step).
pub fn sampling_time(time: &[f64]) -> Result<f64, FitError> {
    if time.len() < 2 {
        return Err(FitError::Data(format!(
            "{} rows: too little data",
            time.len()
        )));
    }
    let steps: Vec<f64> = time.windows(2).map(|w| w[1] - w[0]).collect();
    let mut sorted = steps.clone();
    sorted.sort_by(f64::total_cmp);
    let ts = sorted[sorted.len() / 2];
    if let Some(k) = steps.iter().position(|s| (*s - ts).abs() > 0.01 * ts) {
        return Err(FitError::Data(format!(
            "row {}: irregular sampling: {} s since the previous row, but the usual step is {ts} s; resample the file to a fixed step (fsid needs regular samples)",
            k + 2,
            steps[k]
        )));
    }
    Ok(ts)
}

/// A warning where the samples are regular only within [`sampling_time`]'s
/// 1 %: the filter takes every step as `ts`, so a logger's jitter moves each
/// sample by up to that much against its inputs. Below a thousandth of the
/// step (0.9 s in 15 minutes) it is said nothing of.
fn jitter(time: &[f64], ts: f64) -> Option<String> {
    let (k, worst) = time
        .windows(2)
        .map(|w| (w[1] - w[0] - ts).abs())
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    (worst > 1e-3 * ts).then(|| {
        format!(
            "time: the steps vary by up to {worst:.3} s around {ts} s (row {} the most); fsid takes them as regular: resample the file if that much matters",
            k + 2
        )
    })
}

/// How a zone's structure is chosen. With the `clap` feature a
/// `clap::ValueEnum` whose values are [`Select::NAMES`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Select {
    /// The paper's: the simplest within 2 % of the lowest validation simulation RMSE.
    Cv,
    /// Forward selection by likelihood-ratio tests along the nesting, from Ti.
    Lr,
    /// The lowest BIC.
    Bic,
}

impl Select {
    /// The rules' names as `--select` takes them.
    pub const NAMES: [&'static str; 3] = ["cv", "lr", "bic"];

    /// The rule named `s` (one of [`Select::NAMES`]).
    pub fn parse(s: &str) -> Option<Select> {
        match s {
            "cv" => Some(Select::Cv),
            "lr" => Some(Select::Lr),
            "bic" => Some(Select::Bic),
            _ => None,
        }
    }

    /// The rule asked for, or the default: `cv` with a validation window, else `lr`.
    pub fn resolve(asked: Option<Select>, whole_record: bool) -> Result<Select, FitError> {
        match (asked, whole_record) {
            (Some(Select::Cv), true) => Err(FitError::Argument(
                "select cv needs a validation window: with validate none (the whole record) choose select lr or bic".into(),
            )),
            (Some(s), _) => Ok(s),
            (None, true) => Ok(Select::Lr),
            (None, false) => Ok(Select::Cv),
        }
    }
}

/// The rows fitted and the rows scored.
#[derive(Debug, Clone, PartialEq)]
pub struct Windows {
    /// The rows the estimator fits.
    pub train: Range<usize>,
    /// `None`: a fit on the whole record (or the training rows alone), scored in-sample.
    pub validate: Option<Range<usize>>,
}

impl Windows {
    /// `fsid fit`'s default: train on the first half, validate on the second.
    pub fn halves(rows: usize) -> Windows {
        Windows {
            train: 0..rows / 2,
            validate: Some(rows / 2..rows),
        }
    }

    /// Every row fitted, scored in-sample (`--validate none`).
    pub fn whole(rows: usize) -> Windows {
        Windows {
            train: 0..rows,
            validate: None,
        }
    }
}

/// What to fit and how; the defaults are `fsid fit`'s.
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    /// Zones to fit (`T_<zone>` columns). Default: every one.
    pub zones: Vec<String>,
    /// Structures to try, by name. Default: all of [`structures::all`].
    pub structures: Vec<String>,
    /// User RC networks (`fsid fit --structure-file`), fitted besides the
    /// structures named (alone, instead of the defaults). Default none.
    pub networks: Vec<NetworkStructure>,
    /// A second solar aperture `Ae` onto the envelope node. Default off.
    pub envelope_aperture: bool,
    /// Every zone's air coupled to the other zones' measured temperatures. Default off.
    pub coupled: bool,
    /// Starts, seed and the optimiser's limits. Default [`Settings::default`].
    pub settings: Settings,
    /// The selection rule; default `cv` with a validation window, else `lr`.
    pub select: Option<Select>,
    /// Level of the likelihood-ratio tests of [`Select::Lr`]. Default 0.05.
    pub alpha: f64,
    /// Heating columns (`Q_<zone>`, `Thm_<zone>`) of unknown gain. Default none.
    pub gain_columns: Vec<String>,
    /// Standard deviation of the measured state's initial value, K. Default 1 (`sqrt(P0)`).
    pub x0_sigma: f64,
    /// For every input (`None`) or one (by input or column name); the later wins. Default: zero-order.
    pub holds: Vec<(Option<String>, Hold)>,
    /// Zones fitted in parallel. Default on; a fleet turns it off and runs
    /// each building in a rayon pool of one thread, so that the estimator's
    /// own parallel loops (starts, structures of one size) stay on it.
    pub parallel: bool,
    /// A learned profile of heat no column measures ([`crate::gains`]). Default none.
    pub gains: Profile,
    /// How the data's time reads as a time of week. Default: seconds of a
    /// year whose 1 January is a Monday ([`Calendar::default`]).
    pub gains_calendar: Calendar,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            zones: Vec::new(),
            structures: Vec::new(),
            networks: Vec::new(),
            envelope_aperture: false,
            coupled: false,
            settings: Settings::default(),
            select: None,
            alpha: 0.05,
            gain_columns: Vec::new(),
            x0_sigma: crate::model::P0.sqrt(),
            holds: Vec::new(),
            parallel: true,
            gains: Profile::None,
            gains_calendar: Calendar::default(),
        }
    }
}

impl FitOptions {
    /// Fit only these zones (by `T_<zone>`'s name).
    pub fn zones(mut self, zones: Vec<String>) -> Self {
        self.zones = zones;
        self
    }
    /// Try these structures, by name.
    pub fn structures(mut self, structures: Vec<String>) -> Self {
        self.structures = structures;
        self
    }
    /// Fit these user RC networks as well.
    pub fn networks(mut self, networks: Vec<NetworkStructure>) -> Self {
        self.networks = networks;
        self
    }
    /// Latin-hypercube initial guesses per structure.
    pub fn starts(mut self, n: usize) -> Self {
        self.settings = self.settings.starts(n);
        self
    }
    /// Seed of the initial guesses.
    pub fn seed(mut self, seed: u64) -> Self {
        self.settings = self.settings.seed(seed);
        self
    }
    /// The selection rule (`None`: the default for the windows).
    pub fn select(mut self, select: Option<Select>) -> Self {
        self.select = select;
        self
    }
    /// Level of the likelihood-ratio tests of `--select lr`.
    pub fn alpha(mut self, alpha: f64) -> Self {
        self.alpha = alpha;
        self
    }
    /// Standard deviation of the measured state's initial value, K.
    pub fn x0_sigma(mut self, sigma: f64) -> Self {
        self.x0_sigma = sigma;
        self
    }
    /// How inputs are held between samples, every input or one by name.
    pub fn holds(mut self, holds: Vec<(Option<String>, Hold)>) -> Self {
        self.holds = holds;
        self
    }
    /// Whether the zones are fitted in parallel.
    pub fn parallel(mut self, parallel: bool) -> Self {
        self.parallel = parallel;
        self
    }
    /// A second solar aperture onto the envelope node.
    pub fn envelope_aperture(mut self, on: bool) -> Self {
        self.envelope_aperture = on;
        self
    }
    /// Every zone's air coupled to the other zones' measured temperatures.
    pub fn coupled(mut self, on: bool) -> Self {
        self.coupled = on;
        self
    }
    /// Heating columns of unknown gain.
    pub fn gain_columns(mut self, columns: Vec<String>) -> Self {
        self.gain_columns = columns;
        self
    }
    /// A learned gains profile, on the data's calendar.
    pub fn gains(mut self, profile: Profile, calendar: Calendar) -> Self {
        self.gains = profile;
        self.gains_calendar = calendar;
        self
    }
    /// The estimator's settings whole.
    pub fn settings(mut self, settings: Settings) -> Self {
        self.settings = settings;
        self
    }

    /// Every value in its range and every structure known, or the first
    /// that is not, by field; [`fit_building`] asks it first.
    pub fn validate(&self) -> Result<(), SettingsError> {
        self.settings.validate()?;
        if !(self.alpha > 0.0 && self.alpha < 1.0) {
            return Err(SettingsError::new(
                "alpha",
                self.alpha,
                "a level between 0 and 1, such as 0.05",
            ));
        }
        crate::settings::positive_to("x0_sigma", self.x0_sigma, MAX_X0_SIGMA, " K")?;
        match chosen_structures(&self.structures, &self.networks) {
            Err(FitError::Setting(e)) => Err(e),
            _ => Ok(()),
        }
    }
}

/// The largest standard deviation of a measured state's initial value, K:
/// past it the variance's square overflows the filter's arithmetic.
pub const MAX_X0_SIGMA: f64 = 1e3;

/// Told how the fit goes, for a progress bar; every method may be called from several threads.
pub trait FitProgress: Sync {
    /// Something to distrust, found before fitting (one line, no file name).
    fn warning(&self, _line: &str) {}
    /// Before any fitting: how many structure fits there will be.
    fn planned(&self, _fits: usize) {}
    /// A zone's structures are being fitted.
    fn zone(&self, _zone: &str) {}
    /// `n` more structure fits done.
    fn done(&self, _n: usize) {}
}

/// Progress that goes nowhere.
pub struct Silent;
impl FitProgress for Silent {}

/// A fitted building: its model and what the caller should warn about.
#[derive(Debug, Clone)]
pub struct Fitted {
    /// The model file's content: every zone's attempts, the choice, the aggregate.
    pub model: ControllerModel,
    /// One line each (no file name), e.g. an input that never changes.
    pub warnings: Vec<String>,
}

/// One zone's data as the estimator takes it, with where it came from.
struct ZoneJob {
    zone: String,
    /// The whole record; the estimator sees the training rows of it (`data`).
    record: ZoneData,
    data: ZoneData,
    /// Bounds and start ranges from the training data, shared by every structure.
    scales: Scales,
    options: Options,
    /// Neighbour temperature inputs of a coupled model (`T_<zone>`).
    neighbours: Vec<String>,
    columns: BTreeMap<String, String>,
}

/// Fit every zone of `data` on `windows` as `options` say.
///
/// A room of one capacity `Ci` behind one resistance `Ria` to the outside,
/// simulated exactly (the zero-order hold of `Ci dT/dt = (Ta - T)/Ria + Q +
/// Aw Isol`) with 0.1 K of measurement noise, is fitted back as `Ti`, the
/// structure that it is, and its parameters are recovered:
///
/// ```
/// use identify::building::{fit_building, BuildingData, FitOptions, Silent, Windows};
///
/// let (ci, ria, aw): (f64, f64, f64) = (5.0e6, 5.0e-3, 2.0); // J/K, K/W, m2
/// let (ts, n): (f64, usize) = (900.0, 4 * 24 * 14); // two weeks every 15 minutes
/// let a = (-ts / (ria * ci)).exp();
/// let mut noise = 12345_u64; // a fixed sequence, uniform on [-0.17, 0.17] K: 0.1 K rms
/// let mut uniform = move || {
///     noise = noise.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
///     (noise >> 11) as f64 / (1u64 << 53) as f64 - 0.5
/// };
/// let (mut time, mut t_room, mut q, mut ta, mut isol) = (vec![], vec![], vec![], vec![], vec![]);
/// let mut x = 15.0;
/// for k in 0..n {
///     let hour = (k as f64 * ts / 3600.0) % 24.0;
///     let day = std::f64::consts::TAU * hour / 24.0;
///     let (ta_k, sun) = (5.0 - 4.0 * day.cos(), (-1500.0 * day.cos()).max(0.0).min(400.0));
///     let q_k = if (k / 5) % 3 == 0 { 3000.0 } else { 0.0 }; // on 75 minutes in 225
///     time.push(k as f64 * ts);
///     t_room.push(x + 0.34 * uniform());
///     (q.push(q_k), ta.push(ta_k), isol.push(sun));
///     x = a * x + (1.0 - a) * (ta_k + ria * (q_k + aw * sun)); // held over the step
/// }
/// let columns = vec![
///     ("T_room".to_string(), t_room),
///     ("Q_room".to_string(), q),
///     ("Ta".to_string(), ta),
///     ("Isol".to_string(), isol),
/// ];
/// let data = BuildingData::new(time, columns).unwrap();
/// let options = FitOptions::default().structures(vec!["Ti".into()]).starts(2);
/// let fitted = fit_building(&data, ts, &Windows::halves(n), &options, &Silent).unwrap();
///
/// let room = &fitted.model.zones["room"];
/// let p = &room.chosen_attempt().parameters;
/// assert_eq!(room.chosen, "Ti");
/// assert!((p["Ria"].value / ria - 1.0).abs() < 0.03, "Ria {}", p["Ria"].value);
/// assert!((p["Ci"].value / ci - 1.0).abs() < 0.05, "Ci {}", p["Ci"].value);
/// assert!((p["Aw"].value / aw - 1.0).abs() < 0.1, "Aw {}", p["Aw"].value);
/// assert!(fitted.model.aggregate.is_some()); // the controller model
/// ```
pub fn fit_building(
    data: &impl Columns,
    ts: f64,
    windows: &Windows,
    options: &FitOptions,
    progress: &dyn FitProgress,
) -> Result<Fitted, FitError> {
    options.validate()?;
    let spec = GainsSpec::new(options.gains, options.gains_calendar);
    let data = &WithBasis::new(data, spec.as_ref());
    let whole = windows.validate.is_none();
    let select = Select::resolve(options.select, whole)?;
    let rows = windows.train.clone();
    // Without a validation window the scores are taken on the training rows, in-sample.
    let scored = windows.validate.clone().unwrap_or(rows.clone());
    let zones = zones(data, &options.zones)?;
    check_gain_columns(data, &zones, &options.gain_columns)?;
    let structures = chosen_structures(&options.structures, &options.networks)?;
    let mut jobs: Vec<ZoneJob> = zones
        .iter()
        .map(|z| zone_job(data, z, ts, rows.clone(), options))
        .collect::<Result<_, _>>()?;
    for job in &mut jobs {
        network_columns(data, job, &structures, rows.clone())?;
    }
    check_holds(&jobs, &options.holds)?;
    if options.coupled {
        check_separate_heating(&jobs)?;
    }
    let mut warnings: Vec<String> = jitter(data.time(), ts).into_iter().collect();
    for w in &warnings {
        progress.warning(w);
    }
    for job in &jobs {
        let names: Vec<String> = job.columns.keys().cloned().collect();
        job.record
            .input_matrix(&names)
            .map_err(|e| data_error(job, 0, e))?;
        for w in constant_inputs(job) {
            progress.warning(&w);
            warnings.push(w);
        }
    }
    progress.planned(jobs.len() * structures.len());
    let fit_zone = |job: &ZoneJob| fit_zone(job, &structures, options, &rows, &scored, progress);
    let per_zone: Vec<Result<Vec<Attempt>, FitError>> = if options.parallel {
        jobs.par_iter().map(fit_zone).collect()
    } else {
        jobs.iter().map(fit_zone).collect()
    };
    let time = data.time();
    let window = |r: &Range<usize>| Window {
        from: time[r.start],
        to: time[r.end - 1] + ts,
    };
    let mut model = ControllerModel {
        format: FORMAT,
        fsid_version: env!("CARGO_PKG_VERSION").to_string(),
        data: DataSource {
            file: String::new(),
            sha256: String::new(),
            rows: time.len(),
        },
        sampling_time: ts,
        train: window(&rows),
        validate: windows.validate.as_ref().map(window),
        log_likelihood: LikelihoodConvention::of(options.x0_sigma),
        zones: BTreeMap::new(),
        aggregate: None,
        gains: None,
    };
    // Measured gains are forecast by their own profile: the fit's, else daily.
    let regression = spec
        .clone()
        .or_else(|| GainsSpec::new(Profile::Daily, options.gains_calendar));
    for (job, attempts) in jobs.iter().zip(per_zone) {
        let mut zone = zone_of(job, attempts?, select, options.alpha, &scored);
        if let Some(s) = &spec {
            zone.gains_profile = ZoneProfile::of_attempt(s, zone.chosen_attempt(), ts);
        }
        zone.measured_gains_profile =
            measured_gains(job, regression.as_ref(), &time[rows.clone()], ts);
        if let Some(w) = absurd_capacity(&job.zone, zone.chosen_attempt()) {
            progress.warning(&w);
            warnings.push(w);
        }
        model.zones.insert(job.zone.clone(), zone);
    }
    model.aggregate = Some(Aggregate::of(&model.zones, ts));
    let measured = model
        .zones
        .values()
        .any(|z| z.measured_gains_profile.is_some());
    model.gains = if measured { regression } else { spec };
    Ok(Fitted { model, warnings })
}

/// The regression of a zone's measured gains (`Qg_<zone>`) on the profile's
/// signals over the training rows, where the zone has the column.
fn measured_gains(
    job: &ZoneJob,
    spec: Option<&GainsSpec>,
    time: &[f64],
    ts: f64,
) -> Option<ZoneProfile> {
    let q = job.data.input("Qg")?;
    ZoneProfile::regression(spec?, time, q, ts)
}

/// Every structure of one zone, in nesting order; the first failure is the zone's error.
fn fit_zone(
    job: &ZoneJob,
    structures: &[&dyn Structure],
    options: &FitOptions,
    rows: &Range<usize>,
    scored: &Range<usize>,
    progress: &dyn FitProgress,
) -> Result<Vec<Attempt>, FitError> {
    let gains: Vec<String> = options
        .gains
        .basis()
        .iter()
        .map(|s| s.to_string())
        .collect();
    let model_of = |s: &dyn Structure| {
        ZoneModel::with_gains(s, job.options, &job.neighbours, &gains, &job.scales)
            .x0_sigma(options.x0_sigma)
            .held(|input| hold_of(&options.holds, input, &job.columns[input]))
    };
    let models: Vec<ZoneModel> = structures.iter().map(|s| model_of(*s)).collect();
    let helpers = nested_helpers(&models, structures, model_of);
    progress.zone(&job.zone);
    let mut results = nesting::fit_nested(
        &[&models[..], &helpers].concat(),
        &job.data,
        &options.settings,
    );
    results.truncate(models.len());
    progress.done(models.len());
    let failure = Mutex::new(None);
    let mut attempts = Vec::new();
    for (model, result) in models.iter().zip(results) {
        match result {
            Ok(est) => attempts.push(attempt(job, model, &est, rows.clone(), scored.clone())),
            Err(e) => {
                failure
                    .lock()
                    .expect("no panic holds it")
                    .get_or_insert_with(|| data_error(job, rows.start, e));
            }
        }
    }
    match failure.into_inner().expect("no panic holds it") {
        Some(e) => Err(e),
        None => Ok(attempts),
    }
}

/// The built-in structures that some model of `models` nests and that are
/// not fitted anyway: fitted too (and not reported), so that a structure
/// asked alone starts, as among the defaults, from the optima of the chain
/// below it. (`--structure TiTeTh` alone, its eight random starts, reached
/// lnL -1391.8 on blg_1 at seeds 1 and 2 against -1362.5 through the chain.)
fn nested_helpers(
    models: &[ZoneModel],
    asked: &[&dyn Structure],
    model_of: impl Fn(&dyn Structure) -> ZoneModel,
) -> Vec<ZoneModel> {
    structures::library()
        .into_iter()
        .filter(|s| !asked.iter().any(|a| a.name() == s.name()))
        .map(model_of)
        .filter(|h| models.iter().any(|m| nesting::nests(m, h)))
        .collect()
}

/// A zone's attempts made a [`Zone`]: the choice, its criterion and the flags.
fn zone_of(
    job: &ZoneJob,
    attempts: Vec<Attempt>,
    select: Select,
    alpha: f64,
    scored: &Range<usize>,
) -> Zone {
    let (chosen, criterion) = choose(&attempts, select, alpha);
    let worse_than_mean = worse_than_mean(&attempts, &chosen, &job.record.y[scored.clone()]);
    let nesting_ok = !attempts
        .iter()
        .flat_map(|a| &a.flags)
        .any(|f| matches!(f, Flag::BelowNested { .. }));
    Zone {
        chosen,
        criterion,
        columns: job.columns.clone(),
        measured: Kind::Temperature.of(&job.zone),
        nesting_ok,
        worse_than_mean,
        attempts,
        gains_profile: None,
        measured_gains_profile: None,
    }
}

/// The least heat capacity a zone's air node can have, J/K: the air of a
/// small room (10 m3 at 1.2 kJ/(m3 K)) is about 12 kJ/K, furniture adds more.
pub const LEAST_AIR_CAPACITY: f64 = 1e4;

/// A warning if the chosen model's estimated air capacity `Ci` is below
/// [`LEAST_AIR_CAPACITY`]: most likely a time column in hours (or minutes)
/// read as seconds, which makes every capacity 3600 (or 60) times too small.
/// A held `Ci` (heating of unknown gain) says nothing about the data.
fn absurd_capacity(zone: &str, chosen: &Attempt) -> Option<String> {
    let ci = chosen.parameters.get("Ci").filter(|p| !p.fixed)?;
    (ci.value < LEAST_AIR_CAPACITY).then(|| {
        format!(
            "zone `{zone}`: {} fitted Ci = {:.3e} J/K, below the {:.0} kJ/K of the air of a small room: if the time column is in hours (or minutes), say so with --time-unit h (or min)",
            chosen.structure,
            ci.value,
            LEAST_AIR_CAPACITY / 1e3
        )
    })
}

/// The hold of one input: the last `--hold` that names it (by input or
/// column name) or names none; zero-order by default.
fn hold_of(holds: &[(Option<String>, Hold)], input: &str, column: &str) -> Hold {
    holds
        .iter()
        .rev()
        .find(|(name, _)| name.as_deref().is_none_or(|n| n == input || n == column))
        .map_or(Hold::Zoh, |(_, h)| *h)
}

/// Above this correlation two zones' heat inputs count as one signal.
const SAME_HEATING: f64 = 0.999;

/// A coupled fit needs each zone heated on its own: where two zones' heat
/// moves as one signal (one thermostat for the house, the heat split by
/// floor area), a zone's own heat and its neighbours' (through their
/// temperatures) cannot be told apart. The fit then lets neighbours stand in
/// for the zone's own heater, and an MPC that heats zones apart leaves the
/// zone cold (the built-in house's kitchen: 290 K h in a week).
fn check_separate_heating(jobs: &[ZoneJob]) -> Result<(), FitError> {
    let heat: Vec<(&str, &[f64])> = jobs
        .iter()
        .filter_map(|j| {
            let input = ["Q", "Thm", "U"]
                .into_iter()
                .find(|i| j.columns.contains_key(*i))?;
            Some((j.columns[input].as_str(), j.data.input(input)?))
        })
        .collect();
    for (i, (a, qa)) in heat.iter().enumerate() {
        for (b, qb) in &heat[i + 1..] {
            let r = correlation(qa, qb);
            if r > SAME_HEATING {
                return Err(FitError::Field {
                    field: "coupled",
                    value: "true".into(),
                    why: format!(
                        "the heat inputs `{a}` and `{b}` move as one signal over the training window (correlation {r:.4}): a coupled fit cannot tell a zone's own heat from its neighbours'; fit the zones uncoupled, or record data with each zone heated on its own"
                    ),
                });
            }
        }
    }
    Ok(())
}

/// Pearson's correlation over the samples finite in both; 0 where either is constant.
fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let pairs: Vec<(f64, f64)> = a
        .iter()
        .zip(b)
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|(x, y)| (*x, *y))
        .collect();
    let n = pairs.len().max(1) as f64;
    let (ma, mb) = pairs
        .iter()
        .fold((0.0, 0.0), |(sa, sb), (x, y)| (sa + x / n, sb + y / n));
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in &pairs {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    if saa <= 0.0 || sbb <= 0.0 {
        return 0.0;
    }
    sab / (saa * sbb).sqrt()
}

/// `--hold NAME=...` must name an input of the zones fitted.
fn check_holds(jobs: &[ZoneJob], holds: &[(Option<String>, Hold)]) -> Result<(), FitError> {
    for name in holds.iter().filter_map(|(n, _)| n.as_ref()) {
        let known = jobs
            .iter()
            .any(|j| j.columns.iter().any(|(i, c)| i == name || c == name));
        if !known {
            let inputs: std::collections::BTreeSet<&String> =
                jobs.iter().flat_map(|j| j.columns.values()).collect();
            return Err(FitError::Field {
                field: "holds",
                value: format!("{name}=..."),
                why: format!(
                    "no input of that name (inputs: {})",
                    inputs.into_iter().cloned().collect::<Vec<_>>().join(", ")
                ),
            });
        }
    }
    Ok(())
}

/// The zones: every `T_<zone>` column, or those named by `asked`.
fn zones(data: &impl Columns, asked: &[String]) -> Result<Vec<String>, FitError> {
    // `T_` alone (a zone name lost in an export) would drop that zone unseen.
    let prefixes: Vec<&str> = Kind::ALL.iter().map(|k| k.prefix()).collect();
    if let Some(bare) = data.names().iter().find(|n| prefixes.contains(&n.as_str())) {
        return Err(FitError::Data(format!(
            "column `{bare}` names no zone: call it {bare}<zone>, e.g. {bare}living"
        )));
    }
    let found = all_zones(data);
    if found.is_empty() {
        return Err(FitError::Data(
            "no zone temperature column `T_<zone>`; rename yours, e.g. yTi to T_living".into(),
        ));
    }
    if asked.is_empty() {
        return Ok(found);
    }
    for z in asked {
        if !found.contains(z) {
            return Err(FitError::Field {
                field: "zones",
                value: z.clone(),
                why: format!(
                    "no column `T_{z}` (zones in the file: {})",
                    found.join(", ")
                ),
            });
        }
    }
    Ok(asked.to_vec())
}

/// Every zone of the data: the `<zone>` of each `T_<zone>` column.
pub fn all_zones(data: &impl Columns) -> Vec<String> {
    data.names()
        .iter()
        .filter_map(|n| Kind::Temperature.zone(n))
        .map(str::to_string)
        .collect()
}

/// The structures named and the user's networks, or the defaults.
pub fn chosen_structures<'a>(
    asked: &[String],
    networks: &'a [NetworkStructure],
) -> Result<Vec<&'a dyn Structure>, FitError> {
    if asked.is_empty() && networks.is_empty() {
        return Ok(structures::all());
    }
    for (i, net) in networks.iter().enumerate() {
        let clash = asked.iter().any(|a| a.eq_ignore_ascii_case(net.name()))
            || networks[..i].iter().any(|o| o.name() == net.name());
        if clash {
            return Err(FitError::Argument(format!(
                "networks: network `{}` has the name of another structure fitted; rename it",
                net.name()
            )));
        }
    }
    let named: Vec<&'a dyn Structure> = asked
        .iter()
        .map(|name| {
            structures::by_name(name).ok_or_else(|| {
                FitError::Setting(SettingsError::new(
                    "structures",
                    name,
                    format!(
                        "one of {} (unknown structure)",
                        structures::names().join(", ")
                    ),
                ))
            })
        })
        .collect::<Result<_, _>>()?;
    Ok(named
        .into_iter()
        .chain(networks.iter().map(|n| n as &dyn Structure))
        .collect())
}

/// Inputs of a network beyond the zone's own (`Ta`, `Isol`, its heating,
/// neighbours) are the data's columns of that name; any other is an error.
fn network_columns(
    data: &impl Columns,
    job: &mut ZoneJob,
    structures: &[&dyn Structure],
    rows: Range<usize>,
) -> Result<(), FitError> {
    for s in structures {
        for input in s.network(job.options).inputs() {
            if job.columns.contains_key(input) {
                continue;
            }
            if !data.has(input) {
                return Err(FitError::Data(format!(
                    "structure `{}`: input `{input}`: zone `{}` has no such input (its inputs: {}) and the data no such column",
                    s.name(),
                    job.zone,
                    job.columns.keys().cloned().collect::<Vec<_>>().join(", ")
                )));
            }
            let column = data.column(input).map_err(FitError::Column)?;
            job.columns.insert(input.clone(), input.clone());
            job.record.inputs.push((input.clone(), column));
            job.data = job.record.slice(rows.clone());
        }
    }
    Ok(())
}

fn zone_job(
    data: &impl Columns,
    zone: &str,
    ts: f64,
    rows: Range<usize>,
    options: &FitOptions,
) -> Result<ZoneJob, FitError> {
    let neighbours: Vec<String> = if options.coupled {
        all_zones(data)
            .into_iter()
            .filter(|o| o != zone)
            .map(|o| Kind::Temperature.of(&o))
            .collect()
    } else {
        Vec::new()
    };
    let (heat_column, heating) = heating_column(data, zone, &options.gain_columns)?;
    let heat_input = match heating {
        Heating::Power => "Q",
        Heating::Medium => "Thm",
        Heating::Gain => "U",
    };
    let mut columns = BTreeMap::new();
    columns.insert("Ta".to_string(), "Ta".to_string());
    columns.insert("Isol".to_string(), "Isol".to_string());
    columns.insert(heat_input.to_string(), heat_column);
    for n in &neighbours {
        columns.insert(n.clone(), n.clone());
    }
    let gains = Kind::Gains.of(zone);
    let internal_gains = data.has(&gains);
    if internal_gains {
        columns.insert("Qg".to_string(), gains);
    }
    for signal in options.gains.basis() {
        columns.insert(signal.to_string(), signal.to_string());
    }
    let y = data
        .column(&Kind::Temperature.of(zone))
        .map_err(FitError::Column)?;
    let mut inputs = Vec::new();
    for (input, column) in &columns {
        inputs.push((
            input.clone(),
            data.column(column).map_err(FitError::Column)?,
        ));
    }
    let record = ZoneData { ts, y, inputs };
    let train = record.slice(rows);
    Ok(ZoneJob {
        zone: zone.to_string(),
        scales: Scales::from_data(&train),
        data: train,
        record,
        options: Options {
            heating,
            envelope_aperture: options.envelope_aperture,
            internal_gains,
        },
        neighbours,
        columns,
    })
}

/// The zone's heating column and how it enters: `U_<zone>`, or a `Q_<zone>`
/// or `Thm_<zone>` named by `--gain`, through an estimated gain; else
/// `Q_<zone>` as a heat flow, `Thm_<zone>` as a medium temperature.
fn heating_column(
    data: &impl Columns,
    zone: &str,
    gain_columns: &[String],
) -> Result<(String, Heating), FitError> {
    let (q, thm, u) = (
        Kind::Heat.of(zone),
        Kind::MediumTemperature.of(zone),
        Kind::HeatingSignal.of(zone),
    );
    if let Some(c) = [&q, &thm].into_iter().find(|c| gain_columns.contains(c)) {
        return Ok((c.clone(), Heating::Gain));
    }
    Ok(if data.has(&u) {
        (u, Heating::Gain)
    } else if data.has(&q) {
        (q, Heating::Power)
    } else if data.has(&thm) {
        (thm, Heating::Medium)
    } else {
        return Err(FitError::Data(format!("zone `{zone}` has no heating column: expected `Q_{zone}` (W), `Thm_{zone}` (degC) or `U_{zone}` (a heating signal of unknown gain)")));
    })
}

/// `--gain` must name heating columns of the zones fitted.
fn check_gain_columns(
    data: &impl Columns,
    zones: &[String],
    gain_columns: &[String],
) -> Result<(), FitError> {
    for c in gain_columns {
        let known = zones
            .iter()
            .any(|z| *c == Kind::Heat.of(z) || *c == Kind::MediumTemperature.of(z));
        if !known {
            let why = if data.has(c) {
                "it is not the heating column `Q_<zone>` or `Thm_<zone>` of a zone fitted"
            } else {
                "the file has no such column (after renames)"
            };
            return Err(FitError::Field {
                field: "gain_columns",
                value: c.clone(),
                why: why.into(),
            });
        }
    }
    Ok(())
}

/// A line for every input that never changes in the training rows.
fn constant_inputs(job: &ZoneJob) -> Vec<String> {
    job.data
        .constant_inputs()
        .into_iter()
        // Known internal gains carry no parameter: constant, they are still known heat.
        .filter(|input| input != "Qg" && input != GAINS_BASIS[0])
        .map(|input| {
            let what = match input.as_str() {
                "Isol" => "the solar aperture Aw",
                "Ta" => "the resistances to ambient",
                n if Kind::Temperature.zone(n).is_some() => "the coupling resistance",
                _ => "the heating parameters",
            };
            format!(
                "column `{}` never changes in the training window: {what} cannot be identified",
                job.columns[&input]
            )
        })
        .collect()
}

/// An estimator data error as a line naming column and row.
fn data_error(job: &ZoneJob, first_row: usize, e: DataError) -> FitError {
    FitError::Data(match e {
        DataError::InputGap { name, index } => format!(
            "column `{}`, row {}: missing value in an input; inputs must be complete (only temperatures may have gaps)",
            job.columns[&name],
            first_row + index + 1
        ),
        DataError::TooShort { got, needed, params } => format!(
            "zone `{}`: too little data: {got} measured samples of `T_{}` in the training window, at least {needed} needed for {params} parameters",
            job.zone,
            job.zone
        ),
        other => format!("zone `{}`: {other}", job.zone),
    })
}

fn attempt(
    job: &ZoneJob,
    model: &ZoneModel,
    est: &Estimate,
    train: Range<usize>,
    validate: Range<usize>,
) -> Attempt {
    let ss = model.state_space(&est.theta);
    let u = job
        .record
        .input_matrix(model.network.inputs())
        .expect("inputs checked before fitting");
    let data = floor::Scored {
        holds: model.holds(),
        ts: job.data.ts,
        u: &u,
        y: &job.record.y,
        train: train.clone(),
    };
    let (noise, floor) = match floor::floor(&ss, &model.noise(&est.theta), &data, validate.clone())
    {
        Some((noise, f)) => (noise, Some(f)),
        None => (model.noise(&est.theta), None),
    };
    let scores = validation::scores(
        &ss,
        &noise,
        model.holds(),
        job.data.ts,
        &u,
        &job.record.y,
        train,
        validate,
    )
    .expect("the estimate's likelihood was finite, so its filter runs")
    .scores;
    let hold = model
        .network
        .inputs()
        .iter()
        .zip(model.holds())
        .map(|(i, h)| (job.columns[i].clone(), *h))
        .collect();
    let one_step_rmse = model
        .filter_run(&est.theta, &job.data)
        .map(|run| validation::rms(run.innovations.as_slice()))
        .expect("inputs checked before fitting");
    Attempt {
        structure: est.structure.clone(),
        n_states: model.n_states(),
        log_likelihood: est.log_likelihood,
        n_parameters: est.n_free,
        aic: est.aic,
        bic: est.bic,
        one_step_rmse,
        scores,
        seconds: est.seconds,
        parameters: est
            .names
            .iter()
            .cloned()
            .zip(est.parameters.iter().cloned())
            .collect(),
        correlation: est.correlation.as_ref().map(|m| Correlation {
            names: est.free_names.clone(),
            matrix: m.clone(),
        }),
        flags: est.flags.clone(),
        starts: est.starts.clone(),
        state_space: zone_names(ss, job),
        hold,
        noise: Noise {
            process_covariance: noise.qc,
            measurement_variance: noise.r,
            x0: noise.x0,
            p0: noise.p0,
            floor,
        },
    }
}

/// The structure's generic names made the zone's: `Ti` -> `Ti_living`, `Q` -> `Q_living`, output `T_living`.
fn zone_names(mut ss: StateSpace, job: &ZoneJob) -> StateSpace {
    ss.states = ss
        .states
        .iter()
        .map(|s| format!("{s}_{}", job.zone))
        .collect();
    ss.inputs = ss.inputs.iter().map(|i| job.columns[i].clone()).collect();
    ss.outputs = vec![Kind::Temperature.of(&job.zone)];
    ss
}

/// Validation RMSEs within this share of the best count as equally good.
const PARSIMONY: f64 = 0.02;

/// The structure chosen by `select`, and the criterion as model.json records it.
pub fn choose(attempts: &[Attempt], select: Select, alpha: f64) -> (String, String) {
    match select {
        Select::Cv => (choose_cv(attempts), "rmse_sim_validation".into()),
        Select::Lr => {
            let (chosen, _) = selection::forward_lr(&candidates(attempts), alpha);
            (name_of(attempts, chosen), format!("lr (alpha {alpha})"))
        }
        Select::Bic => (
            name_of(attempts, selection::min_bic(&candidates(attempts))),
            "bic".into(),
        ),
    }
}

fn name_of(attempts: &[Attempt], i: Option<usize>) -> String {
    i.map(|i| attempts[i].structure.clone())
        .unwrap_or_else(|| choose_cv(attempts))
}

fn candidates(attempts: &[Attempt]) -> Vec<selection::Candidate> {
    attempts
        .iter()
        .map(|a| selection::Candidate {
            structure: a.structure.clone(),
            states: a.state_space.states.clone(),
            parameters: a.parameters.keys().cloned().collect(),
            log_likelihood: a.log_likelihood,
            n_free: a.n_parameters,
            n_at_bound: a
                .parameters
                .values()
                .filter(|p| p.at_bound && !p.fixed)
                .count(),
            bic: a.bic,
            failed: a.flags.iter().any(Flag::is_failure),
        })
        .collect()
}

/// The cross-validated choice: among attempts whose estimation did not fail
/// (some start converged; among all, if none did), the simplest one (fewest states, then fewest
/// parameters) whose validation simulation RMSE is within 2 % of the best. A
/// structure that nests the truth fits as well to the last decimal; this keeps
/// the choice from turning on noise. A singular Hessian does not exclude an
/// attempt: it flags an unidentified parameter, while the attempt's
/// likelihood and validation stand; the validation decides.
pub fn choose_cv(attempts: &[Attempt]) -> String {
    let ok = |a: &&Attempt| !a.flags.iter().any(Flag::is_failure);
    let pool: Vec<&Attempt> = if attempts.iter().any(|a| ok(&a)) {
        attempts.iter().filter(ok).collect()
    } else {
        attempts.iter().collect()
    };
    let rmse = |a: &&Attempt| a.scores.rmse_sim_validation;
    let best = pool.iter().map(rmse).fold(f64::INFINITY, f64::min);
    pool.iter()
        .filter(|a| rmse(a) <= best * (1.0 + PARSIMONY))
        .min_by(|a, b| {
            (a.n_states, a.n_parameters)
                .cmp(&(b.n_states, b.n_parameters))
                .then(rmse(a).total_cmp(&rmse(b)))
        })
        .map(|a| a.structure.clone())
        .unwrap_or_default()
}

/// Whether the chosen structure's simulation RMSE exceeds the standard
/// deviation of the measured data it is scored on: predicting their mean would do better.
fn worse_than_mean(attempts: &[Attempt], chosen: &str, measured: &[f64]) -> bool {
    let y: Vec<f64> = measured.iter().copied().filter(|v| v.is_finite()).collect();
    if y.len() < 2 {
        return false;
    }
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    let sd = (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / y.len() as f64).sqrt();
    attempts
        .iter()
        .find(|a| a.structure == chosen)
        .is_some_and(|a| a.scores.rmse_sim_validation > sd)
}
