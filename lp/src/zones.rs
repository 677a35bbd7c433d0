//! The LP split where the model lets it: the zones of a block-diagonal
//! aggregate (fsid's default, decoupled) do not see each other, so the
//! paper's LP is one small LP per block of states, solved apart, and the
//! sum of their optima is the whole LP's. Blocks are the connected parts of
//! the graph of states, heat inputs and outputs that the model's nonzeros
//! join (`A` and every checkpoint's `A` and `Bu`, `C`); a coupled aggregate
//! is one block. Each block's LP is written condensed (heat and slack only)
//! and solved by the dense dual simplex of [`crate::simplex`], its matrix
//! built once; a step sets bounds and costs only. A block too large for a
//! dense tableau (a coupled aggregate over a long horizon) is solved by
//! the Riccati-structured interior point of [`crate::riccati`], whose cost
//! grows linearly with the horizon. A block whose simplex fails is solved
//! by that interior point too (built on first need), so that a numerical
//! accident costs time, not the plan.

use nalgebra::{DMatrix, DVector};

use crate::optimizer::{Checkpoint, Horizon, LpModel, LpSettings, Optimizer, OptimizerError, Plan};
use crate::riccati::RiccatiIpm;
use crate::simplex::DenseLp;

/// States, heat inputs and outputs of one independent part of the model.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Block {
    /// The block's states, as indices of the model's.
    pub states: Vec<usize>,
    /// Its heat inputs, as indices of the model's.
    pub inputs: Vec<usize>,
    /// Its outputs, as indices of the model's.
    pub outputs: Vec<usize>,
}

pub use fsid_base::graph::components;

/// The nonzeros of `m` as (row, column) pairs.
pub fn nonzeros(m: &DMatrix<f64>) -> impl Iterator<Item = (usize, usize)> + '_ {
    (0..m.ncols())
        .flat_map(move |j| (0..m.nrows()).filter_map(move |i| (m[(i, j)] != 0.0).then_some((i, j))))
}

/// The independent blocks of an LP model.
pub fn blocks(model: &LpModel) -> Vec<Block> {
    let (nx, nu, ny) = (model.a.nrows(), model.bu.ncols(), model.c.nrows());
    let mut edges: Vec<(usize, usize)> = nonzeros(&model.a).collect();
    edges.extend(nonzeros(&model.bu).map(|(s, q)| (s, nx + q)));
    for p in &model.checkpoints {
        edges.extend(nonzeros(&p.a));
        edges.extend(nonzeros(&p.bu).map(|(s, q)| (s, nx + q)));
    }
    edges.extend(nonzeros(&model.c).map(|(o, s)| (nx + nu + o, s)));
    let label = components(nx + nu + ny, edges);
    let count = label.iter().max().map_or(0, |m| m + 1);
    let mut out = vec![Block::default(); count];
    for (node, &l) in label.iter().enumerate() {
        let b = &mut out[l];
        if node < nx {
            b.states.push(node);
        } else if node < nx + nu {
            b.inputs.push(node - nx);
        } else {
            b.outputs.push(node - nx - nu);
        }
    }
    out
}

/// The part of the model that one block sees.
fn restrict(model: &LpModel, b: &Block) -> LpModel {
    let square = |m: &DMatrix<f64>| m.select_rows(&b.states).select_columns(&b.states);
    let part = |p: &Checkpoint| Checkpoint {
        fraction: p.fraction,
        a: square(&p.a),
        bu: p.bu.select_rows(&b.states).select_columns(&b.inputs),
        bd: p.bd.select_rows(&b.states),
    };
    LpModel {
        a: square(&model.a),
        bu: model.bu.select_rows(&b.states).select_columns(&b.inputs),
        bd: model.bd.select_rows(&b.states),
        c: model.c.select_rows(&b.outputs).select_columns(&b.states),
        checkpoints: model.checkpoints.iter().map(part).collect(),
    }
}

/// Row-major copy of a matrix.
fn rows_of(m: &DMatrix<f64>) -> Vec<f64> {
    m.transpose().as_slice().to_vec()
}

/// `out = m v` for row-major `m` (out.len() x v.len()).
fn mul_add(m: &[f64], v: &[f64], out: &mut [f64]) {
    let n = v.len();
    for (o, row) in out.iter_mut().zip(m.chunks_exact(n.max(1))) {
        *o += row.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
    }
}

/// One block's LP, condensed, with its simplex.
struct BlockLp {
    block: Block,
    model: LpModel,
    n: usize,
    /// Checkpoints per step.
    m: usize,
    /// Row-major `A`, `Bd`, and per checkpoint `C A_j`, `C Bd_j`.
    a: Vec<f64>,
    bd: Vec<f64>,
    c_a: Vec<Vec<f64>>,
    c_bd: Vec<Vec<f64>>,
    /// The simplex; none for a block too large for a dense tableau.
    lp: Option<DenseLp>,
    /// The interior point on this block: from the start for a large block,
    /// when the simplex first fails on a small one.
    fallback: Option<RiccatiIpm>,
    settings: LpSettings,
    // Work space of the free response.
    x: Vec<f64>,
    next: Vec<f64>,
    offset: Vec<f64>,
}

impl BlockLp {
    fn new(
        block: Block,
        model: LpModel,
        settings: &LpSettings,
        largest: usize,
    ) -> Result<Self, OptimizerError> {
        let (n, m) = (settings.horizon, model.checkpoints.len());
        let c = &model.c;
        let c_a: Vec<DMatrix<f64>> = model.checkpoints.iter().map(|p| c * &p.a).collect();
        let c_bu: Vec<DMatrix<f64>> = model
            .checkpoints
            .iter()
            .map(|p| c * &p.bu * 1000.0)
            .collect();
        let mut powers = vec![&model.bu * 1000.0];
        for p in 1..n {
            powers.push(&model.a * &powers[p - 1]);
        }
        // markov[j][p]: heat at step i seen at checkpoint j of step i + p + 1.
        let markov: Vec<Vec<DMatrix<f64>>> = c_a
            .iter()
            .map(|ca| powers.iter().map(|pb| ca * pb).collect())
            .collect();
        let nx = block.states.len();
        let large = tableau_size(&block, n, m) > largest;
        let lp = (!large).then(|| condensed(&block, &model, n, &c_bu, &markov));
        let fallback = large
            .then(|| RiccatiIpm::new(model.clone(), settings.clone()))
            .transpose()?;
        Ok(Self {
            a: rows_of(&model.a),
            bd: rows_of(&model.bd),
            c_a: c_a.iter().map(rows_of).collect(),
            c_bd: model
                .checkpoints
                .iter()
                .map(|p| rows_of(&(c * &p.bd)))
                .collect(),
            block,
            model,
            n,
            m,
            lp,
            fallback,
            settings: settings.clone(),
            x: vec![0.0; nx],
            next: vec![0.0; nx],
            offset: Vec::new(),
        })
    }

    fn ny(&self) -> usize {
        self.block.outputs.len()
    }

    fn nu(&self) -> usize {
        self.block.inputs.len()
    }

    /// What of each checkpoint's output the heat does not move: the free
    /// response to the state and the forecast, `(k m + j) ny + o`.
    fn free_response(&mut self, h: &Horizon) {
        let (ny, nd) = (self.ny(), h.disturbances.nrows());
        self.offset.clear();
        self.offset.resize(self.n * self.m * ny, 0.0);
        for (x, &s) in self.x.iter_mut().zip(&self.block.states) {
            *x = h.x0[s];
        }
        for k in 0..self.n {
            let d = h.disturbances.column(k);
            let d = d.as_slice();
            for j in 0..self.m {
                let out = &mut self.offset[(k * self.m + j) * ny..(k * self.m + j + 1) * ny];
                mul_add(&self.c_a[j], &self.x, out);
                if nd > 0 {
                    mul_add(&self.c_bd[j], d, out);
                }
            }
            self.next.fill(0.0);
            mul_add(&self.a, &self.x, &mut self.next);
            if nd > 0 {
                mul_add(&self.bd, d, &mut self.next);
            }
            std::mem::swap(&mut self.x, &mut self.next);
        }
    }

    /// The bounds and costs of this step.
    fn load(&mut self, h: &Horizon) {
        if self.lp.is_none() {
            return;
        }
        self.free_response(h);
        let (n, m) = (self.n, self.m);
        let (ny, nu) = (self.block.outputs.len(), self.block.inputs.len());
        let Some(lp) = self.lp.as_mut() else { return };

        let hours = self.settings.step / 3600.0;
        let rows = n * m * ny;
        for k in 0..n {
            for j in 0..m {
                for (o, &out) in self.block.outputs.iter().enumerate() {
                    let r = (k * m + j) * ny + o;
                    let (f, col) = (self.offset[r], k * m + j);
                    let (low, high) = (h.low[(out, col)] - f, h.high[(out, col)] - f);
                    if m == 1 {
                        lp.set_row_bounds(r, low, high);
                    } else {
                        lp.set_row_bounds(r, low, f64::INFINITY);
                        lp.set_row_bounds(rows + r, f64::NEG_INFINITY, high);
                    }
                }
            }
            for i in 0..nu {
                lp.cost[k * nu + i] = h.price[k] * hours;
            }
        }
        let weight = self.settings.weight * hours;
        lp.cost[n * nu..].fill(weight);
        let u_max = self.settings.u_max / 1000.0;
        lp.low[..n * nu].fill(0.0);
        lp.high[..n * nu].fill(u_max);
        let vars = lp.columns();
        lp.low[n * nu..vars].fill(0.0);
        lp.high[n * nu..vars].fill(f64::INFINITY);
    }

    /// Heat (W, into `u`) and slack (K, into `delta`) of the block's plan; its objective and pivots.
    fn solve(
        &mut self,
        h: &Horizon,
        u: &mut DMatrix<f64>,
        delta: &mut DMatrix<f64>,
    ) -> Result<(f64, u32), OptimizerError> {
        self.load(h);
        let (n, ny, nu) = (self.n, self.ny(), self.nu());
        let Some(lp) = self.lp.as_mut() else {
            return self.interior(h, u, delta);
        };
        match lp.solve() {
            Ok(s) => {
                for k in 0..n {
                    for (i, &q) in self.block.inputs.iter().enumerate() {
                        u[(q, k)] = 1000.0 * lp.x(k * nu + i).max(0.0);
                    }
                    for (o, &out) in self.block.outputs.iter().enumerate() {
                        let mut d = lp.x(n * nu + k * ny + o);
                        if self.m == 1 {
                            d += lp.x(n * nu + n * ny + k * ny + o);
                        }
                        delta[(out, k)] = d.max(0.0);
                    }
                }
                Ok((s.objective, s.pivots as u32))
            }
            Err(e) => {
                tracing::debug!(error = %e, "simplex: the interior point solves the block");
                self.interior(h, u, delta)
            }
        }
    }

    fn interior(
        &mut self,
        h: &Horizon,
        u: &mut DMatrix<f64>,
        delta: &mut DMatrix<f64>,
    ) -> Result<(f64, u32), OptimizerError> {
        if self.fallback.is_none() {
            self.fallback = Some(RiccatiIpm::new(self.model.clone(), self.settings.clone())?);
        }
        let b = &self.block;
        let x0 = DVector::from_iterator(b.states.len(), b.states.iter().map(|&s| h.x0[s]));
        let low = h.low.select_rows(&b.outputs);
        let high = h.high.select_rows(&b.outputs);
        let part = Horizon {
            x0: &x0,
            disturbances: h.disturbances,
            low: &low,
            high: &high,
            price: h.price,
        };
        let plan = self.fallback.as_mut().expect("built above").plan(&part)?;
        for (i, &q) in b.inputs.iter().enumerate() {
            u.row_mut(q).copy_from(&plan.u.row(i));
        }
        for (o, &out) in b.outputs.iter().enumerate() {
            delta.row_mut(out).copy_from(&plan.delta.row(o));
        }
        Ok((plan.objective, plan.iterations))
    }
}

/// Above this many tableau entries a block is solved by the Riccati
/// interior point: the dense tableau's pivots cost rows x columns each and
/// their number grows with the rows, so the simplex's step grows as N^3,
/// the interior point's linearly. Measured (BENCHMARKS.md, CPU per step of
/// the bench's loop): a decoupled zone's block at N = 48 (9 216 entries),
/// simplex 0.96 ms against 3.2 ms for the nine; at N = 96 (36 864), 7.0
/// against 5.3 ms; the coupled house's one block at N = 24 (186 624), 7.2
/// against 4.9 ms. The limit lies between the first two.
pub const LARGEST_TABLEAU: usize = 20_000;

/// Entries of the dense tableau of a block's condensed LP.
fn tableau_size(block: &Block, n: usize, m: usize) -> usize {
    let (nu, ny) = (block.inputs.len(), block.outputs.len());
    let (rows, vars) = if m == 1 {
        (n * ny, n * nu + 2 * n * ny)
    } else {
        (2 * n * m * ny, n * nu + n * ny)
    };
    rows * (rows + vars)
}

/// The block's LP condensed: heat `u(k, i)` in kW, then the slacks. With
/// one checkpoint per step each output and step is one ranged row
/// `low - f <= G u + dl - dh <= high - f` (a slack below and one above: the
/// band is never crossed both ways at once, so their sum is the paper's
/// slack); with several, a lower and an upper row per checkpoint share the
/// step's one slack, as in [`LinearMpc`].
fn condensed(
    block: &Block,
    model: &LpModel,
    n: usize,
    c_bu: &[DMatrix<f64>],
    markov: &[Vec<DMatrix<f64>>],
) -> DenseLp {
    let (nu, ny, m) = (
        block.inputs.len(),
        block.outputs.len(),
        model.checkpoints.len(),
    );
    let slacks = if m == 1 { 2 } else { 1 };
    let vars = n * nu + slacks * n * ny;
    let rows = n * m * ny * if m == 1 { 1 } else { 2 };
    let mut a = vec![0.0; rows * vars];
    let half = n * m * ny;
    for k in 0..n {
        for j in 0..m {
            for o in 0..ny {
                let r = (k * m + j) * ny + o;
                let mut put = |col: usize, v: f64| {
                    a[r * vars + col] = v;
                    if m > 1 {
                        a[(half + r) * vars + col] = v;
                    }
                };
                for i in 0..k {
                    for q in 0..nu {
                        put(i * nu + q, markov[j][k - 1 - i][(o, q)]);
                    }
                }
                for q in 0..nu {
                    put(k * nu + q, c_bu[j][(o, q)]);
                }
                let delta = n * nu + k * ny + o;
                if m == 1 {
                    a[r * vars + delta] = 1.0;
                    a[r * vars + delta + n * ny] = -1.0;
                } else {
                    a[r * vars + delta] = 1.0;
                    a[(half + r) * vars + delta] = -1.0;
                }
            }
        }
    }
    DenseLp::new(rows, vars, a)
}

/// The paper's LP as independent block LPs, each by the dual simplex.
pub struct ZoneSimplex {
    model: LpModel,
    settings: LpSettings,
    blocks: Vec<BlockLp>,
}

impl ZoneSimplex {
    /// The blocks' LPs of `model` under `settings`.
    pub fn new(model: LpModel, settings: LpSettings) -> Result<Self, OptimizerError> {
        Self::with_largest_tableau(model, settings, LARGEST_TABLEAU)
    }

    /// With blocks of more than `largest` tableau entries left to Clarabel.
    pub fn with_largest_tableau(
        model: LpModel,
        settings: LpSettings,
        largest: usize,
    ) -> Result<Self, OptimizerError> {
        settings
            .validate()
            .map_err(|e| OptimizerError::Setup(e.to_string()))?;
        if model.checkpoints.is_empty() {
            return Err(OptimizerError::Setup(
                "no comfort checkpoint in a step".into(),
            ));
        }
        let blocks = blocks(&model)
            .into_iter()
            .map(|b| {
                let part = restrict(&model, &b);
                BlockLp::new(b, part, &settings, largest)
            })
            .collect::<Result<_, _>>()?;
        Ok(Self {
            model,
            settings,
            blocks,
        })
    }

    /// How many independent LPs a step solves.
    pub fn n_blocks(&self) -> usize {
        self.blocks.len()
    }

    fn check(&self, h: &Horizon) -> Result<(), OptimizerError> {
        self.model.check(h, self.settings.horizon)
    }
}

impl Optimizer for ZoneSimplex {
    fn checkpoints(&self) -> Vec<f64> {
        self.model.checkpoints.iter().map(|c| c.fraction).collect()
    }

    fn plan(&mut self, h: &Horizon) -> Result<Plan, OptimizerError> {
        self.check(h)?;
        let n = self.settings.horizon;
        let (nu, ny) = (self.model.bu.ncols(), self.model.c.nrows());
        let mut u = DMatrix::zeros(nu, n);
        let mut delta = DMatrix::zeros(ny, n);
        let (mut objective, mut iterations) = (0.0, 0);
        for b in &mut self.blocks {
            let (o, i) = b.solve(h, &mut u, &mut delta)?;
            objective += o;
            iterations += i;
        }
        let outputs = predicted(&self.model, h, &u);
        Ok(Plan {
            u,
            delta,
            outputs,
            objective,
            iterations,
        })
    }
}

/// The outputs `y_1 .. y_N` under the planned heat (W).
pub fn predicted(model: &LpModel, h: &Horizon, u: &DMatrix<f64>) -> DMatrix<f64> {
    let n = u.ncols();
    let mut outputs = DMatrix::zeros(model.c.nrows(), n);
    let mut x = h.x0.clone();
    for k in 0..n {
        x = &model.a * &x + &model.bu * u.column(k) + &model.bd * h.disturbances.column(k);
        outputs.set_column(k, &(&model.c * &x));
    }
    outputs
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two rooms, the second of two states, and a heater in each: two
    /// blocks; a coupling term between the rooms makes one.
    #[test]
    fn a_block_diagonal_model_splits_by_zone() {
        let a = DMatrix::from_row_slice(3, 3, &[0.9, 0.0, 0.0, 0.0, 0.8, 0.1, 0.0, 0.1, 0.9]);
        let bu = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
        let bd = DMatrix::from_element(3, 2, 0.1);
        let c = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
        let model = LpModel::sampled(a.clone(), bu.clone(), bd.clone(), c.clone());
        let b = blocks(&model);
        assert_eq!(b.len(), 2);
        assert_eq!(b[1].states, [1, 2]);
        assert_eq!(
            (b[1].inputs.clone(), b[1].outputs.clone()),
            (vec![1], vec![1])
        );
        let mut coupled = a;
        coupled[(0, 2)] = 0.01;
        assert_eq!(blocks(&LpModel::sampled(coupled, bu, bd, c)).len(), 1);
    }

    /// A block past the limit goes to the interior point: the same plan.
    #[test]
    fn a_large_block_is_left_to_the_interior_point() {
        let a = DMatrix::from_row_slice(2, 2, &[0.8, 0.1, 0.1, 0.8]);
        let bu = DMatrix::from_row_slice(2, 2, &[0.002, 0.0, 0.0, 0.002]);
        let bd = DMatrix::from_row_slice(2, 2, &[0.1, 0.0, 0.1, 0.0]);
        let c = DMatrix::<f64>::identity(2, 2);
        let model = LpModel::sampled(a, bu, bd, c);
        let settings = LpSettings {
            horizon: 6,
            ..LpSettings::default()
        };
        let x0 = DVector::from_element(2, 19.0);
        let d = DMatrix::from_element(2, 6, 2.0);
        let (low, high) = (
            DMatrix::from_element(2, 6, 21.0),
            DMatrix::from_element(2, 6, 24.0),
        );
        let price = [1.0, 2.0, 1.0, 3.0, 1.0, 1.0];
        let h = Horizon {
            x0: &x0,
            disturbances: &d,
            low: &low,
            high: &high,
            price: &price,
        };
        let mut dense = ZoneSimplex::new(model.clone(), settings.clone()).unwrap();
        let mut handed = ZoneSimplex::with_largest_tableau(model, settings, 10).unwrap();
        assert!(handed.blocks[0].lp.is_none() && dense.blocks[0].lp.is_some());
        let (p, q) = (dense.plan(&h).unwrap(), handed.plan(&h).unwrap());
        assert!(
            (p.objective - q.objective).abs() < 1e-6 * p.objective,
            "{} {}",
            p.objective,
            q.objective
        );
        assert!((p.u[(0, 0)] - q.u[(0, 0)]).abs() < 0.5);
    }
}
