//! The optimizer: the paper's equation 3 as a linear program over a horizon
//! of N steps, solved by Clarabel,
//!
//! ```text
//! min  sum_k (price_k u_k + w delta_k) dt
//! s.t. x_{k+1} = A x_k + Bu u_k + Bd d_k,   y_k = C x_k
//!      low_k - delta_k <= y_k <= high_k + delta_k,   0 <= u_k <= u_max,   delta_k >= 0
//! ```
//!
//! with one slack per output and step. Two formulations of the same program:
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
use nalgebra::{DMatrix, DVector};

/// What the optimizer needs of one step: the state estimate and, for the
/// steps ahead, the forecast disturbances, comfort bounds and price.
pub struct Horizon<'a> {
    /// The state at the start of the horizon.
    pub x0: &'a DVector<f64>,
    /// Disturbances `d_0 .. d_{N-1}` (one column per step), in the model's order.
    pub disturbances: &'a DMatrix<f64>,
    /// Comfort bounds for `y_1 .. y_N`, degC, one column per step.
    pub low: &'a DMatrix<f64>,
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
    pub iterations: u32,
}

#[derive(Debug, thiserror::Error)]
pub enum OptimizerError {
    #[error("the LP solver stopped with {0:?}")]
    Failed(SolverStatus),
    #[error("the LP could not be set up: {0}")]
    Setup(String),
}

/// An optimizer plans the inputs over a horizon.
pub trait Optimizer {
    fn plan(&mut self, horizon: &Horizon) -> Result<Plan, OptimizerError>;
}

/// How the linear program is written (see the module comment).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Formulation {
    /// States eliminated: fewer variables, denser rows. The default: faster
    /// on fsid's block-diagonal aggregates (BENCHMARKS.md).
    #[default]
    Condensed,
    /// States as variables with equality rows: sparser, larger.
    Sparse,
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
    pub formulation: Formulation,
}

impl Default for LpSettings {
    fn default() -> Self {
        Self {
            horizon: 24,
            step: 3600.0,
            u_max: 2000.0,
            weight: 10.0,
            formulation: Formulation::Condensed,
        }
    }
}

/// The model the LP plans with, split into controls and disturbances.
#[derive(Debug, Clone)]
pub struct LpModel {
    pub a: DMatrix<f64>,
    /// Heat inputs, K per W and step.
    pub bu: DMatrix<f64>,
    pub bd: DMatrix<f64>,
    pub c: DMatrix<f64>,
}

/// The paper's equation 3, solved by Clarabel with its structure kept between steps.
pub struct LinearMpc {
    model: LpModel,
    settings: LpSettings,
    /// `C A^i Bu` (K per kW), `C A^i Bd` and `C A^i` for i = 0..=N.
    markov_u: Vec<DMatrix<f64>>,
    markov_d: Vec<DMatrix<f64>>,
    powers: Vec<DMatrix<f64>>,
    a_matrix: CscMatrix<f64>,
    cones: Vec<SupportedConeT<f64>>,
    solver: Option<DefaultSolver<f64>>,
}

impl LinearMpc {
    pub fn new(model: LpModel, settings: LpSettings) -> Result<Self, OptimizerError> {
        let n = settings.horizon;
        if n == 0 || !(settings.step > 0.0 && settings.u_max >= 0.0 && settings.weight > 0.0) {
            return Err(OptimizerError::Setup(
                "the horizon, step and weight must be positive and u_max not negative".into(),
            ));
        }
        let mut powers = vec![DMatrix::identity(model.a.nrows(), model.a.ncols())];
        for i in 0..n {
            powers.push(&model.a * &powers[i]);
        }
        let powers: Vec<DMatrix<f64>> = powers.iter().map(|p| &model.c * p).collect();
        let markov_u = powers.iter().map(|p| p * &model.bu * 1000.0).collect();
        let markov_d = powers.iter().map(|p| p * &model.bd).collect();
        let mut lp = Self {
            model,
            settings,
            markov_u,
            markov_d,
            powers,
            a_matrix: CscMatrix::zeros((0, 0)),
            cones: Vec::new(),
            solver: None,
        };
        let (a, cones) = lp.constraints();
        lp.a_matrix = a;
        lp.cones = cones;
        Ok(lp)
    }

    pub fn settings(&self) -> &LpSettings {
        &self.settings
    }

    fn dims(&self) -> Dims {
        Dims {
            n: self.settings.horizon,
            nx: self.model.a.nrows(),
            nu: self.model.bu.ncols(),
            ny: self.model.c.nrows(),
            states: matches!(self.settings.formulation, Formulation::Sparse),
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
        // The output y_{k+1} as a row over the variables, for sign +1 (upper) and -1 (lower).
        for sign in [-1.0, 1.0] {
            for k in 0..d.n {
                for o in 0..d.ny {
                    let r = row + k * d.ny + o;
                    if d.states {
                        for s in 0..d.nx {
                            t.push(r, d.x(k, s), sign * self.model.c[(o, s)]);
                        }
                    } else {
                        for j in 0..=k {
                            let g = &self.markov_u[k - j];
                            for i in 0..d.nu {
                                t.push(r, d.u(j, i), sign * g[(o, i)]);
                            }
                        }
                    }
                    t.push(r, d.delta(k, o), -1.0);
                }
            }
            row += d.n * d.ny;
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

    /// The outputs `y_1 .. y_N` with no heat: the response to the state and the forecast.
    fn free_response(&self, h: &Horizon) -> DMatrix<f64> {
        let d = self.dims();
        let mut f = DMatrix::zeros(d.ny, d.n);
        for k in 0..d.n {
            let mut y = &self.powers[k + 1] * h.x0;
            for j in 0..=k {
                y += &self.markov_d[k - j] * h.disturbances.column(j);
            }
            f.set_column(k, &y);
        }
        f
    }

    fn rhs(&self, h: &Horizon, free: &DMatrix<f64>) -> Vec<f64> {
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
        // With the states eliminated the free response moves to the right-hand side.
        let offset = |k: usize, o: usize| if d.states { 0.0 } else { free[(o, k)] };
        for k in 0..d.n {
            for o in 0..d.ny {
                b.push(offset(k, o) - h.low[(o, k)]);
            }
        }
        for k in 0..d.n {
            for o in 0..d.ny {
                b.push(h.high[(o, k)] - offset(k, o));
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
        let d = self.dims();
        let ok = h.x0.len() == d.nx
            && h.disturbances.shape() == (self.model.bd.ncols(), d.n)
            && h.low.shape() == (d.ny, d.n)
            && h.high.shape() == (d.ny, d.n)
            && h.price.len() == d.n;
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
}

impl Optimizer for LinearMpc {
    fn plan(&mut self, h: &Horizon) -> Result<Plan, OptimizerError> {
        self.check(h)?;
        let free = self.free_response(h);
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
            return Err(OptimizerError::Failed(sol.status));
        }
        let z = sol.x.clone();
        let (objective, iterations) = (sol.obj_val, sol.iterations);
        Ok(self.unpack(&z, &free, objective, iterations))
    }
}

impl LinearMpc {
    fn unpack(&self, z: &[f64], free: &DMatrix<f64>, objective: f64, iterations: u32) -> Plan {
        let d = self.dims();
        let u = DMatrix::from_fn(d.nu, d.n, |i, k| 1000.0 * z[d.u(k, i)].max(0.0));
        let delta = DMatrix::from_fn(d.ny, d.n, |o, k| z[d.delta(k, o)].max(0.0));
        let mut outputs = free.clone();
        for k in 0..d.n {
            for j in 0..=k {
                outputs.set_column(
                    k,
                    &(outputs.column(k) + &self.markov_u[k - j] * u.column(j) / 1000.0),
                );
            }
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
    fn room(u_max: f64, formulation: Formulation) -> LinearMpc {
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        let model = LpModel {
            a: m(0.5),
            bu: m(0.001),
            bd: m(0.5),
            c: m(1.0),
        };
        let settings = LpSettings {
            horizon: 2,
            u_max,
            formulation,
            weight: 100.0,
            ..LpSettings::default()
        };
        LinearMpc::new(model, settings).unwrap()
    }

    fn solve(lp: &mut LinearMpc, price: [f64; 2]) -> Plan {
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
        for f in [Formulation::Condensed, Formulation::Sparse] {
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
        for f in [Formulation::Condensed, Formulation::Sparse] {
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
        for f in [Formulation::Condensed, Formulation::Sparse] {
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
}
