//! Maximum-likelihood estimation of a [`ZoneModel`], written once for every
//! structure: the negative log-likelihood is an argmin cost function over the
//! free coordinates, minimised by argmin's trust-region method (Steihaug's
//! conjugate gradients) from several Latin-hypercube starts. Its Hessian is the
//! Fisher information of the innovations, which the filter accumulates in the
//! same pass (Fisher scoring): always positive semidefinite, and close to the
//! true Hessian at the optimum. (Line-search quasi-Newton methods were tried first: the
//! likelihood is so steep in the capacities that their first, unscaled step
//! throws the parameters to e^30.)
//! at the best optimum the Hessian (central differences of the exact
//! gradient) gives standard errors and correlations, and flags tell the user
//! what to distrust.

use std::cell::RefCell;
use std::time::Instant;

use argmin::core::{
    CostFunction, Error, Executor, Gradient, Hessian, IterState, Problem, Solver, State,
    TerminationReason, TerminationStatus, KV,
};
use argmin::solver::trustregion::{Steihaug, TrustRegion};
use nalgebra::{DMatrix, DVector};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::data::{DataError, ZoneData};
use crate::discretize::Discretized;
use crate::model::ZoneModel;
use crate::settings::SettingsError;

/// Estimation settings; the defaults are what `fsid fit` uses.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Initial guesses per structure. Default 8.
    pub starts: usize,
    /// Seed of the Latin-hypercube draw. Default 0.
    pub seed: u64,
    /// Trust-region iterations per start. Default 200.
    pub max_iters: u64,
    /// A start has converged when the largest entry of the gradient of `-ln L`
    /// per sample (free coordinates) falls below this. Default 1e-6.
    pub tolerance_grad: f64,
    /// |correlation| above which two parameters are flagged as a ridge. Default 0.99.
    pub ridge: f64,
    /// Every start runs this many iterations; then only the [`Settings::finalists`]
    /// best and the warm starts go on to `max_iters` (successive halving: the
    /// starts that crawl for a hundred iterations to an optimum another start
    /// already holds are the bulk of the work otherwise), racing the best. Default 20.
    pub screen_iters: u64,
    /// Starts that go on after the screen. Default 2.
    pub finalists: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            starts: 8,
            seed: 0,
            max_iters: 200,
            tolerance_grad: 1e-6,
            ridge: 0.99,
            screen_iters: 20,
            finalists: 2,
        }
    }
}

/// The most starts per structure: past this the Latin hypercube alone
/// (starts x parameters) outgrows memory and the screen a day's work.
pub const MAX_STARTS: usize = 10_000;
/// The most trust-region iterations per start.
pub const MAX_ITERS: u64 = 100_000;

impl Settings {
    /// Latin-hypercube initial guesses (checked by [`Settings::validate`]:
    /// 1 to [`MAX_STARTS`]).
    pub fn starts(mut self, n: usize) -> Self {
        self.starts = n;
        self
    }
    /// Seed of the initial guesses.
    pub fn seed(mut self, s: u64) -> Self {
        self.seed = s;
        self
    }
    /// Trust-region iterations per start.
    pub fn max_iters(mut self, n: u64) -> Self {
        self.max_iters = n;
        self
    }
    /// The convergence threshold of the gradient per sample.
    pub fn tolerance_grad(mut self, t: f64) -> Self {
        self.tolerance_grad = t;
        self
    }
    /// |correlation| above which two parameters are flagged as a ridge.
    pub fn ridge(mut self, r: f64) -> Self {
        self.ridge = r;
        self
    }
    /// Iterations every start runs before the finalists are chosen.
    pub fn screen_iters(mut self, n: u64) -> Self {
        self.screen_iters = n;
        self
    }
    /// Starts that go on after the screen.
    pub fn finalists(mut self, n: usize) -> Self {
        self.finalists = n;
        self
    }

    /// Every value in its range, or the first that is not, by field.
    pub fn validate(&self) -> Result<(), SettingsError> {
        use crate::settings::{count, positive_to};
        count("starts", self.starts, 1, MAX_STARTS, "starts")?;
        if !(1..=MAX_ITERS).contains(&self.max_iters) {
            return Err(SettingsError::new(
                "max_iters",
                self.max_iters,
                format!("1 to {MAX_ITERS} iterations"),
            ));
        }
        if self.screen_iters > self.max_iters {
            return Err(SettingsError::new(
                "screen_iters",
                self.screen_iters,
                format!("at most max_iters ({})", self.max_iters),
            ));
        }
        positive_to("tolerance_grad", self.tolerance_grad, 1.0, "")?;
        positive_to("ridge", self.ridge, 1.0, "")?;
        count("finalists", self.finalists, 1, MAX_STARTS, "starts")
    }
}

#[derive(Clone)]
struct Point {
    eta: DVector<f64>,
    value: f64,
    gradient: DVector<f64>,
    information: DMatrix<f64>,
}

/// The cost function argmin minimises: `-ln L` over the free coordinates.
pub struct Likelihood<'a> {
    model: &'a ZoneModel,
    data: &'a ZoneData,
    u: DMatrix<f64>,
    /// Indices of the estimated parameters; the rest stay at `base`.
    free: Vec<usize>,
    base: Vec<f64>,
    /// The last point evaluated: argmin asks for cost, gradient and Hessian separately.
    cache: RefCell<Option<Point>>,
    /// The discretization of the last point whose value alone was taken: the
    /// trust region asks for the gradient where it accepts a trial point, and
    /// this spares the second discretization there (the same numbers).
    discrete: RefCell<Option<(DVector<f64>, Discretized)>>,
}

impl<'a> Likelihood<'a> {
    /// `-ln L` of `model` on `data`; fails if an input the model takes is
    /// missing or has a gap.
    pub fn new(model: &'a ZoneModel, data: &'a ZoneData) -> Result<Self, DataError> {
        Ok(Self::with_inputs(model, data, model.input_matrix(data)?))
    }

    /// [`Likelihood::new`] on the input matrix another one built and checked
    /// (one scan for gaps per search, not one per start).
    fn with_inputs(model: &'a ZoneModel, data: &'a ZoneData, u: DMatrix<f64>) -> Self {
        let free: Vec<usize> = (0..model.specs.len())
            .filter(|&i| model.is_free(i))
            .collect();
        let base = model
            .specs
            .iter()
            .map(|s| s.fixed.unwrap_or(f64::NAN))
            .collect();
        Self {
            model,
            data,
            u,
            free,
            base,
            cache: RefCell::new(None),
            discrete: RefCell::new(None),
        }
    }

    /// The number of estimated (not fixed) parameters.
    pub fn n_free(&self) -> usize {
        self.free.len()
    }

    /// The full parameter vector for free coordinates `eta`.
    pub fn theta(&self, eta: &DVector<f64>) -> Vec<f64> {
        let mut theta = self.base.clone();
        for (k, &i) in self.free.iter().enumerate() {
            theta[i] = self.model.specs[i].from_free(eta[k]);
        }
        theta
    }

    /// The free coordinates of a full parameter vector.
    pub fn eta(&self, theta: &[f64]) -> DVector<f64> {
        DVector::from_iterator(
            self.free.len(),
            self.free
                .iter()
                .map(|&i| self.model.specs[i].to_free(theta[i])),
        )
    }

    /// `-ln L` and its gradient in free coordinates; `+inf` where the model breaks down,
    /// so that the optimizer steps back instead of spinning on NaN.
    pub fn evaluate(&self, eta: &DVector<f64>) -> (f64, DVector<f64>) {
        self.at_point(eta, |p| (p.value, p.gradient.clone()))
    }

    /// `look` at the point `eta` (evaluated unless it is the cached one), without copying it.
    fn at_point<R>(&self, eta: &DVector<f64>, look: impl FnOnce(&Point) -> R) -> R {
        let hit = matches!(self.cache.borrow().as_ref(), Some(p) if &p.eta == eta);
        if !hit {
            let p = self.point(eta);
            *self.cache.borrow_mut() = Some(p);
        }
        look(self.cache.borrow().as_ref().expect("just stored"))
    }

    /// The discretization of `theta`, `eta`'s parameters: the stored one if `eta` is its point.
    fn discretized(&self, eta: &DVector<f64>, theta: &[f64]) -> Discretized {
        match self.discrete.borrow_mut().take() {
            Some((at, d)) if &at == eta => d,
            _ => self.model.discretized(theta, self.data.ts),
        }
    }

    fn point(&self, eta: &DVector<f64>) -> Point {
        let theta = self.theta(eta);
        let discrete = self.discretized(eta, &theta);
        let e = self
            .model
            .evaluate_at(&theta, &discrete, self.data, &self.u, &self.free, true);
        let slope: Vec<f64> = self
            .free
            .iter()
            .enumerate()
            .map(|(k, &i)| self.model.specs[i].slope(eta[k]))
            .collect();
        let nf = self.free.len();
        let gradient = DVector::from_fn(nf, |k, _| e.gradient[k] * slope[k]);
        let info = e.information.expect("asked for");
        let information = DMatrix::from_fn(nf, nf, |a, b| info[(a, b)] * slope[a] * slope[b]);
        let finite = e.value.is_finite()
            && gradient.iter().all(|x| x.is_finite())
            && information.iter().all(|x| x.is_finite());
        if finite {
            Point {
                eta: eta.clone(),
                value: e.value,
                gradient,
                information,
            }
        } else {
            Point {
                eta: eta.clone(),
                value: f64::INFINITY,
                gradient: DVector::zeros(nf),
                information: DMatrix::identity(nf, nf),
            }
        }
    }

    /// The gradient of `-ln L` in free coordinates, without the information;
    /// zeros where the model breaks down (as [`Likelihood::evaluate`]).
    fn gradient_alone(&self, eta: &DVector<f64>) -> DVector<f64> {
        let e = self
            .model
            .evaluate_for(&self.theta(eta), self.data, &self.u, &self.free, false);
        let gradient = DVector::from_fn(self.free.len(), |k, _| {
            e.gradient[k] * self.model.specs[self.free[k]].slope(eta[k])
        });
        if e.value.is_finite() && gradient.iter().all(|x| x.is_finite()) {
            gradient
        } else {
            DVector::zeros(self.free.len())
        }
    }

    fn per_sample(&self) -> f64 {
        self.data.n_measured().max(1) as f64
    }

    /// `-ln L` alone, the fast path.
    pub fn value(&self, eta: &DVector<f64>) -> f64 {
        let theta = self.theta(eta);
        let discrete = self.model.discretized(&theta, self.data.ts);
        let v = self
            .model
            .negative_log_likelihood_at(&theta, &discrete, self.data, &self.u);
        *self.discrete.borrow_mut() = Some((eta.clone(), discrete));
        if v.is_finite() {
            v
        } else {
            f64::INFINITY
        }
    }
}

/// argmin sees `-ln L` per measured sample, so that tolerances mean the same for a
/// week of data and for a year.
impl CostFunction for Likelihood<'_> {
    type Param = DVector<f64>;
    type Output = f64;
    /// The trust region asks for the cost alone at every trial point and for the
    /// gradient and Hessian only where it accepts the step: the value-only filter
    /// is a tenth of the price.
    fn cost(&self, eta: &Self::Param) -> Result<f64, Error> {
        if let Some(p) = self.cache.borrow().as_ref() {
            if &p.eta == eta {
                return Ok(p.value / self.per_sample());
            }
        }
        Ok(self.value(eta) / self.per_sample())
    }
}

impl Gradient for Likelihood<'_> {
    type Param = DVector<f64>;
    type Gradient = DVector<f64>;
    fn gradient(&self, eta: &Self::Param) -> Result<Self::Gradient, Error> {
        Ok(self.at_point(eta, |p| &p.gradient / self.per_sample()))
    }
}

impl Hessian for Likelihood<'_> {
    type Param = DVector<f64>;
    type Hessian = DMatrix<f64>;
    fn hessian(&self, eta: &Self::Param) -> Result<Self::Hessian, Error> {
        Ok(self.at_point(eta, |p| &p.information / self.per_sample()))
    }
}

type TrState = IterState<DVector<f64>, DVector<f64>, (), DMatrix<f64>, (), f64>;

/// argmin's trust region never stops by itself: this adds the stopping rules,
/// a small gradient, or `-ln L` improving by less than [`COST_TOLERANCE`]
/// over [`COST_WINDOW`] iterations. The second ends the long crawls along
/// ridges and into bounds of over-parameterised structures, where a thousandth
/// of a log-likelihood unit is worth nothing.
///
/// A start may also race a leader ([`Race`]: the screen's best start, or a
/// nested structure's optimum): it stops once, at its pace over the last
/// [`PACE_WINDOW`] iterations, it would not reach the leader's `-ln L` in the
/// iterations it has left. The starts that crawled for all their iterations
/// towards optima up to hundreds of log-likelihood units below the best were
/// a third of the January's fit; a start that gains fast enough to catch up
/// goes on.
#[derive(Clone)]
struct Stopping<S> {
    inner: S,
    tolerance_grad: f64,
    /// [`COST_TOLERANCE`] in the per-sample units argmin sees.
    tolerance_cost: f64,
    history: Vec<f64>,
    race: Option<Race>,
    /// Whether the race stopped it.
    outpaced: bool,
}

/// What a start races: the leader's cost (per-sample units, as argmin sees
/// it) and the iterations the start may still take, counted from this run's first.
#[derive(Clone, Copy)]
struct Race {
    best: f64,
    budget: u64,
}

/// Improvement of `-ln L` (whole record) over [`COST_WINDOW`] iterations below which a start has converged.
pub const COST_TOLERANCE: f64 = 1e-3;
/// Iterations over which [`COST_TOLERANCE`] is measured.
pub const COST_WINDOW: usize = 10;
/// Iterations over which a racing start's pace is measured.
const PACE_WINDOW: usize = 5;

impl<O, S: Solver<O, TrState>> Solver<O, TrState> for Stopping<S> {
    fn name(&self) -> &str {
        "trust region (Steihaug) with stopping rules"
    }
    fn init(&mut self, p: &mut Problem<O>, s: TrState) -> Result<(TrState, Option<KV>), Error> {
        self.inner.init(p, s)
    }
    fn next_iter(
        &mut self,
        p: &mut Problem<O>,
        s: TrState,
    ) -> Result<(TrState, Option<KV>), Error> {
        self.inner.next_iter(p, s)
    }
    fn terminate(&mut self, state: &TrState) -> TerminationStatus {
        let small = state
            .get_gradient()
            .is_some_and(|g| g.amax() <= self.tolerance_grad);
        if small {
            return TerminationStatus::Terminated(TerminationReason::SolverConverged);
        }
        let cost = state.get_cost();
        self.history.push(cost);
        let n = self.history.len();
        if n > COST_WINDOW && self.history[n - 1 - COST_WINDOW] - cost < self.tolerance_cost {
            return TerminationStatus::Terminated(TerminationReason::SolverExit(format!(
                "-lnL improved by less than {COST_TOLERANCE} over {COST_WINDOW} iterations"
            )));
        }
        if let (Some(race), true) = (self.race, n > PACE_WINDOW) {
            let pace = (self.history[n - 1 - PACE_WINDOW] - cost) / PACE_WINDOW as f64;
            let left = race.budget.saturating_sub(state.get_iter()) as f64;
            if cost - race.best > pace * left {
                self.outpaced = true;
                return TerminationStatus::Terminated(TerminationReason::SolverExit(
                    "behind the best start, at a pace that would not reach it".into(),
                ));
            }
        }
        TerminationStatus::NotTerminated
    }
}

/// Why one start stopped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Start {
    /// `-ln L` where the start stopped (the 2 pi constant included).
    pub negative_log_likelihood: f64,
    /// Trust-region iterations it took.
    pub iterations: u64,
    /// Whether it stopped on a small gradient or a stalled cost, not on the
    /// iteration limit or a failure.
    pub converged: bool,
    /// Why it stopped, in argmin's or the stopping rule's words.
    pub reason: String,
}

/// One estimated parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Parameter {
    /// The estimate, SI units.
    pub value: f64,
    /// Standard error from the Hessian; `null` when fixed or not computable.
    pub std_err: Option<f64>,
    /// Its lower bound.
    pub lower: f64,
    /// Its upper bound.
    pub upper: f64,
    /// Whether it ended within 0.1 % of the range (or log range) of a bound.
    pub at_bound: bool,
    /// Whether it was held at its value, not estimated.
    pub fixed: bool,
}

/// Something about an estimate to distrust.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Flag {
    /// No start converged, nor stopped behind a better one: every start ran
    /// out of iterations or failed.
    NotConverged {
        /// The best start's reason for stopping.
        reason: String,
    },
    /// The Hessian is not positive definite: some direction is flat or the
    /// point is not a minimum. The fit stands (its likelihood and validation
    /// are what they are); the parameters along the flat directions are
    /// flagged [`Flag::Unidentifiable`] and have no standard errors.
    SingularHessian,
    /// The parameter that dominates a flat direction of a singular Hessian:
    /// the data do not determine it (or only in combination with others).
    Unidentifiable {
        /// The parameter's name.
        parameter: String,
    },
    /// A parameter ended at one of its bounds: the data push it beyond.
    AtBound {
        /// The parameter's name.
        parameter: String,
    },
    /// Two parameters are nearly collinear: only a combination of them is identified.
    Ridge {
        /// The two parameters' names.
        parameters: [String; 2],
        /// Their correlation (|correlation| > 0.99).
        correlation: f64,
    },
    /// The standard error is larger than the value itself.
    LargeStdErr {
        /// The parameter's name.
        parameter: String,
    },
    /// A noise intensity ended at its upper bound ([`crate::scales`]: 10 K
    /// of spread per sample for a state, 2 K for the measurement): a refit
    /// from the optimum with that bound a hundred times wider reached `ln L`
    /// higher by `cost`. A heater node driven on and off often takes any
    /// spread it is given (a ridge towards an infinite `sigma_Th`, a vanishing
    /// `Ch` and a growing `Rih`), at a few hundredths of a unit of `ln L`.
    NoiseAtUpperBound {
        /// The parameter's name (`sigma_Th`).
        parameter: String,
        /// Its bound, K/sqrt(s) (K for `sigma_y`).
        upper: f64,
        /// `ln L` with the bound a hundred times wider minus this estimate's.
        cost: f64,
    },
    /// Other starts converged to distinct optima within [`NEAR_OPTIMUM`] of
    /// `ln L` below this one (TiTmTe's two labellings of its masses, a
    /// heater node that carries the mass): the data barely prefer the chosen
    /// one, another record of the same building may prefer another.
    OtherOptima {
        /// Their `ln L`, best first, each [`DISTINCT`] apart or more.
        log_likelihoods: Vec<f64>,
    },
    /// A structure that this one nests reached a higher `ln L` (by `deficit`)
    /// than every start here, the extra searches included: this is a local optimum.
    BelowNested {
        /// The nested structure that did better.
        nested: String,
        /// By how much this one's `ln L` falls below it.
        deficit: f64,
    },
}

impl Flag {
    /// Whether the flag says the estimation itself failed (rather than that a
    /// parameter is weak): no start converged. A singular Hessian is no
    /// failure: the optimum is found, some parameter is not identified.
    pub fn is_failure(&self) -> bool {
        matches!(self, Flag::NotConverged { .. })
    }
}

/// The estimate of one structure: the best of its starts.
#[derive(Debug, Clone)]
pub struct Estimate {
    /// The structure's name.
    pub structure: String,
    /// Every parameter's name, in `theta`'s order.
    pub names: Vec<String>,
    /// The maximum-likelihood parameter vector (fixed entries included).
    pub theta: Vec<f64>,
    /// Every parameter's value, standard error and bounds, in `theta`'s order.
    pub parameters: Vec<Parameter>,
    /// Correlations between the free parameters not at a bound, in the order of `free_names`.
    pub correlation: Option<DMatrix<f64>>,
    /// The estimated parameters not at a bound, the rows of `correlation`.
    pub free_names: Vec<String>,
    /// `ln L` including the `2 pi` constant, comparable with CTSM-R and pySIP.
    pub log_likelihood: f64,
    /// The number of estimated parameters `k`.
    pub n_free: usize,
    /// The number of measured samples `n`.
    pub n_measured: usize,
    /// AIC, `2k - 2 ln L`.
    pub aic: f64,
    /// BIC, `k ln n - 2 ln L`.
    pub bic: f64,
    /// What to distrust about the estimate.
    pub flags: Vec<Flag>,
    /// Each start's outcome, the Latin-hypercube ones then the warm ones.
    pub starts: Vec<Start>,
    /// Wall time of the fit, all starts, s.
    pub seconds: f64,
}

/// Fit `model` to `data`: every start, then the statistics at the best one.
pub fn fit(model: &ZoneModel, data: &ZoneData, settings: &Settings) -> Result<Estimate, DataError> {
    fit_with(model, data, settings, &[])
}

/// [`fit`] with extra starts `warm` (full parameter vectors) beside the
/// Latin-hypercube ones (of which there may then be none); every warm start
/// goes on after the screen, whatever its rank (until it converges or its
/// race with the best start is lost).
pub fn fit_with(
    model: &ZoneModel,
    data: &ZoneData,
    settings: &Settings,
    warm: &[Vec<f64>],
) -> Result<Estimate, DataError> {
    let clock = Instant::now();
    let found = search(model, data, settings, warm, None)?;
    Ok(conclude(model, data, settings, found, clock))
}

/// The starts of one or more searches of one structure, before the statistics:
/// [`fit_with`] is [`search`] then [`conclude`], and a caller that searches
/// again (the nesting's extra starts) merges first and concludes once, so that
/// the Hessian (two gradient evaluations per free parameter) is paid once.
#[derive(Clone)]
pub struct Search {
    runs: Vec<Run>,
    /// `ln L` at the best start, by the value-only filter (as [`Estimate::log_likelihood`]).
    pub log_likelihood: f64,
}

/// One start: where it stopped, and whether its race with the best start stopped it.
#[derive(Clone)]
struct Run {
    eta: DVector<f64>,
    start: Start,
    outpaced: bool,
}

impl Run {
    fn nll(&self) -> f64 {
        self.start.negative_log_likelihood
    }
}

impl Search {
    fn best(&self) -> &Run {
        self.runs
            .iter()
            .min_by(|a, b| a.nll().total_cmp(&b.nll()))
            .expect("at least one start")
    }

    /// The full parameter vector of the best start.
    pub fn theta(&self, model: &ZoneModel, data: &ZoneData) -> Result<Vec<f64>, DataError> {
        Ok(Likelihood::new(model, data)?.theta(&self.best().eta))
    }

    /// The starts of both; the best of either is the best.
    pub fn merge(&mut self, other: Search) {
        let better = other.log_likelihood > self.log_likelihood;
        self.runs.extend(other.runs);
        if better {
            self.log_likelihood = other.log_likelihood;
        }
    }
}

/// Every start of [`fit_with`], without the statistics. `reach` is an `ln L`
/// known to be reachable (a nested structure's optimum, which a warm start
/// embeds, or this structure's best from an earlier search), which the
/// Latin-hypercube starts race from their first iteration: one that cannot
/// reach it at its pace is worth nothing, another start already holds it.
/// The starts continued after the screen race the screen's best.
pub fn search(
    model: &ZoneModel,
    data: &ZoneData,
    settings: &Settings,
    warm: &[Vec<f64>],
    reach: Option<f64>,
) -> Result<Search, DataError> {
    let problem = Likelihood::new(model, data)?;
    let n_free = problem.n_free();
    let n_measured = data.n_measured();
    if n_measured < 2 * n_free + 2 {
        return Err(DataError::TooShort {
            got: n_measured,
            needed: 2 * n_free + 2,
            params: n_free,
        });
    }
    let cold = if warm.is_empty() {
        settings.starts.max(1)
    } else {
        settings.starts
    };
    let mut starts = latin_hypercube(model, &problem, settings.seed, cold);
    let n_cold = starts.len();
    starts.extend(warm.iter().map(|theta| problem.eta(theta)));
    let screen = settings.screen_iters.min(settings.max_iters);
    let goal = reach.map(|ll| -ll);
    let mut runs: Vec<Run> = starts
        .into_par_iter()
        .enumerate()
        .map(|(k, eta0)| {
            // The budget is the whole start's, screen and continuation.
            let race = goal
                .filter(|_| k < n_cold)
                .map(|best| (best, settings.max_iters));
            minimise(model, data, &problem.u, eta0, screen, settings, race)
        })
        .collect();
    let always: Vec<usize> = (n_cold..runs.len()).collect();
    finals(model, data, &problem.u, &mut runs, settings, &always);
    let mut found = Search {
        runs,
        log_likelihood: f64::NEG_INFINITY,
    };
    found.log_likelihood = -problem.value(&found.best().eta);
    Ok(found)
}

/// The statistics at the best start of `found`, its starts and the time since `clock`.
pub fn conclude(
    model: &ZoneModel,
    data: &ZoneData,
    settings: &Settings,
    found: Search,
    clock: Instant,
) -> Estimate {
    let problem = Likelihood::new(model, data).expect("checked by search");
    let best = found.best();
    let mut estimate = statistics(model, &problem, &best.eta, settings);
    // A start that lost its race stopped by a rule, as a converged one does:
    // a better start exists. The flag is for a search that every start ran
    // out of iterations (or failed) on.
    if !found.runs.iter().any(|r| r.start.converged || r.outpaced) {
        estimate.flags.insert(
            0,
            Flag::NotConverged {
                reason: best.start.reason.clone(),
            },
        );
    }
    if let Some(flag) = other_optima(&found.runs) {
        estimate.flags.push(flag);
    }
    estimate.starts = found.runs.into_iter().map(|r| r.start).collect();
    estimate.seconds = clock.elapsed().as_secs_f64();
    estimate
}

/// `ln L` below the best within which another converged optimum is flagged.
pub const NEAR_OPTIMUM: f64 = 3.0;
/// `ln L` by which two converged starts must differ to count as two optima.
pub const DISTINCT: f64 = 0.01;

/// [`Flag::OtherOptima`] of the converged starts `runs`, if any.
fn other_optima(runs: &[Run]) -> Option<Flag> {
    let mut lls: Vec<f64> = runs
        .iter()
        .filter(|r| r.start.converged && r.nll().is_finite())
        .map(|r| -r.nll())
        .collect();
    let best = runs
        .iter()
        .map(|r| -r.nll())
        .fold(f64::NEG_INFINITY, f64::max);
    lls.sort_by(|a, b| b.total_cmp(a));
    let mut distinct: Vec<f64> = Vec::new();
    for ll in lls {
        let last = distinct.last().copied().unwrap_or(best);
        if last - ll >= DISTINCT && best - ll <= NEAR_OPTIMUM {
            distinct.push(ll);
        }
    }
    (!distinct.is_empty()).then_some(Flag::OtherOptima {
        log_likelihoods: distinct,
    })
}

/// The screen's best [`Settings::finalists`] starts and every start in
/// `always` (the warm ones) go on to `max_iters`, racing the best screened
/// start; the others keep their screened result. (Racing the nested optimum
/// here too, where it is better than the screen's best, lost the office's
/// best TiTmTe on the emulator's January: a warm start that crawls for a
/// hundred iterations before it overtakes.)
fn finals(
    model: &ZoneModel,
    data: &ZoneData,
    u: &DMatrix<f64>,
    runs: &mut [Run],
    settings: &Settings,
    always: &[usize],
) {
    let mut order: Vec<usize> = (0..runs.len()).collect();
    order.sort_by(|&a, &b| runs[a].nll().total_cmp(&runs[b].nll()));
    let leader = runs[order[0]].nll();
    let (best, rest) = order.split_at(settings.finalists.min(order.len()));
    let (warm, screened_out): (Vec<usize>, Vec<usize>) =
        rest.iter().partition(|i| always.contains(i));
    // The warm starts run unraced: an exchange of roles (TiTmTe's masses)
    // starts far below the optimum it leads to, and at its first pace
    // lost the race on blg_1 at three seeds in ten (1.03 below).
    continue_runs(model, data, u, runs, settings, best, Some(leader));
    continue_runs(model, data, u, runs, settings, &warm, None);
    for &i in &screened_out {
        let run = &mut runs[i];
        if !run.start.converged && !run.outpaced {
            run.start.reason = format!(
                "screened out after {} iterations, behind the best {} starts",
                run.start.iterations, settings.finalists
            );
        }
    }
}

/// The runs `which` on to `max_iters`, those neither converged nor
/// outpaced, in parallel, each racing `leader` (`-ln L`, whole record) if any.
fn continue_runs(
    model: &ZoneModel,
    data: &ZoneData,
    u: &DMatrix<f64>,
    runs: &mut [Run],
    settings: &Settings,
    which: &[usize],
    leader: Option<f64>,
) {
    let rest = settings.max_iters.saturating_sub(settings.screen_iters);
    let continued: Vec<(usize, Run)> = which
        .par_iter()
        .filter(|&&i| !runs[i].start.converged && !runs[i].outpaced && rest > 0)
        .map(|&i| {
            let eta = runs[i].eta.clone();
            let race = leader.map(|l| (l, rest));
            let mut run = minimise(model, data, u, eta, rest, settings, race);
            run.start.iterations += runs[i].start.iterations;
            (i, run)
        })
        .collect();
    for (i, run) in continued {
        if run.nll() <= runs[i].nll() {
            runs[i] = run;
        }
    }
}

/// `n` points, one per stratum of every free parameter's start range.
fn latin_hypercube(
    model: &ZoneModel,
    problem: &Likelihood,
    seed: u64,
    n: usize,
) -> Vec<DVector<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let free: Vec<usize> = problem.free.clone();
    let mut columns: Vec<Vec<f64>> = Vec::with_capacity(free.len());
    for &i in &free {
        let mut strata: Vec<usize> = (0..n).collect();
        strata.shuffle(&mut rng);
        columns.push(
            strata
                .into_iter()
                .map(|s| model.specs[i].start_at((s as f64 + rng.random::<f64>()) / n as f64))
                .collect(),
        );
    }
    (0..n)
        .map(|k| DVector::from_iterator(free.len(), columns.iter().map(|c| c[k])))
        .collect()
}

/// One start of at most `max_iters` iterations from `eta0`; with `race`
/// (`-ln L` of the whole record, iteration budget), racing that leader.
fn minimise(
    model: &ZoneModel,
    data: &ZoneData,
    u: &DMatrix<f64>,
    eta0: DVector<f64>,
    max_iters: u64,
    settings: &Settings,
    race: Option<(f64, u64)>,
) -> Run {
    let problem = Likelihood::with_inputs(model, data, u.clone());
    let per_sample = data.n_measured().max(1) as f64;
    let failed = |eta: DVector<f64>, reason: String| Run {
        eta,
        start: Start {
            negative_log_likelihood: f64::INFINITY,
            iterations: 0,
            converged: false,
            reason,
        },
        outpaced: false,
    };
    if !problem.value(&eta0).is_finite() {
        return failed(eta0, "the initial guess gives no finite likelihood".into());
    }
    let race = race.map(|(best, budget)| Race {
        best: best / per_sample,
        budget,
    });
    let solver = trust_region(settings, per_sample, race);
    let result = Executor::new(problem, solver)
        .configure(|s| s.param(eta0.clone()).max_iters(max_iters))
        .run();
    match result {
        Ok(res) => {
            let outpaced = res.solver.outpaced;
            let state = res.state();
            let eta = state.get_best_param().cloned().unwrap_or(eta0);
            let (converged, reason) = match state.get_termination_status() {
                TerminationStatus::Terminated(TerminationReason::SolverConverged) => {
                    (true, "gradient below tolerance".to_string())
                }
                TerminationStatus::Terminated(TerminationReason::SolverExit(why)) => {
                    (!outpaced, why.clone())
                }
                TerminationStatus::Terminated(r) => (false, format!("{r:?}")),
                TerminationStatus::NotTerminated => (false, "not terminated".into()),
            };
            Run {
                eta,
                start: Start {
                    negative_log_likelihood: state.get_best_cost() * per_sample,
                    iterations: state.get_iter(),
                    converged,
                    reason,
                },
                outpaced,
            }
        }
        Err(e) => failed(eta0, e.to_string()),
    }
}

/// The trust region with its stopping rules, for a record of `per_sample`
/// measured samples.
fn trust_region(
    settings: &Settings,
    per_sample: f64,
    race: Option<Race>,
) -> Stopping<TrustRegion<Steihaug<DVector<f64>, f64>, f64>> {
    Stopping {
        inner: TrustRegion::new(Steihaug::new().with_max_iters(50))
            .with_radius(1.0)
            .expect("valid radius")
            .with_max_radius(10.0)
            .expect("valid radius"),
        tolerance_grad: settings.tolerance_grad,
        tolerance_cost: COST_TOLERANCE / per_sample,
        history: Vec::new(),
        race,
        outpaced: false,
    }
}

/// Standard errors, correlations and flags at the optimum `eta`.
fn statistics(
    model: &ZoneModel,
    problem: &Likelihood,
    eta: &DVector<f64>,
    settings: &Settings,
) -> Estimate {
    let theta = problem.theta(eta);
    let nll = problem.value(eta);
    let names = model.names();
    let n_free = problem.n_free();
    let n_measured = problem.data.n_measured();
    let mut parameters: Vec<Parameter> = model
        .specs
        .iter()
        .zip(&theta)
        .map(|(s, &v)| Parameter {
            value: v,
            std_err: None,
            lower: s.lower,
            upper: s.upper,
            at_bound: s.fixed.is_none() && s.at_bound(v),
            fixed: s.fixed.is_some(),
        })
        .collect();
    let mut flags = Vec::new();
    for (p, name) in parameters.iter().zip(&names) {
        if p.at_bound {
            flags.push(Flag::AtBound {
                parameter: name.clone(),
            });
        }
    }
    // A parameter at a bound is held there: the transform is flat, so it would
    // make the Hessian singular. The statistics are those of the interior ones.
    let interior: Vec<usize> = (0..n_free)
        .filter(|&k| !parameters[problem.free[k]].at_bound)
        .collect();
    let free_names: Vec<String> = interior
        .iter()
        .map(|&k| names[problem.free[k]].clone())
        .collect();
    let information = hessian(problem, eta, &interior);
    let covariance = information.clone().cholesky().map(|c| c.inverse());
    if covariance.is_none() {
        flags.push(Flag::SingularHessian);
        for parameter in unidentified(information, &free_names) {
            flags.push(Flag::Unidentifiable { parameter });
        }
    }
    let n_interior = interior.len();
    let correlation = covariance.as_ref().map(|cov| {
        for (a, &k) in interior.iter().enumerate() {
            let i = problem.free[k];
            let se = model.specs[i].slope(eta[k]).abs() * cov[(a, a)].sqrt();
            parameters[i].std_err = Some(se);
            // Noise intensities and initial states near zero are no identifiability warning.
            let physical = i < model.network.parameters().len();
            if physical && se > theta[i].abs() {
                flags.push(Flag::LargeStdErr {
                    parameter: names[i].clone(),
                });
            }
        }
        let d = cov.diagonal().map(f64::sqrt);
        DMatrix::from_fn(n_interior, n_interior, |a, b| cov[(a, b)] / (d[a] * d[b]))
    });
    if let Some(corr) = &correlation {
        for a in 0..n_interior {
            for b in a + 1..n_interior {
                if corr[(a, b)].abs() > settings.ridge {
                    flags.push(Flag::Ridge {
                        parameters: [free_names[a].clone(), free_names[b].clone()],
                        correlation: corr[(a, b)],
                    });
                }
            }
        }
    }
    let k = n_free as f64;
    Estimate {
        structure: model.structure.clone(),
        names,
        theta,
        parameters,
        correlation,
        free_names,
        log_likelihood: -nll,
        n_free,
        n_measured,
        aic: 2.0 * k + 2.0 * nll,
        bic: k * (n_measured as f64).ln() + 2.0 * nll,
        flags,
        starts: Vec::new(),
        seconds: 0.0,
    }
}

/// Eigenvalues of the Hessian below this share of its largest count as flat.
const FLAT: f64 = 1e-9;

/// The parameters (of `names`, the Hessian's order) that dominate its flat or
/// negative directions: each such eigenvector's largest component. Where
/// Cholesky failed but no eigenvalue is that small, the weakest direction's.
fn unidentified(hessian: DMatrix<f64>, names: &[String]) -> Vec<String> {
    if names.is_empty() {
        return Vec::new();
    }
    let eigen = hessian.symmetric_eigen();
    let largest = eigen
        .eigenvalues
        .iter()
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    let mut flat: Vec<usize> = (0..names.len())
        .filter(|&k| eigen.eigenvalues[k] <= FLAT * largest)
        .collect();
    if flat.is_empty() {
        flat.push(eigen.eigenvalues.imin());
    }
    let mut out: Vec<String> = Vec::new();
    for k in flat {
        let v = eigen.eigenvectors.column(k);
        let name = &names[v.iamax()];
        if !out.contains(name) {
            out.push(name.clone());
        }
    }
    out
}

/// The Hessian of `-ln L` over the free coordinates `which`, by central
/// differences of the exact gradient (without the information, which it does
/// not need), the directions in parallel.
fn hessian(problem: &Likelihood, eta: &DVector<f64>, which: &[usize]) -> DMatrix<f64> {
    let n = which.len();
    let h = 1e-4;
    let (model, data) = (problem.model, problem.data);
    let columns: Vec<DVector<f64>> = which
        .par_iter()
        .map(|&i| {
            let problem = Likelihood::new(model, data).expect("checked by search");
            let (mut up, mut down) = (eta.clone(), eta.clone());
            up[i] += h;
            down[i] -= h;
            (problem.gradient_alone(&up) - problem.gradient_alone(&down)) / (2.0 * h)
        })
        .collect();
    let mut hess = DMatrix::zeros(n, n);
    for (a, column) in columns.iter().enumerate() {
        for (b, &j) in which.iter().enumerate() {
            hess[(b, a)] = column[j];
        }
    }
    (&hess + hess.transpose()) * 0.5
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(n: &[&str]) -> Vec<String> {
        n.iter().map(|s| s.to_string()).collect()
    }

    /// Where a start whose cost at iteration `k` is `cost(k)` stops, racing a
    /// leader at 0 with 60 iterations of budget, and whether the race stopped it.
    fn raced(cost: impl Fn(f64) -> f64) -> (Option<u64>, bool) {
        let race = Race {
            best: 0.0,
            budget: 60,
        };
        let mut stop = trust_region(&Settings::default(), 1.0, Some(race));
        let mut state = TrState::new();
        for k in 0..60u64 {
            state = state.cost(cost(k as f64));
            let status = Solver::<Likelihood, TrState>::terminate(&mut stop, &state);
            if status.terminated() {
                return (Some(k), stop.outpaced);
            }
            state.increment_iter();
        }
        (None, stop.outpaced)
    }

    /// 155 behind at iteration 5, gaining 1 an iteration with 55 left: it
    /// stops as soon as its pace is known. Gaining 5 an iteration from 225
    /// behind, it would pass the leader at iteration 55: it goes on.
    #[test]
    fn a_start_stops_when_its_pace_cannot_reach_the_leader() {
        assert_eq!(raced(|k| 100.0 + (60.0 - k)), (Some(5), true));
        assert_eq!(raced(|k| 5.0 * (55.0 - k)), (None, false));
    }

    /// A flat direction along `Ch` alone, and one along `Rih - Ch` where `Rih` dominates.
    #[test]
    fn the_flat_directions_name_their_dominant_parameters() {
        let h = DMatrix::from_row_slice(3, 3, &[4.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0]);
        assert_eq!(unidentified(h, &names(&["Ci", "Ch", "Rih"])), ["Ch"]);
        // Rank one: (1, 3) carries all the curvature, the direction (3, -1) none.
        let h = DMatrix::from_row_slice(2, 2, &[1.0, 3.0, 3.0, 9.0]);
        assert_eq!(unidentified(h, &names(&["Ch", "Rih"])), ["Ch"]);
        // Indefinite: the negative direction is named too.
        let h = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1e-3]);
        assert_eq!(unidentified(h, &names(&["Ci", "Rea"])), ["Rea"]);
    }
}
