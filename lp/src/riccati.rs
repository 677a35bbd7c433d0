//! The paper's LP over the horizon by a primal-dual interior point whose
//! Newton step is a backward Riccati recursion over the stages, so that its
//! cost grows linearly in the horizon N (O(N nx^3) per iteration) whatever
//! the coupling between zones: the `riccati` formulation, and the solver the
//! zone simplex hands a block too large for its dense tableau.
//!
//! The LP, with stage k = 0 .. N-1 holding the state x_k (x_0 given), the
//! heat u_k (kW) and the comfort slack delta_k of the outputs at the
//! checkpoints of step k (`crate::optimizer`), hours as the time unit:
//!
//! ```text
//! min  sum_k price_k h 1'u_k + w h 1'delta_k
//! s.t. x_{k+1} = A x_k + Bu u_k + Bd d_k                        (k < N-1)
//!      G (x_k, u_k, delta_k) + s_k = h_k,  s_k >= 0:
//!        -u_k <= 0,  u_k <= u_max,  -delta_k <= 0,
//!        low_kj - delta_k <= y_kj = C A_j x_k + C Bu_j u_k + C Bd_j d_k <= high_kj + delta_k
//! ```
//!
//! Mehrotra's predictor-corrector on it, from an infeasible start (every
//! residual is carried): with `lambda` the inequalities' multipliers and
//! `pi_k` those of the dynamics into x_k, a Newton step eliminates the
//! slacks and multipliers of the inequalities,
//! `d lambda = t + W G dz` with `W = diag(lambda / s)`, `t = (lambda r_g - r_s) / s`,
//! which leaves an equality-constrained QP in `dz = (dx_k, du_k, ddelta_k)`:
//! stage Hessian `G'WG` (the barrier's positive diagonal on u and delta,
//! `(C A_j)' D (C A_j)` on x), gradient `r_z + G't`, the dynamics linearised.
//! The slacks delta_k enter no other stage, so each is eliminated within its
//! stage (a scalar Schur complement per output); what is left is an LQ
//! problem in (x, u), solved by the Riccati recursion
//!
//! ```text
//! R~ = R + Bu'P Bu = L L',  K~ = L^-1 (S + Bu'P A),  P_k = Q + A'P A - K~'K~
//! ```
//!
//! backward from P_N = 0, then forward for the step. The factorisation is
//! done once per iteration and used twice (predictor and corrector). This
//! is Rao, Wright and Rawlings, "Application of interior-point methods to
//! model predictive control" (JOTA 99, 1998), the idea that HPIPM (Frison
//! and Diehl, 2020) implements with its own dense kernels; written here
//! for fsid's LP with nalgebra's. A step after the first starts from the
//! last optimum shifted a stage (its slacks and multipliers pushed off the
//! boundary), and from a cold start if that fails. Every buffer is
//! allocated when the optimizer is built: a step allocates only its
//! returned [`Plan`] and, inside nalgebra's `gemm`, matrixmultiply's packing
//! buffer per product (an allocation-free product was 1.6 times slower:
//! BENCHMARKS.md).

use nalgebra::{DMatrix, DVector};

use crate::optimizer::{Horizon, LpModel, LpSettings, Optimizer, OptimizerError, Plan};

/// Relative tolerance on the residuals and the duality gap.
const TOLERANCE: f64 = 1e-10;
/// Newton iterations at most.
const MAX_ITERATIONS: u32 = 100;
/// The least slack and multiplier of a warm start. On the bench's coupled
/// house (N = 24) the mean iterations per step were 16.0 cold, 11.5 warm at
/// 0.01, 10.0 at 0.1 and 0.3, 10.5 at 1; at 1e-4 some warm starts failed.
const WARM_FLOOR: f64 = 0.1;
/// The fraction of the step to the boundary taken.
const STEP_BACK: f64 = 0.995;

/// Sizes of the stage problem.
#[derive(Debug, Clone, Copy)]
struct Dims {
    /// Stages (the horizon).
    n: usize,
    nx: usize,
    /// Heat inputs in the LP (none when u_max is 0: the heat is then fixed at 0).
    nu: usize,
    ny: usize,
    /// Comfort checkpoints per step.
    m: usize,
}

impl Dims {
    /// Stage variables `z = (x, u)`.
    fn nz(&self) -> usize {
        self.nx + self.nu
    }
    /// Outputs at all checkpoints of a step.
    fn my(&self) -> usize {
        self.m * self.ny
    }
    /// Inequality rows per stage: u >= 0, u <= u_max, delta >= 0, then
    /// the lower and the upper comfort rows (index `j ny + o`).
    fn nr(&self) -> usize {
        2 * self.nu + self.ny + 2 * self.my()
    }
    fn up(&self) -> usize {
        self.nu
    }
    fn slack(&self) -> usize {
        2 * self.nu
    }
    fn low(&self) -> usize {
        2 * self.nu + self.ny
    }
    fn high(&self) -> usize {
        2 * self.nu + self.ny + self.my()
    }
}

/// A primal-dual point, or a step from one: per stage (column k) the
/// variables `z = (x, u)`, the comfort slacks, the inequality slacks `s` and
/// multipliers `lambda`, and `pi` of the dynamics into x_k (column 0 unused).
#[derive(Debug, Clone)]
struct Point {
    z: DMatrix<f64>,
    delta: DMatrix<f64>,
    s: DMatrix<f64>,
    lambda: DMatrix<f64>,
    pi: DMatrix<f64>,
}

impl Point {
    fn zeros(d: &Dims) -> Self {
        Self {
            z: DMatrix::zeros(d.nz(), d.n),
            delta: DMatrix::zeros(d.ny, d.n),
            s: DMatrix::zeros(d.nr(), d.n),
            lambda: DMatrix::zeros(d.nr(), d.n),
            pi: DMatrix::zeros(d.nx, d.n),
        }
    }
}

/// The step's data, in the LP's units.
#[derive(Debug, Clone)]
struct StepData {
    /// `Bd d_k`, K.
    bd_d: DMatrix<f64>,
    /// `C Bd_j d_k` per checkpoint output `j ny + o`.
    f: DMatrix<f64>,
    low: DMatrix<f64>,
    high: DMatrix<f64>,
    /// Cost of a kW over step k (price times hours).
    price: Vec<f64>,
    /// Cost of a kelvin of slack over a step.
    weight: f64,
    /// u_max, kW.
    u_max: f64,
}

/// The residuals of the KKT conditions at the current point.
#[derive(Debug, Clone)]
struct Residuals {
    /// `G z + s - h`.
    g: DMatrix<f64>,
    /// Stationarity in `z`, and in delta.
    z: DMatrix<f64>,
    delta: DMatrix<f64>,
    /// Dynamics into x_k (column 0 unused): `A x_{k-1} + Bu u_{k-1} + Bd d_{k-1} - x_k`.
    dynamics: DMatrix<f64>,
    /// Complementarity target: the right side `r_s` of `Lambda ds + S dlambda = -r_s`.
    s: DMatrix<f64>,
}

/// The factorisation of one iteration's Newton system, and its solve's work space.
#[derive(Debug, Clone)]
struct Factors {
    /// `lambda / s` per row.
    w: DMatrix<f64>,
    /// Per stage: row o of the coupling between delta_o and z (`c_o'`), and
    /// delta_o's own curvature (column k).
    coupling: Vec<DMatrix<f64>>,
    curvature: DMatrix<f64>,
    /// Per stage: the cost-to-go's Hessian P_k, the factor L_k of R~ and K~_k.
    p: Vec<DMatrix<f64>>,
    l: Vec<DMatrix<f64>>,
    k: Vec<DMatrix<f64>>,
    /// The linear pass: `L^-1 g~_u` and the cost-to-go's gradient p_k.
    ell: DMatrix<f64>,
    grad: DMatrix<f64>,
    /// The reduced gradient per stage, in z and in delta, and `t`.
    gz: DMatrix<f64>,
    gd: DMatrix<f64>,
    t: DMatrix<f64>,
}

/// Stage-sized scratch.
#[derive(Debug, Clone)]
struct Scratch {
    hessian: DMatrix<f64>,
    weighted: DMatrix<f64>,
    coupling: DMatrix<f64>,
    scaled: DMatrix<f64>,
    k_t: DMatrix<f64>,
    pa: DMatrix<f64>,
    pb: DMatrix<f64>,
    x: DVector<f64>,
    next: DVector<f64>,
    u: DVector<f64>,
    y: DVector<f64>,
    diff: DVector<f64>,
    rows: DVector<f64>,
    z: DVector<f64>,
    delta: DVector<f64>,
}

/// The Riccati-structured interior point on the whole LP.
#[derive(Debug, Clone)]
pub struct RiccatiIpm {
    model: LpModel,
    settings: LpSettings,
    d: Dims,
    a: DMatrix<f64>,
    /// K per kW.
    bu: DMatrix<f64>,
    bd: DMatrix<f64>,
    /// `A'`, `Bu'` and `outputs'`, kept so that every product of the
    /// factorisation is nalgebra's blocked `gemm` (its `gemm_tr` is a dot
    /// product per entry, twice as slow here).
    a_t: DMatrix<f64>,
    bu_t: DMatrix<f64>,
    outputs_t: DMatrix<f64>,
    /// `[C A_j  C Bu_j]` stacked by checkpoint (row `j ny + o`), Bu in K per kW.
    outputs: DMatrix<f64>,
    /// `C Bd_j` stacked the same way.
    c_bd: DMatrix<f64>,
    data: StepData,
    at: Point,
    step: Point,
    r: Residuals,
    f: Factors,
    tmp: Scratch,
    /// Whether `at` holds the last step's optimum (a warm start).
    solved: bool,
}

impl RiccatiIpm {
    /// The LP of `model` under `settings`, its work space allocated once.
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
        let (nx, ny, m) = (model.a.nrows(), model.c.nrows(), model.checkpoints.len());
        // No heat to plan when none may be given: the LP keeps the slacks only.
        let nu = if settings.u_max > 0.0 {
            model.bu.ncols()
        } else {
            0
        };
        let d = Dims { n, nx, nu, ny, m };
        let heat = |bu: &DMatrix<f64>| bu.columns(0, nu) * 1000.0;
        let mut outputs = DMatrix::zeros(d.my(), d.nz());
        let mut c_bd = DMatrix::zeros(d.my(), model.bd.ncols());
        for (j, p) in model.checkpoints.iter().enumerate() {
            let rows = j * ny;
            outputs
                .view_mut((rows, 0), (ny, nx))
                .copy_from(&(&model.c * &p.a));
            outputs
                .view_mut((rows, nx), (ny, nu))
                .copy_from(&(&model.c * heat(&p.bu)));
            c_bd.view_mut((rows, 0), (ny, model.bd.ncols()))
                .copy_from(&(&model.c * &p.bd));
        }
        let bu = heat(&model.bu);
        Ok(Self {
            a_t: model.a.transpose(),
            bu_t: bu.transpose(),
            outputs_t: outputs.transpose(),
            a: model.a.clone(),
            bu,
            bd: model.bd.clone(),
            outputs,
            c_bd,
            data: StepData {
                bd_d: DMatrix::zeros(nx, n),
                f: DMatrix::zeros(d.my(), n),
                low: DMatrix::zeros(d.my(), n),
                high: DMatrix::zeros(d.my(), n),
                price: vec![0.0; n],
                weight: 0.0,
                u_max: 0.0,
            },
            at: Point::zeros(&d),
            step: Point::zeros(&d),
            r: Residuals {
                g: DMatrix::zeros(d.nr(), n),
                z: DMatrix::zeros(d.nz(), n),
                delta: DMatrix::zeros(ny, n),
                dynamics: DMatrix::zeros(nx, n),
                s: DMatrix::zeros(d.nr(), n),
            },
            f: Factors {
                w: DMatrix::zeros(d.nr(), n),
                coupling: vec![DMatrix::zeros(ny, d.nz()); n],
                curvature: DMatrix::zeros(ny, n),
                p: vec![DMatrix::zeros(nx, nx); n],
                l: vec![DMatrix::zeros(nu, nu); n],
                k: vec![DMatrix::zeros(nu, nx); n],
                ell: DMatrix::zeros(nu, n),
                grad: DMatrix::zeros(nx, n),
                gz: DMatrix::zeros(d.nz(), n),
                gd: DMatrix::zeros(ny, n),
                t: DMatrix::zeros(d.nr(), n),
            },
            tmp: Scratch {
                hessian: DMatrix::zeros(d.nz(), d.nz()),
                weighted: DMatrix::zeros(d.my(), d.nz()),
                coupling: DMatrix::zeros(ny, d.nz()),
                scaled: DMatrix::zeros(d.nz(), ny),
                k_t: DMatrix::zeros(nx, nu),
                pa: DMatrix::zeros(nx, nx),
                pb: DMatrix::zeros(nx, nu),
                x: DVector::zeros(nx),
                next: DVector::zeros(nx),
                u: DVector::zeros(nu),
                y: DVector::zeros(d.my()),
                diff: DVector::zeros(d.my()),
                rows: DVector::zeros(d.nr()),
                z: DVector::zeros(d.nz()),
                delta: DVector::zeros(ny),
            },
            d,
            model,
            settings,
            solved: false,
        })
    }

    /// The step's forecast, bounds and prices into the LP's data.
    fn load(&mut self, h: &Horizon) {
        let d = self.d;
        let hours = self.settings.step / 3600.0;
        let data = &mut self.data;
        for k in 0..d.n {
            let dk = h.disturbances.column(k);
            data.bd_d.column_mut(k).gemv(1.0, &self.bd, &dk, 0.0);
            data.f.column_mut(k).gemv(1.0, &self.c_bd, &dk, 0.0);
            for j in 0..d.m {
                for o in 0..d.ny {
                    data.low[(j * d.ny + o, k)] = h.low[(o, k * d.m + j)];
                    data.high[(j * d.ny + o, k)] = h.high[(o, k * d.m + j)];
                }
            }
            data.price[k] = h.price[k] * hours;
        }
        data.weight = self.settings.weight * hours;
        data.u_max = self.settings.u_max / 1000.0;
        self.at.z.view_mut((0, 0), (d.nx, 1)).copy_from(h.x0);
    }

    /// A cold start: heat at half its bound, the states it leads to, each
    /// slack a kelvin beyond the violation of its bounds, every inequality
    /// slack what that leaves and every multiplier 1.
    fn start(&mut self) {
        let d = self.d;
        let u_max = self.data.u_max;
        let at = &mut self.at;
        for k in 0..d.n {
            at.z.view_mut((d.nx, k), (d.nu, 1)).fill(0.5 * u_max);
            if k + 1 < d.n {
                let (x, u) = (
                    at.z.view((0, k), (d.nx, 1)),
                    at.z.view((d.nx, k), (d.nu, 1)),
                );
                self.tmp.x.copy_from(&self.data.bd_d.column(k));
                self.tmp.x.gemm(1.0, &self.a, &x, 1.0);
                self.tmp.x.gemm(1.0, &self.bu, &u, 1.0);
                at.z.view_mut((0, k + 1), (d.nx, 1)).copy_from(&self.tmp.x);
            }
            self.tmp.y.gemv(1.0, &self.outputs, &at.z.column(k), 0.0);
            self.tmp.y += self.data.f.column(k);
            at.delta.column_mut(k).fill(0.0);
            for r in 0..d.my() {
                let (y, o) = (self.tmp.y[r], r % d.ny);
                let off = (self.data.low[(r, k)] - y).max(y - self.data.high[(r, k)]);
                at.delta[(o, k)] = at.delta[(o, k)].max(off);
            }
            at.delta.column_mut(k).add_scalar_mut(1.0);
        }
        at.pi.fill(0.0);
        at.lambda.fill(1.0);
        at.s.fill(1.0);
        self.residuals();
        // The slacks that make G z + s = h where that leaves them positive.
        for (s, r) in self.at.s.iter_mut().zip(self.r.g.iter()) {
            *s = (*s - r).max(1e-2);
        }
    }

    /// A warm start: the last optimum a stage on (its last stage kept), the
    /// new state in x_0, every slack and multiplier pushed off the boundary.
    fn shift(&mut self) {
        let d = self.d;
        let x0 = &mut self.tmp.x;
        x0.copy_from(&self.at.z.view((0, 0), (d.nx, 1)));
        for m in [
            &mut self.at.z,
            &mut self.at.delta,
            &mut self.at.s,
            &mut self.at.lambda,
            &mut self.at.pi,
        ] {
            let rows = m.nrows();
            m.as_mut_slice().copy_within(rows.., 0);
        }
        self.at.z.view_mut((0, 0), (d.nx, 1)).copy_from(x0);
        self.at.s.apply(|v| *v = v.max(WARM_FLOOR));
        self.at.lambda.apply(|v| *v = v.max(WARM_FLOOR));
    }

    /// `out = G (z, delta)` for one stage's rows.
    fn apply_g(
        d: &Dims,
        outputs: &DMatrix<f64>,
        z: &DVector<f64>,
        delta: &DVector<f64>,
        y: &mut DVector<f64>,
        out: &mut DVector<f64>,
    ) {
        y.gemv(1.0, outputs, z, 0.0);
        for i in 0..d.nu {
            out[i] = -z[d.nx + i];
            out[d.up() + i] = z[d.nx + i];
        }
        for o in 0..d.ny {
            out[d.slack() + o] = -delta[o];
        }
        for r in 0..d.my() {
            let o = r % d.ny;
            out[d.low() + r] = -y[r] - delta[o];
            out[d.high() + r] = y[r] - delta[o];
        }
    }

    /// `(gz, gd) = G' v` for one stage's rows `v`.
    fn apply_gt(
        d: &Dims,
        outputs: &DMatrix<f64>,
        v: &DVector<f64>,
        diff: &mut DVector<f64>,
        gz: &mut DVector<f64>,
        gd: &mut DVector<f64>,
    ) {
        for r in 0..d.my() {
            diff[r] = v[d.high() + r] - v[d.low() + r];
        }
        gz.gemv_tr(1.0, outputs, diff, 0.0);
        for i in 0..d.nu {
            gz[d.nx + i] += v[d.up() + i] - v[i];
        }
        for o in 0..d.ny {
            gd[o] = -v[d.slack() + o];
        }
        for r in 0..d.my() {
            gd[r % d.ny] -= v[d.low() + r] + v[d.high() + r];
        }
    }

    /// The KKT residuals at the current point (all but complementarity).
    fn residuals(&mut self) {
        let d = self.d;
        let (at, data, t) = (&self.at, &self.data, &mut self.tmp);
        for k in 0..d.n {
            t.z.copy_from(&at.z.column(k));
            t.delta.copy_from(&at.delta.column(k));
            Self::apply_g(&d, &self.outputs, &t.z, &t.delta, &mut t.y, &mut t.rows);
            let mut g = self.r.g.column_mut(k);
            g.copy_from(&t.rows);
            g += at.s.column(k);
            for i in 0..d.nu {
                g[d.up() + i] -= data.u_max;
            }
            for r in 0..d.my() {
                g[d.low() + r] -= data.f[(r, k)] - data.low[(r, k)];
                g[d.high() + r] -= data.high[(r, k)] - data.f[(r, k)];
            }
            t.rows.copy_from(&at.lambda.column(k));
            Self::apply_gt(
                &d,
                &self.outputs,
                &t.rows,
                &mut t.diff,
                &mut t.z,
                &mut t.delta,
            );
            for i in 0..d.nu {
                t.z[d.nx + i] += data.price[k];
            }
            t.delta.add_scalar_mut(data.weight);
            if k >= 1 {
                let mut x = t.z.rows_mut(0, d.nx);
                x -= at.pi.column(k);
            }
            if k + 1 < d.n {
                let next = at.pi.column(k + 1);
                t.z.rows_mut(0, d.nx).gemv_tr(1.0, &self.a, &next, 1.0);
                t.z.rows_mut(d.nx, d.nu).gemv_tr(1.0, &self.bu, &next, 1.0);
            }
            self.r.z.column_mut(k).copy_from(&t.z);
            self.r.delta.column_mut(k).copy_from(&t.delta);
            if k >= 1 {
                let (x, u) = (
                    at.z.view((0, k - 1), (d.nx, 1)),
                    at.z.view((d.nx, k - 1), (d.nu, 1)),
                );
                let mut e = self.r.dynamics.column_mut(k);
                e.copy_from(&data.bd_d.column(k - 1));
                e.gemm(1.0, &self.a, &x, 1.0);
                e.gemm(1.0, &self.bu, &u, 1.0);
                e -= at.z.view((0, k), (d.nx, 1));
            }
        }
    }

    /// The largest residuals (primal, dual), each relative to its data's
    /// scale, and the mean complementarity.
    fn measure(&self) -> (f64, f64, f64) {
        let d = self.d;
        let inf = |m: &DMatrix<f64>| m.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        let scale_p = 1.0 + inf(&self.data.low).max(inf(&self.data.high));
        let primal = inf(&self.r.g).max(inf(&self.r.dynamics)) / scale_p;
        let mut dual = inf(&self.r.delta);
        for k in 0..d.n {
            // x_0 is data: its stationarity is no condition.
            let from = if k == 0 { d.nx } else { 0 };
            for v in self.r.z.column(k).iter().skip(from) {
                dual = dual.max(v.abs());
            }
        }
        let scale_d =
            1.0 + self.data.weight + self.data.price.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        let mu = self.at.s.dot(&self.at.lambda) / (d.n * d.nr()) as f64;
        (primal, dual / scale_d, mu)
    }

    /// The objective at the current point, kWh at price 1.
    fn objective(&self) -> f64 {
        let d = self.d;
        (0..d.n)
            .map(|k| {
                self.data.price[k] * self.at.z.view((d.nx, k), (d.nu, 1)).sum()
                    + self.data.weight * self.at.delta.column(k).sum()
            })
            .sum()
    }

    /// The stage Hessian of the Newton system with delta eliminated, into
    /// `tmp.hessian`; delta's coupling and curvature kept for the solves.
    fn stage_hessian(&mut self, k: usize) {
        let d = self.d;
        let (w, t) = (self.f.w.column(k), &mut self.tmp);
        t.coupling.fill(0.0);
        let curvature = &mut self.f.curvature;
        for o in 0..d.ny {
            curvature[(o, k)] = w[d.slack() + o];
        }
        for r in 0..d.my() {
            let (lo, hi) = (w[d.low() + r], w[d.high() + r]);
            t.diff[r] = lo + hi;
            curvature[(r % d.ny, k)] += lo + hi;
        }
        // Row r of G on z is -M_r (low) and +M_r (high), on delta_o -1 both.
        for c in 0..d.nz() {
            for r in 0..d.my() {
                let (lo, hi) = (w[d.low() + r], w[d.high() + r]);
                t.coupling[(r % d.ny, c)] += (lo - hi) * self.outputs[(r, c)];
            }
        }
        // With one checkpoint delta_o couples to row o alone and its Schur
        // complement is a weight on that row: (lo + hi) - (lo - hi)^2 / h_o.
        let single = d.m == 1;
        if single {
            for o in 0..d.ny {
                let (lo, hi) = (w[d.low() + o], w[d.high() + o]);
                t.diff[o] -= (lo - hi) * (lo - hi) / curvature[(o, k)];
            }
        }
        for c in 0..d.nz() {
            for r in 0..d.my() {
                t.weighted[(r, c)] = t.diff[r] * self.outputs[(r, c)];
            }
        }
        t.hessian.gemm(1.0, &self.outputs_t, &t.weighted, 0.0);
        for i in 0..d.nu {
            t.hessian[(d.nx + i, d.nx + i)] += w[i] + w[d.up() + i];
        }
        if !single {
            // Minus the coupling's Schur complement: sum_o c_o c_o' / h_o.
            for o in 0..d.ny {
                let c = 1.0 / curvature[(o, k)];
                for i in 0..d.nz() {
                    t.scaled[(i, o)] = c * t.coupling[(o, i)];
                }
            }
            t.hessian.gemm(-1.0, &t.scaled, &t.coupling, 1.0);
        }
        self.f.coupling[k].copy_from(&t.coupling);
    }

    /// The backward Riccati recursion of this iteration's Newton system.
    fn factor(&mut self) -> Result<(), OptimizerError> {
        let d = self.d;
        for (w, (l, s)) in self
            .f
            .w
            .iter_mut()
            .zip(self.at.lambda.iter().zip(self.at.s.iter()))
        {
            *w = l / s;
        }
        for k in (0..d.n).rev() {
            self.stage_hessian(k);
            let t = &mut self.tmp;
            let (head, tail) = self.f.p.split_at_mut(k + 1);
            // The next stage's cost-to-go: Q += A'PA, S' += A'P Bu, R += Bu'P Bu.
            if let Some(p) = tail.first() {
                t.pa.gemm(1.0, p, &self.a, 0.0);
                t.pb.gemm(1.0, p, &self.bu, 0.0);
                let mut h = t.hessian.view_mut((0, 0), (d.nx, d.nx));
                h.gemm(1.0, &self.a_t, &t.pa, 1.0);
                let mut h = t.hessian.view_mut((0, d.nx), (d.nx, d.nu));
                h.gemm(1.0, &self.a_t, &t.pb, 1.0);
                let mut h = t.hessian.view_mut((d.nx, d.nx), (d.nu, d.nu));
                h.gemm(1.0, &self.bu_t, &t.pb, 1.0);
            }
            let l = &mut self.f.l[k];
            l.copy_from(&t.hessian.view((d.nx, d.nx), (d.nu, d.nu)));
            if !cholesky(l) {
                return Err(OptimizerError::Setup(format!(
                    "the interior point's stage {k} lost positive definiteness"
                )));
            }
            // K~' = S' L^-T, column by column (contiguous), then K~.
            t.k_t.copy_from(&t.hessian.view((0, d.nx), (d.nx, d.nu)));
            right_solve_lower_transposed(l, &mut t.k_t);
            t.k_t.transpose_to(&mut self.f.k[k]);
            if k >= 1 {
                let p = &mut head[k];
                p.copy_from(&t.hessian.view((0, 0), (d.nx, d.nx)));
                p.gemm(-1.0, &t.k_t, &self.f.k[k], 1.0);
                symmetrize(p);
            }
        }
        Ok(())
    }

    /// The Newton step for the complementarity target in `r.s`, by the
    /// factorisation of [`Self::factor`], into `self.step`.
    fn direction(&mut self) {
        let d = self.d;
        let (at, f, r, t) = (&self.at, &mut self.f, &self.r, &mut self.tmp);
        // t = (lambda r_g - r_s) / s, the gradient r_z + G't, delta eliminated.
        for (((tv, l), g), (rs, s)) in
            f.t.iter_mut()
                .zip(at.lambda.iter())
                .zip(r.g.iter())
                .zip(r.s.iter().zip(at.s.iter()))
        {
            *tv = (l * g - rs) / s;
        }
        for k in 0..d.n {
            t.rows.copy_from(&f.t.column(k));
            Self::apply_gt(
                &d,
                &self.outputs,
                &t.rows,
                &mut t.diff,
                &mut t.z,
                &mut t.delta,
            );
            t.z += r.z.column(k);
            t.delta += r.delta.column(k);
            for o in 0..d.ny {
                let c = t.delta[o] / f.curvature[(o, k)];
                t.z.axpy(-c, &f.coupling[k].row(o).transpose(), 1.0);
            }
            f.gz.column_mut(k).copy_from(&t.z);
            f.gd.column_mut(k).copy_from(&t.delta);
        }
        // Backward: the cost-to-go's gradient p_k and L^-1 g~_u.
        for k in (0..d.n).rev() {
            t.u.copy_from(&f.gz.view((d.nx, k), (d.nu, 1)));
            t.x.copy_from(&f.gz.view((0, k), (d.nx, 1)));
            if k + 1 < d.n {
                t.next.copy_from(&f.grad.column(k + 1));
                t.next
                    .gemv(1.0, &f.p[k + 1], &r.dynamics.column(k + 1), 1.0);
                t.u.gemv_tr(1.0, &self.bu, &t.next, 1.0);
                t.x.gemv_tr(1.0, &self.a, &t.next, 1.0);
            }
            f.l[k].solve_lower_triangular_mut(&mut t.u);
            f.ell.column_mut(k).copy_from(&t.u);
            if k >= 1 {
                t.x.gemv_tr(-1.0, &f.k[k], &t.u, 1.0);
                f.grad.column_mut(k).copy_from(&t.x);
            }
        }
        self.forward();
    }

    /// The forward pass of the Newton step from the Riccati factors, then
    /// the slacks' and the inequalities' parts of the step.
    fn forward(&mut self) {
        let d = self.d;
        let (f, r, t, step) = (&self.f, &self.r, &mut self.tmp, &mut self.step);
        step.z.view_mut((0, 0), (d.nx, 1)).fill(0.0);
        for k in 0..d.n {
            // du = -L^-T (K~ dx + ell).
            t.x.copy_from(&step.z.view((0, k), (d.nx, 1)));
            t.u.copy_from(&f.ell.column(k));
            t.u.gemv(1.0, &f.k[k], &t.x, 1.0);
            f.l[k].tr_solve_lower_triangular_mut(&mut t.u);
            t.u.neg_mut();
            step.z.view_mut((d.nx, k), (d.nu, 1)).copy_from(&t.u);
            if k + 1 < d.n {
                t.next.copy_from(&r.dynamics.column(k + 1));
                t.next.gemv(1.0, &self.a, &t.x, 1.0);
                t.next.gemv(1.0, &self.bu, &t.u, 1.0);
                step.z.view_mut((0, k + 1), (d.nx, 1)).copy_from(&t.next);
                let mut pi = step.pi.column_mut(k + 1);
                pi.copy_from(&f.grad.column(k + 1));
                pi.gemv(1.0, &f.p[k + 1], &t.next, 1.0);
            }
            // ddelta_o = -(c_o' dz + gd_o) / h_o.
            t.z.copy_from(&step.z.column(k));
            t.delta.gemv(-1.0, &f.coupling[k], &t.z, 0.0);
            for o in 0..d.ny {
                t.delta[o] = (t.delta[o] - f.gd[(o, k)]) / f.curvature[(o, k)];
            }
            step.delta.column_mut(k).copy_from(&t.delta);
            Self::apply_g(&d, &self.outputs, &t.z, &t.delta, &mut t.y, &mut t.rows);
            for i in 0..d.nr() {
                step.s[(i, k)] = -r.g[(i, k)] - t.rows[i];
                step.lambda[(i, k)] = f.t[(i, k)] + f.w[(i, k)] * t.rows[i];
            }
        }
    }

    /// The largest steps in (0, 1] along `self.step` that keep s and lambda
    /// nonnegative (primal, dual).
    fn step_lengths(&self) -> (f64, f64) {
        let longest = |v: &DMatrix<f64>, dv: &DMatrix<f64>| {
            v.iter()
                .zip(dv.iter())
                .filter(|(_, dv)| **dv < 0.0)
                .fold(1.0_f64, |a, (v, dv)| a.min(-v / dv))
        };
        (
            longest(&self.at.s, &self.step.s),
            longest(&self.at.lambda, &self.step.lambda),
        )
    }

    /// Moves the point by `alpha_p` (primal) and `alpha_d` (dual) along `self.step`.
    fn advance(&mut self, alpha_p: f64, alpha_d: f64) {
        let (at, step) = (&mut self.at, &self.step);
        axpy(&mut at.z, alpha_p, &step.z);
        axpy(&mut at.delta, alpha_p, &step.delta);
        axpy(&mut at.s, alpha_p, &step.s);
        axpy(&mut at.lambda, alpha_d, &step.lambda);
        axpy(&mut at.pi, alpha_d, &step.pi);
    }

    /// Mehrotra's predictor-corrector iterations to the optimum; the
    /// iterations taken.
    fn iterate(&mut self) -> Result<u32, OptimizerError> {
        let rows = (self.d.n * self.d.nr()) as f64;
        for iteration in 0..MAX_ITERATIONS {
            self.residuals();
            let (primal, dual, mu) = self.measure();
            let gap = mu * rows / (1.0 + self.objective().abs());
            if primal <= TOLERANCE && dual <= TOLERANCE && gap <= TOLERANCE {
                return Ok(iteration);
            }
            if !(primal.is_finite() && dual.is_finite() && mu.is_finite()) {
                break;
            }
            self.factor()?;
            // Predictor: the affine step to complementarity 0.
            self.r.s.copy_from(&self.at.s);
            self.r.s.component_mul_assign(&self.at.lambda);
            self.direction();
            let (ap, ad) = self.step_lengths();
            let mut affine = 0.0;
            for i in 0..self.at.s.len() {
                affine += (self.at.s[i] + ap * self.step.s[i])
                    * (self.at.lambda[i] + ad * self.step.lambda[i]);
            }
            let sigma = (affine / rows / mu).powi(3).min(1.0);
            // Corrector: centred, with the affine step's second-order term.
            for i in 0..self.at.s.len() {
                self.r.s[i] += self.step.s[i] * self.step.lambda[i] - sigma * mu;
            }
            self.direction();
            let (ap, ad) = self.step_lengths();
            self.advance((STEP_BACK * ap).min(1.0), (STEP_BACK * ad).min(1.0));
        }
        Err(OptimizerError::NoOptimum(MAX_ITERATIONS))
    }

    /// The plan in the model's units from the optimal point.
    fn unpack(&self, h: &Horizon, iterations: u32) -> Plan {
        let d = self.d;
        let mut u = DMatrix::zeros(self.model.bu.ncols(), d.n);
        for k in 0..d.n {
            for i in 0..d.nu {
                u[(i, k)] = 1000.0 * self.at.z[(d.nx + i, k)].clamp(0.0, self.data.u_max);
            }
        }
        let delta = self.at.delta.map(|v| v.max(0.0));
        let outputs = crate::zones::predicted(&self.model, h, &u);
        Plan {
            u,
            delta,
            outputs,
            objective: self.objective(),
            iterations,
        }
    }
}

impl Optimizer for RiccatiIpm {
    fn checkpoints(&self) -> Vec<f64> {
        self.model.checkpoints.iter().map(|c| c.fraction).collect()
    }

    fn plan(&mut self, h: &Horizon) -> Result<Plan, OptimizerError> {
        self.model.check(h, self.settings.horizon)?;
        self.load(h);
        let warm = std::mem::take(&mut self.solved);
        let iterations = if warm {
            self.shift();
            match self.iterate() {
                Ok(i) => i,
                // A warm start that fails costs its iterations, not the plan.
                Err(_) => {
                    self.start();
                    MAX_ITERATIONS + self.iterate()?
                }
            }
        } else {
            self.start();
            self.iterate()?
        };
        self.solved = true;
        Ok(self.unpack(h, iterations))
    }
}

/// In-place Cholesky factor `L` (lower, upper part zeroed) of a symmetric
/// positive definite matrix; false when it is not.
fn cholesky(a: &mut DMatrix<f64>) -> bool {
    let n = a.nrows();
    for j in 0..n {
        let mut diag = a[(j, j)];
        for p in 0..j {
            diag -= a[(j, p)] * a[(j, p)];
        }
        if diag.is_nan() || diag <= 0.0 || diag.is_infinite() {
            return false;
        }
        let diag = diag.sqrt();
        a[(j, j)] = diag;
        for i in j + 1..n {
            let mut v = a[(i, j)];
            for p in 0..j {
                v -= a[(i, p)] * a[(j, p)];
            }
            a[(i, j)] = v / diag;
        }
        for i in 0..j {
            a[(i, j)] = 0.0;
        }
    }
    true
}

/// `y += a x`, elementwise.
fn axpy(y: &mut DMatrix<f64>, a: f64, x: &DMatrix<f64>) {
    for (y, x) in y.iter_mut().zip(x.iter()) {
        *y += a * x;
    }
}

/// `X = X L^-T` in place for lower-triangular `L`: column i of the answer
/// is (column i of X - sum_{p < i} L_ip column p) / L_ii.
fn right_solve_lower_transposed(l: &DMatrix<f64>, x: &mut DMatrix<f64>) {
    let rows = x.nrows();
    for i in 0..l.nrows() {
        let (done, rest) = x.as_mut_slice().split_at_mut(i * rows);
        let col = &mut rest[..rows];
        for p in 0..i {
            let lip = l[(i, p)];
            for (c, v) in col.iter_mut().zip(&done[p * rows..(p + 1) * rows]) {
                *c -= lip * v;
            }
        }
        let inv = 1.0 / l[(i, i)];
        col.iter_mut().for_each(|c| *c *= inv);
    }
}

/// `P = (P + P') / 2`, against the drift of rounding.
fn symmetrize(p: &mut DMatrix<f64>) {
    let n = p.nrows();
    for j in 0..n {
        for i in j + 1..n {
            let v = 0.5 * (p[(i, j)] + p[(j, i)]);
            p[(i, j)] = v;
            p[(j, i)] = v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// One room, T+ = a T + 0.001 K/W u over one-hour steps, no weather,
    /// comfort [low, high] at the end of every step, from `t0`.
    fn room(a: f64, u_max: f64, t0: f64, low: f64, high: f64, n: usize) -> (RiccatiIpm, Plan) {
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        let model = LpModel::sampled(m(a), m(0.001), m(0.0), m(1.0));
        let settings = LpSettings {
            horizon: n,
            u_max,
            weight: 100.0,
            ..LpSettings::default()
        };
        let mut lp = RiccatiIpm::new(model, settings).unwrap();
        let x0 = DVector::from_element(1, t0);
        let d = DMatrix::zeros(1, n);
        let (lo, hi) = (
            DMatrix::from_element(1, n, low),
            DMatrix::from_element(1, n, high),
        );
        let price = vec![1.0; n];
        let h = Horizon {
            x0: &x0,
            disturbances: &d,
            low: &lo,
            high: &hi,
            price: &price,
        };
        let plan = lp.plan(&h).unwrap();
        (lp, plan)
    }

    // Holding 20 degC from 20 with a = 0.5: each step needs 10 kW exactly
    // (a watt earlier is worth half a watt later, so no preheating).
    #[test]
    fn a_binding_lower_bound_is_held_just_in_time() {
        let (_, p) = room(0.5, 20_000.0, 20.0, 20.0, 30.0, 4);
        for k in 0..4 {
            assert_relative_eq!(p.u[(0, k)], 10_000.0, max_relative = 1e-7);
            assert_relative_eq!(p.outputs[(0, k)], 20.0, max_relative = 1e-8);
            assert!(p.delta[(0, k)] < 1e-8);
        }
        assert_relative_eq!(p.objective, 40.0, max_relative = 1e-8);
    }

    // 40 degC out of reach with at most 9 kW: full heat every step (a kW
    // lifts the next output a kelvin, worth 100 against its price 1), the
    // slack the rest: T = 19, 18.5, 18.25, 18.125.
    #[test]
    fn out_of_reach_bounds_run_on_the_slack() {
        let (_, p) = room(0.5, 9_000.0, 20.0, 40.0, 50.0, 4);
        let temperatures = [19.0, 18.5, 18.25, 18.125];
        for (k, t) in temperatures.iter().enumerate() {
            assert_relative_eq!(p.u[(0, k)], 9_000.0, max_relative = 1e-7);
            assert_relative_eq!(p.delta[(0, k)], 40.0 - t, max_relative = 1e-7);
        }
        let slack: f64 = temperatures.iter().map(|t| 40.0 - t).sum();
        assert_relative_eq!(p.objective, 36.0 + 100.0 * slack, max_relative = 1e-8);
    }

    // Too warm with no cooling: no heat, and the upper slack is the free
    // decay's excess, 30 * 0.9^k - 20.
    #[test]
    fn a_binding_upper_bound_takes_the_slack_above() {
        let (_, p) = room(0.9, 2_000.0, 30.0, 10.0, 20.0, 5);
        for k in 0..5 {
            assert!(p.u[(0, k)] < 1e-4, "{}", p.u[(0, k)]);
            let t = 30.0 * 0.9_f64.powi(k as i32 + 1);
            assert_relative_eq!(p.delta[(0, k)], (t - 20.0).max(0.0), epsilon = 1e-7);
        }
    }

    // No heat allowed: the LP keeps its slacks only (no interior to a box
    // [0, 0]); T = 10, 5 against 20.
    #[test]
    fn no_heat_at_all_leaves_the_slack() {
        let (_, p) = room(0.5, 0.0, 20.0, 20.0, 30.0, 2);
        assert_eq!(p.u, DMatrix::zeros(1, 2));
        assert_relative_eq!(p.delta[(0, 0)], 10.0, max_relative = 1e-8);
        assert_relative_eq!(p.delta[(0, 1)], 15.0, max_relative = 1e-8);
        assert_relative_eq!(p.objective, 2500.0, max_relative = 1e-8);
    }

    // A warm start from a different LP's optimum ends where a cold one does.
    #[test]
    fn a_warm_start_finds_the_cold_optimum() {
        let (mut lp, _) = room(0.5, 20_000.0, 20.0, 20.0, 30.0, 4);
        assert!(lp.solved);
        let x0 = DVector::from_element(1, 15.0);
        let d = DMatrix::zeros(1, 4);
        let (lo, hi) = (
            DMatrix::from_element(1, 4, 21.0),
            DMatrix::from_element(1, 4, 30.0),
        );
        let price = [1.0, 3.0, 1.0, 1.0];
        let h = Horizon {
            x0: &x0,
            disturbances: &d,
            low: &lo,
            high: &hi,
            price: &price,
        };
        let warm = lp.plan(&h).unwrap();
        lp.solved = false;
        let cold = lp.plan(&h).unwrap();
        // By hand: step 1 is dear, and a watt at step 0 saves half a watt
        // there at three times the price, so u0 preheats to its bound (T1 =
        // 27.5); then u1 = (21 - 13.75) / 0.001, u2 = u3 = 10.5 kW.
        for p in [&warm, &cold] {
            assert_relative_eq!(p.objective, 20.0 + 3.0 * 7.25 + 21.0, max_relative = 1e-8);
            for (k, u) in [20_000.0, 7_250.0, 10_500.0, 10_500.0].iter().enumerate() {
                assert_relative_eq!(p.u[(0, k)], u, max_relative = 1e-7);
            }
        }
    }
}
