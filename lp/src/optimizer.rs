//! The optimizer: the paper's equation 3 as a linear program over a horizon
//! of N steps, solved by Clarabel,
//!
//! ```text
//! min  sum_k (price_k u_k + w delta_k) dt
//! s.t. x_{k+1} = A x_k + Bu u_k + Bd d_k,   y_k = C x_k
//!      low_k - delta_k <= y_k <= high_k + delta_k,   0 <= u_k <= u_max,   delta_k >= 0
//! ```
//!
//! with one slack per output and step. The comfort bounds may also hold at
//! checkpoints inside each step (`--checkpoints`), each with the bound in
//! force over its own part of the step.
//!
//! Two Clarabel formulations of the same program (the other two,
//! [`Formulation::Simplex`] and [`Formulation::Riccati`], live in
//! `crate::zones` and `crate::riccati`):
//! `Sparse` keeps the states as variables tied by equality rows; `Condensed`
//! eliminates them (y = F x0 + Gu U + Gd D), leaving only heat and slack as
//! variables. Both keep the constraint matrix fixed between steps: only `b`
//! (state, forecast, bounds) and `q` (price) change, so Clarabel's setup and
//! symbolic factorization are done once (`BENCHMARKS.md` compares them).
//!
//! Internally heat is in kW and time in hours, so that the objective is in
//! kWh and the program's numbers are of order one.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use fsid_base::settings::SettingsError;
use nalgebra::{DMatrix, DVector};

/// What the optimizer needs of one step: the state estimate and, for the
/// steps ahead, the forecast disturbances, comfort bounds and price.
pub struct Horizon<'a> {
    /// The state at the start of the horizon.
    pub x0: &'a DVector<f64>,
    /// Disturbances `d_0 .. d_{N-1}` (one column per step), in the model's order.
    pub disturbances: &'a DMatrix<f64>,
    /// Comfort bounds for `y_1 .. y_N`, degC: one column per checkpoint of
    /// each step (column `k m + j` for checkpoint j of step k; m = 1: one per step).
    pub low: &'a DMatrix<f64>,
    /// Upper comfort bounds, the same way.
    pub high: &'a DMatrix<f64>,
    /// Price of heat over each step, per kWh.
    pub price: &'a [f64],
}

/// The optimal plan over the horizon.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Heat per input and step, W (column k is applied over step k).
    pub u: DMatrix<f64>,
    /// Comfort slack per output for `y_1 .. y_N`, K.
    pub delta: DMatrix<f64>,
    /// The predicted outputs `y_1 .. y_N`, degC.
    pub outputs: DMatrix<f64>,
    /// The objective, in price units (kWh at price 1).
    pub objective: f64,
    /// The solver's iterations.
    pub iterations: u32,
}

/// Why there is no plan.
#[derive(Debug, thiserror::Error)]
pub enum OptimizerError {
    /// A solver stopped without a solution: its own name for why
    /// (Clarabel's `SolverStatus`, say), so that no caller depends on one solver.
    #[error("the LP solver stopped with {0}")]
    Failed(String),
    /// The LP's settings or model make no LP.
    #[error("the LP could not be set up: {0}")]
    Setup(String),
    /// The interior point of [`crate::riccati`] stopped short of the optimum.
    #[error("the interior point found no optimum in {0} iterations")]
    NoOptimum(u32),
}

/// An optimizer plans the inputs over a horizon.
pub trait Optimizer {
    /// The optimal plan over `horizon`.
    fn plan(&mut self, horizon: &Horizon) -> Result<Plan, OptimizerError>;
    /// Where in a step its comfort checkpoints lie, as fractions of the step
    /// in (0, 1], ascending, the last 1 (the step's end).
    fn checkpoints(&self) -> Vec<f64> {
        vec![1.0]
    }
}

/// How the linear program is written (see the module comment).
/// With the `clap` feature a `clap::ValueEnum`: `--formulation`'s values are
/// the variants' lowercase names, the same as [`Formulation::name`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Formulation {
    /// One condensed LP per independent block of the model (each zone of a
    /// decoupled aggregate), each by the dense dual simplex of
    /// [`crate::simplex`] (`crate::zones`). The default: the fastest by far
    /// on fsid's block-diagonal aggregates (BENCHMARKS.md).
    #[default]
    Simplex,
    /// Clarabel on the whole LP, states eliminated: fewer variables, denser rows.
    Condensed,
    /// Clarabel on the whole LP, states as variables with equality rows:
    /// sparser, larger, its cost growing faster than the horizon (the dense
    /// `A` of a coupled aggregate fills its factor).
    Sparse,
    /// An interior point on the whole LP whose Newton step is a Riccati
    /// recursion over the stages ([`crate::riccati`]): its cost linear in
    /// the horizon, the coupled aggregate's choice.
    Riccati,
}

impl Formulation {
    /// Every formulation.
    pub const ALL: [Formulation; 4] = [
        Formulation::Simplex,
        Formulation::Condensed,
        Formulation::Sparse,
        Formulation::Riccati,
    ];

    /// Its name on the command line and in `kpis.json`.
    pub fn name(self) -> &'static str {
        match self {
            Formulation::Simplex => "simplex",
            Formulation::Condensed => "condensed",
            Formulation::Sparse => "sparse",
            Formulation::Riccati => "riccati",
        }
    }
}

/// The optimizer of a formulation: the zone simplex, Clarabel or the Riccati interior point.
pub fn optimizer(
    model: LpModel,
    settings: LpSettings,
) -> Result<Box<dyn Optimizer>, OptimizerError> {
    Ok(match settings.formulation {
        Formulation::Simplex => Box::new(crate::zones::ZoneSimplex::new(model, settings)?),
        Formulation::Condensed | Formulation::Sparse => Box::new(LinearMpc::new(model, settings)?),
        Formulation::Riccati => Box::new(crate::riccati::RiccatiIpm::new(model, settings)?),
    })
}

/// Settings of the LP, with the paper's defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct LpSettings {
    /// Steps in the horizon. Default 24.
    pub horizon: usize,
    /// Step, s. Default 3600.
    pub step: f64,
    /// Upper bound of each heat input, W. Default 2000 (the paper's 2 kW per zone).
    pub u_max: f64,
    /// Weight of one kelvin hour of discomfort, in price units (kWh at
    /// price 1). Default 10: larger than the heat any zone needs to hold a
    /// kelvin for an hour, so that the slack is used only when comfort is
    /// out of reach.
    pub weight: f64,
    /// Condensed (states eliminated) or sparse (states kept) LP.
    pub formulation: Formulation,
}

impl Default for LpSettings {
    fn default() -> Self {
        Self {
            horizon: 24,
            step: 3600.0,
            u_max: 2000.0,
            weight: 10.0,
            formulation: Formulation::default(),
        }
    }
}

impl LpSettings {
    /// Every value in its range, or the first that is not, by field: what
    /// every backend asks before it sets up its LP.
    pub fn validate(&self) -> Result<(), SettingsError> {
        use fsid_base::settings::{count, positive_to, within, MAX_DAYS, MAX_U};
        count("horizon", self.horizon, 1, usize::MAX, "steps")?;
        positive_to("step", self.step, MAX_DAYS * 86_400.0, " s")?;
        within("u_max", self.u_max, 0.0, MAX_U, " W")?;
        positive_to("weight", self.weight, f64::MAX, "")
    }
}

/// The model the LP plans with, split into controls and disturbances.
#[derive(Debug, Clone)]
pub struct LpModel {
    /// State transition over one step.
    pub a: DMatrix<f64>,
    /// Heat inputs, K per W and step.
    pub bu: DMatrix<f64>,
    /// Disturbance inputs (Ta, Isol), per unit and step.
    pub bd: DMatrix<f64>,
    /// Outputs from states.
    pub c: DMatrix<f64>,
    /// The comfort checkpoints inside a step: the model discretized over a
    /// fraction of the step, ending with the whole step (`a`, `bu`, `bd`).
    pub checkpoints: Vec<Checkpoint>,
}

/// The state-transition over part of a step, `x(t_k + tau) = a x_k + bu u_k + bd d_k`.
#[derive(Debug, Clone)]
pub struct Checkpoint {
    /// tau as a fraction of the step, (0, 1].
    pub fraction: f64,
    /// State transition over the fraction.
    pub a: DMatrix<f64>,
    /// Heat inputs over the fraction.
    pub bu: DMatrix<f64>,
    /// Disturbance inputs over the fraction.
    pub bd: DMatrix<f64>,
}

impl LpModel {
    /// That a horizon of `n` steps fits this model (shapes) and holds only
    /// finite numbers: every formulation checks it before it plans.
    pub(crate) fn check(&self, h: &Horizon, n: usize) -> Result<(), OptimizerError> {
        let (nx, ny, m) = (self.a.nrows(), self.c.nrows(), self.checkpoints.len());
        let ok = h.x0.len() == nx
            && h.disturbances.shape() == (self.bd.ncols(), n)
            && h.low.shape() == (ny, n * m)
            && h.high.shape() == (ny, n * m)
            && h.price.len() == n;
        let finite =
            h.x0.iter()
                .chain(h.disturbances.iter())
                .chain(h.low.iter())
                .chain(h.high.iter())
                .chain(h.price.iter())
                .all(|v| v.is_finite());
        if !ok || !finite {
            return Err(OptimizerError::Setup(
                "the horizon's data do not match the model or are not finite".into(),
            ));
        }
        Ok(())
    }

    /// Comfort checked only at the end of each step.
    pub fn sampled(a: DMatrix<f64>, bu: DMatrix<f64>, bd: DMatrix<f64>, c: DMatrix<f64>) -> Self {
        let end = Checkpoint {
            fraction: 1.0,
            a: a.clone(),
            bu: bu.clone(),
            bd: bd.clone(),
        };
        Self {
            a,
            bu,
            bd,
            c,
            checkpoints: vec![end],
        }
    }
}

/// The paper's equation 3, solved by Clarabel with its structure kept
/// between steps (the `Condensed` and `Sparse` formulations).
pub struct LinearMpc {
    model: LpModel,
    settings: LpSettings,
    /// Per checkpoint j: `C A_j`, `C Bu_j` (K per kW), `C Bd_j`.
    c_a: Vec<DMatrix<f64>>,
    c_bu: Vec<DMatrix<f64>>,
    c_bd: Vec<DMatrix<f64>>,
    /// `C A_j A^p Bu` (K per kW) for p = 0..N-1: heat at step i seen at checkpoint j of step i+p+1.
    markov: Vec<Vec<DMatrix<f64>>>,
    a_matrix: CscMatrix<f64>,
    cones: Vec<SupportedConeT<f64>>,
    solver: Option<DefaultSolver<f64>>,
}

impl LinearMpc {
    /// The LP of `model` under `settings`, checked and set up once.
    pub fn new(model: LpModel, settings: LpSettings) -> Result<Self, OptimizerError> {
        let n = settings.horizon;
        settings
            .validate()
            .map_err(|e| OptimizerError::Setup(e.to_string()))?;
        if model.checkpoints.is_empty() {
            return Err(OptimizerError::Setup(
                "no comfort checkpoint in a step".into(),
            ));
        }
        let c = &model.c;
        let c_a: Vec<_> = model.checkpoints.iter().map(|p| c * &p.a).collect();
        let c_bu = model
            .checkpoints
            .iter()
            .map(|p| c * &p.bu * 1000.0)
            .collect();
        let c_bd = model.checkpoints.iter().map(|p| c * &p.bd).collect();
        let mut powers_bu = vec![&model.bu * 1000.0];
        for p in 1..n {
            powers_bu.push(&model.a * &powers_bu[p - 1]);
        }
        let markov = c_a
            .iter()
            .map(|ca| powers_bu.iter().map(|pb| ca * pb).collect())
            .collect();
        let mut lp = Self {
            model,
            settings,
            c_a,
            c_bu,
            c_bd,
            markov,
            a_matrix: CscMatrix::zeros((0, 0)),
            cones: Vec::new(),
            solver: None,
        };
        let (a, cones) = lp.constraints();
        lp.a_matrix = a;
        lp.cones = cones;
        Ok(lp)
    }

    /// The settings it was made with.
    pub fn settings(&self) -> &LpSettings {
        &self.settings
    }

    fn dims(&self) -> Dims {
        Dims {
            n: self.settings.horizon,
            nx: self.model.a.nrows(),
            nu: self.model.bu.ncols(),
            ny: self.model.c.nrows(),
            m: self.model.checkpoints.len(),
            states: self.settings.formulation == Formulation::Sparse,
        }
    }

    /// The constraint matrix and cones: equality rows of the dynamics (sparse
    /// only), then the comfort, heat and slack bounds, all `A z + s = b, s >= 0`.
    fn constraints(&self) -> (CscMatrix<f64>, Vec<SupportedConeT<f64>>) {
        let d = self.dims();
        let mut t = Triplets::default();
        let mut cones = Vec::new();
        let mut row = 0;
        if d.states {
            for k in 0..d.n {
                for s in 0..d.nx {
                    t.push(row + k * d.nx + s, d.x(k, s), 1.0);
                    if k > 0 {
                        for j in 0..d.nx {
                            t.push(row + k * d.nx + s, d.x(k - 1, j), -self.model.a[(s, j)]);
                        }
                    }
                    for i in 0..d.nu {
                        t.push(
                            row + k * d.nx + s,
                            d.u(k, i),
                            -1000.0 * self.model.bu[(s, i)],
                        );
                    }
                }
            }
            row += d.n * d.nx;
            cones.push(SupportedConeT::ZeroConeT(d.n * d.nx));
        }
        // The output at checkpoint j of step k as a row over the variables,
        // for sign -1 (lower bound) and +1 (upper); its slack is that of y_{k+1}.
        for sign in [-1.0, 1.0] {
            for k in 0..d.n {
                for j in 0..d.m {
                    for o in 0..d.ny {
                        let r = row + (k * d.m + j) * d.ny + o;
                        if d.states && k > 0 {
                            for s in 0..d.nx {
                                t.push(r, d.x(k - 1, s), sign * self.c_a[j][(o, s)]);
                            }
                        }
                        if !d.states {
                            for i in 0..k {
                                let g = &self.markov[j][k - 1 - i];
                                for q in 0..d.nu {
                                    t.push(r, d.u(i, q), sign * g[(o, q)]);
                                }
                            }
                        }
                        for q in 0..d.nu {
                            t.push(r, d.u(k, q), sign * self.c_bu[j][(o, q)]);
                        }
                        t.push(r, d.delta(k, o), -1.0);
                    }
                }
            }
            row += d.n * d.m * d.ny;
        }
        for sign in [-1.0, 1.0] {
            for k in 0..d.n {
                for i in 0..d.nu {
                    t.push(row + k * d.nu + i, d.u(k, i), sign);
                }
            }
            row += d.n * d.nu;
        }
        for k in 0..d.n {
            for o in 0..d.ny {
                t.push(row + k * d.ny + o, d.delta(k, o), -1.0);
            }
        }
        row += d.n * d.ny;
        cones.push(SupportedConeT::NonnegativeConeT(
            row - if d.states { d.n * d.nx } else { 0 },
        ));
        (t.into_csc(row, d.vars()), cones)
    }

    /// The states `x_0 .. x_{N-1}` with no heat: the response to the initial state and the forecast.
    fn free_states(&self, h: &Horizon) -> Vec<DVector<f64>> {
        let mut x = vec![h.x0.clone()];
        for k in 1..self.settings.horizon {
            x.push(&self.model.a * &x[k - 1] + &self.model.bd * h.disturbances.column(k - 1));
        }
        x
    }

    fn rhs(&self, h: &Horizon, free: &[DVector<f64>]) -> Vec<f64> {
        let d = self.dims();
        let mut b = Vec::with_capacity(self.a_matrix.m);
        if d.states {
            for k in 0..d.n {
                let mut r = &self.model.bd * h.disturbances.column(k);
                if k == 0 {
                    r += &self.model.a * h.x0;
                }
                b.extend(r.iter());
            }
        }
        // What of each checkpoint's output is not a variable: with the states
        // eliminated, the free response; with states, the forecast's direct
        // effect and, in the first step, the known initial state.
        let mut offset = DMatrix::zeros(d.ny, d.n * d.m);
        for (k, x) in free.iter().enumerate() {
            for j in 0..d.m {
                let mut y = &self.c_bd[j] * h.disturbances.column(k);
                if !d.states || k == 0 {
                    y += &self.c_a[j] * x;
                }
                offset.set_column(k * d.m + j, &y);
            }
        }
        for sign in [-1.0, 1.0] {
            for k in 0..d.n {
                for j in 0..d.m {
                    for o in 0..d.ny {
                        let f = offset[(o, k * d.m + j)];
                        b.push(if sign < 0.0 {
                            f - h.low[(o, k * d.m + j)]
                        } else {
                            h.high[(o, k * d.m + j)] - f
                        });
                    }
                }
            }
        }
        b.extend(std::iter::repeat_n(0.0, d.n * d.nu));
        b.extend(std::iter::repeat_n(
            self.settings.u_max / 1000.0,
            d.n * d.nu,
        ));
        b.extend(std::iter::repeat_n(0.0, d.n * d.ny));
        b
    }

    fn cost(&self, h: &Horizon) -> Vec<f64> {
        let d = self.dims();
        let hours = self.settings.step / 3600.0;
        let mut q = vec![0.0; d.vars()];
        for k in 0..d.n {
            for i in 0..d.nu {
                q[d.u(k, i)] = h.price[k] * hours;
            }
            for o in 0..d.ny {
                q[d.delta(k, o)] = self.settings.weight * hours;
            }
        }
        q
    }

    fn check(&self, h: &Horizon) -> Result<(), OptimizerError> {
        self.model.check(h, self.settings.horizon)
    }
}

impl Optimizer for LinearMpc {
    fn checkpoints(&self) -> Vec<f64> {
        self.model.checkpoints.iter().map(|c| c.fraction).collect()
    }

    fn plan(&mut self, h: &Horizon) -> Result<Plan, OptimizerError> {
        self.check(h)?;
        let free = self.free_states(h);
        let b = self.rhs(h, &free);
        let q = self.cost(h);
        let solver = match &mut self.solver {
            Some(s) => {
                s.update_q(&q)
                    .map_err(|e| OptimizerError::Setup(e.to_string()))?;
                s.update_b(&b)
                    .map_err(|e| OptimizerError::Setup(e.to_string()))?;
                s
            }
            None => {
                let p = CscMatrix::zeros((q.len(), q.len()));
                let s = DefaultSolver::new(&p, &q, &self.a_matrix, &b, &self.cones, settings())
                    .map_err(|e| OptimizerError::Setup(e.to_string()))?;
                self.solver.insert(s)
            }
        };
        solver.solve();
        let sol = &solver.solution;
        if !matches!(
            sol.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ) {
            return Err(OptimizerError::Failed(format!("{:?}", sol.status)));
        }
        let z = sol.x.clone();
        let (objective, iterations) = (sol.obj_val, sol.iterations);
        Ok(self.unpack(&z, h, objective, iterations))
    }
}

impl LinearMpc {
    fn unpack(&self, z: &[f64], h: &Horizon, objective: f64, iterations: u32) -> Plan {
        let d = self.dims();
        let u = DMatrix::from_fn(d.nu, d.n, |i, k| 1000.0 * z[d.u(k, i)].max(0.0));
        let delta = DMatrix::from_fn(d.ny, d.n, |o, k| z[d.delta(k, o)].max(0.0));
        let mut outputs = DMatrix::zeros(d.ny, d.n);
        let mut x = h.x0.clone();
        for k in 0..d.n {
            x = &self.model.a * &x
                + &self.model.bu * u.column(k)
                + &self.model.bd * h.disturbances.column(k);
            outputs.set_column(k, &(&self.model.c * &x));
        }
        Plan {
            u,
            delta,
            outputs,
            objective,
            iterations,
        }
    }
}

/// Clarabel's defaults, with what data updates need: no presolve, no
/// dropped structural zeros.
fn settings() -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .input_sparse_dropzeros(false)
        .build()
        .expect("valid settings")
}

/// Variable indices: `[x_1..x_N]` (sparse only), `[u_0..u_{N-1}]`, `[delta_1..delta_N]`.
#[derive(Clone, Copy)]
struct Dims {
    n: usize,
    nx: usize,
    nu: usize,
    ny: usize,
    /// Comfort checkpoints per step.
    m: usize,
    states: bool,
}

impl Dims {
    fn n_states(&self) -> usize {
        if self.states {
            self.n * self.nx
        } else {
            0
        }
    }
    /// The state x_{k+1}.
    fn x(&self, k: usize, s: usize) -> usize {
        k * self.nx + s
    }
    fn u(&self, k: usize, i: usize) -> usize {
        self.n_states() + k * self.nu + i
    }
    /// The slack of y_{k+1}.
    fn delta(&self, k: usize, o: usize) -> usize {
        self.n_states() + self.n * self.nu + k * self.ny + o
    }
    fn vars(&self) -> usize {
        self.n_states() + self.n * (self.nu + self.ny)
    }
}

/// A sparse matrix in the making; exact zeros (the structure of a
/// block-diagonal aggregate) are left out.
#[derive(Default)]
struct Triplets {
    rows: Vec<usize>,
    cols: Vec<usize>,
    values: Vec<f64>,
}

impl Triplets {
    fn push(&mut self, r: usize, c: usize, v: f64) {
        if v != 0.0 {
            self.rows.push(r);
            self.cols.push(c);
            self.values.push(v);
        }
    }

    fn into_csc(self, m: usize, n: usize) -> CscMatrix<f64> {
        CscMatrix::new_from_triplets(m, n, self.rows, self.cols, self.values)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// One room, T+ = 0.5 T + 0.5 Ta + 0.001 K/W u over one-hour steps, from
    /// 20 degC with Ta = 0 and 20 degC wanted at both steps.
    fn room(u_max: f64, formulation: Formulation) -> Box<dyn Optimizer> {
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        let model = LpModel::sampled(m(0.5), m(0.001), m(0.5), m(1.0));
        let settings = LpSettings {
            horizon: 2,
            u_max,
            formulation,
            weight: 100.0,
            ..LpSettings::default()
        };
        optimizer(model, settings).unwrap()
    }

    fn solve(lp: &mut Box<dyn Optimizer>, price: [f64; 2]) -> Plan {
        let x0 = DVector::from_element(1, 20.0);
        let d = DMatrix::zeros(1, 2);
        let low = DMatrix::from_element(1, 2, 20.0);
        let high = DMatrix::from_element(1, 2, 30.0);
        let h = Horizon {
            x0: &x0,
            disturbances: &d,
            low: &low,
            high: &high,
            price: &price,
        };
        lp.plan(&h).unwrap()
    }

    // By hand: T1 = 10 + 0.001 u0 and T2 = 0.5 T1 + 0.001 u1, both >= 20.
    // A watt at step 0 lifts T2 by half what a watt at step 1 does.
    #[test]
    fn flat_price_heats_just_in_time() {
        for f in Formulation::ALL {
            let p = solve(&mut room(20_000.0, f), [1.0, 1.0]);
            assert_relative_eq!(p.u[(0, 0)], 10_000.0, max_relative = 1e-6);
            assert_relative_eq!(p.u[(0, 1)], 10_000.0, max_relative = 1e-6);
            assert_relative_eq!(p.objective, 20.0, max_relative = 1e-6);
            assert_relative_eq!(p.outputs[(0, 1)], 20.0, max_relative = 1e-6);
        }
    }

    // Price 3 at step 1: each preheating watt saves 0.5 W at triple price, so
    // u0 goes to its bound 12 kW (T1 = 22) and u1 = (20 - 11) / 0.001 = 9 kW.
    #[test]
    fn a_dear_second_step_preheats_up_to_the_bound() {
        for f in Formulation::ALL {
            let p = solve(&mut room(12_000.0, f), [1.0, 3.0]);
            assert_relative_eq!(p.u[(0, 0)], 12_000.0, max_relative = 1e-6);
            assert_relative_eq!(p.u[(0, 1)], 9_000.0, max_relative = 1e-6);
            assert_relative_eq!(p.objective, 12.0 + 27.0, max_relative = 1e-6);
        }
    }

    // At most 9 kW: T1 = 19 (slack 1), T2 = 9.5 + 9 = 18.5 (slack 1.5); the
    // weight makes full heat cheaper than any discomfort.
    #[test]
    fn out_of_reach_comfort_uses_the_slack() {
        for f in Formulation::ALL {
            let mut lp = room(9_000.0, f);
            let p = solve(&mut lp, [1.0, 1.0]);
            assert_relative_eq!(p.u[(0, 0)], 9_000.0, max_relative = 1e-6);
            assert_relative_eq!(p.delta[(0, 0)], 1.0, max_relative = 1e-5);
            assert_relative_eq!(p.delta[(0, 1)], 1.5, max_relative = 1e-5);
            assert_relative_eq!(p.objective, 18.0 + 100.0 * 2.5, max_relative = 1e-6);
            // The structure is reused: a second solve with a new price still answers right.
            let p = solve(&mut lp, [2.0, 1.0]);
            assert_relative_eq!(p.objective, 27.0 + 250.0, max_relative = 1e-6);
        }
    }

    /// Half a step: x = 0.5 x0 + 0.001 u; the whole: 0.25 x0 + 0.0015 u. From
    /// 10 degC to 20: the end of the step needs 11.67 kW, the half 15 kW.
    #[test]
    fn comfort_holds_at_the_checkpoints_inside_a_step() {
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        for f in Formulation::ALL {
            let mut model = LpModel::sampled(m(0.25), m(0.0015), m(0.0), m(1.0));
            let settings = LpSettings {
                horizon: 2,
                u_max: 50_000.0,
                formulation: f,
                ..LpSettings::default()
            };
            let x0 = DVector::from_element(1, 10.0);
            let d = DMatrix::zeros(1, 2);
            let (low, high) = (
                DMatrix::from_element(1, 2, 20.0),
                DMatrix::from_element(1, 2, 90.0),
            );
            let price = [1.0, 1.0];
            let h = Horizon {
                x0: &x0,
                disturbances: &d,
                low: &low,
                high: &high,
                price: &price,
            };
            let end_only = optimizer(model.clone(), settings.clone())
                .unwrap()
                .plan(&h)
                .unwrap();
            assert_relative_eq!(end_only.u[(0, 0)], 17.5 / 0.0015, max_relative = 1e-6);
            model.checkpoints.insert(
                0,
                Checkpoint {
                    fraction: 0.5,
                    a: m(0.5),
                    bu: m(0.001),
                    bd: m(0.0),
                },
            );
            let (low, high) = (
                DMatrix::from_element(1, 4, 20.0),
                DMatrix::from_element(1, 4, 90.0),
            );
            let h = Horizon {
                low: &low,
                high: &high,
                ..h
            };
            let both = optimizer(model, settings).unwrap().plan(&h).unwrap();
            assert_relative_eq!(both.u[(0, 0)], 15_000.0, max_relative = 1e-6);
            // Step 1 from T1 = 2.5 + 22.5 = 25, above the bound: now the end
            // binds, (20 - 6.25) / 0.0015 (the half needs only 7.5 kW).
            assert_relative_eq!(both.u[(0, 1)], 13.75 / 0.0015, max_relative = 1e-6);
        }
    }
}
