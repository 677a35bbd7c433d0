//! A dense dual simplex for the small linear programs of one zone: bounded
//! variables and ranged rows,
//!
//! ```text
//! min c'x   s.t.   row_low <= A x <= row_high,   low <= x <= high
//! ```
//!
//! It owns the tableau `B^-1 [A  -I]` and keeps it in place between pivots,
//! so that a solve allocates nothing once the problem is built. The start is
//! the basis of the row activities (logicals), every structural variable at
//! the bound its cost prefers: that basis is dual feasible whenever each
//! variable with a negative cost has a finite upper bound and each with a
//! positive cost a finite lower bound (the MPC's heat is boxed and its slack
//! costs a positive weight), so no first phase is needed. Each iteration
//! takes the most infeasible basic variable out (to the bound it violates)
//! and brings in the nonbasic one of the smallest dual ratio, ties to the
//! largest pivot (Harris' idea, for stability). The constraint matrix is
//! fixed when the problem is built; bounds and costs change between solves.

/// Where a variable stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Status {
    Basic,
    AtLow,
    AtHigh,
    /// Free and nonbasic, at zero.
    Free,
}

/// Why a solve has no answer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimplexError {
    /// A row that cannot reach its bounds.
    #[error("the LP is infeasible (row {0} cannot reach its bounds)")]
    Infeasible(usize),
    /// A cost towards an infinite bound.
    #[error("the start is not dual feasible: variable {0} has a cost towards an infinite bound")]
    Unbounded(usize),
    /// The pivot limit was reached.
    #[error("no optimum after {0} pivots")]
    IterationLimit(usize),
}

/// Primal feasibility tolerance, in the rows' units.
const PRIMAL_TOL: f64 = 1e-9;
/// The smallest pivot element taken.
const PIVOT_TOL: f64 = 1e-9;

/// A dense LP with a fixed matrix, solved from the slack basis.
#[derive(Debug, Clone)]
pub struct DenseLp {
    m: usize,
    n: usize,
    /// `A`, row-major m x n.
    a: Vec<f64>,
    /// Costs of the n structural variables.
    pub cost: Vec<f64>,
    /// Bounds of the structural variables, then of the m rows (logicals).
    pub low: Vec<f64>,
    /// Upper bounds, the same way.
    pub high: Vec<f64>,
    // Work space, kept between solves.
    tableau: Vec<f64>,
    reduced: Vec<f64>,
    value: Vec<f64>,
    status: Vec<Status>,
    basis: Vec<usize>,
}

/// The answer of a solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solved {
    /// The optimal objective.
    pub objective: f64,
    /// The pivots it took.
    pub pivots: usize,
}

impl DenseLp {
    /// `a` row-major, m x n; every variable unbounded and free of cost until set.
    pub fn new(m: usize, n: usize, a: Vec<f64>) -> Self {
        assert_eq!(a.len(), m * n, "the matrix is m x n");
        let total = n + m;
        Self {
            m,
            n,
            a,
            cost: vec![0.0; n],
            low: vec![f64::NEG_INFINITY; total],
            high: vec![f64::INFINITY; total],
            tableau: vec![0.0; m * total],
            reduced: vec![0.0; total],
            value: vec![0.0; total],
            status: vec![Status::Basic; total],
            basis: vec![0; m],
        }
    }

    /// The number of rows, m.
    pub fn rows(&self) -> usize {
        self.m
    }

    /// The number of structural variables, n.
    pub fn columns(&self) -> usize {
        self.n
    }

    /// Sets the bounds of row `i`.
    pub fn set_row_bounds(&mut self, i: usize, low: f64, high: f64) {
        self.low[self.n + i] = low;
        self.high[self.n + i] = high;
    }

    /// The value of structural variable `j` after a solve.
    pub fn x(&self, j: usize) -> f64 {
        self.value[j]
    }

    /// Solves from the slack basis; the values stay readable by [`DenseLp::x`].
    pub fn solve(&mut self) -> Result<Solved, SimplexError> {
        self.start()?;
        let limit = 50 * (self.m + self.n) + 100;
        for pivots in 0..limit {
            let Some((p, to_low)) = self.leaving() else {
                return Ok(Solved {
                    objective: self.objective(),
                    pivots,
                });
            };
            let q = self
                .entering(p, to_low)
                .ok_or(SimplexError::Infeasible(p))?;
            self.pivot(p, q, to_low);
        }
        Err(SimplexError::IterationLimit(limit))
    }

    /// The tableau of the slack basis, `[-A  I]`, each structural variable at
    /// the bound its cost prefers.
    fn start(&mut self) -> Result<(), SimplexError> {
        let (m, n) = (self.m, self.n);
        for i in 0..m {
            let row = &mut self.tableau[i * (n + m)..(i + 1) * (n + m)];
            for (t, a) in row[..n].iter_mut().zip(&self.a[i * n..(i + 1) * n]) {
                *t = -a;
            }
            row[n..].fill(0.0);
            row[n + i] = 1.0;
            self.basis[i] = n + i;
            self.status[n + i] = Status::Basic;
            self.reduced[n + i] = 0.0;
        }
        for j in 0..n {
            let (c, lo, hi) = (self.cost[j], self.low[j], self.high[j]);
            self.reduced[j] = c;
            // A fixed variable, or one whose cost pulls it down (or is
            // indifferent, with a floor): at its lower bound.
            let (status, v) = if lo == hi || c > 0.0 || (c == 0.0 && lo.is_finite()) {
                (Status::AtLow, lo)
            } else if c < 0.0 || hi.is_finite() {
                (Status::AtHigh, hi)
            } else {
                (Status::Free, 0.0)
            };
            if !v.is_finite() {
                return Err(SimplexError::Unbounded(j));
            }
            self.status[j] = status;
            self.value[j] = v;
        }
        for i in 0..m {
            let a = &self.a[i * n..(i + 1) * n];
            self.value[n + i] = a.iter().zip(&self.value[..n]).map(|(a, x)| a * x).sum();
        }
        Ok(())
    }

    /// The basic variable furthest outside its bounds, and whether it leaves to its lower bound.
    fn leaving(&self) -> Option<(usize, bool)> {
        let mut best: Option<(usize, bool)> = None;
        let mut worst = PRIMAL_TOL;
        for (p, &b) in self.basis.iter().enumerate() {
            let v = self.value[b];
            let scale = 1.0 + v.abs().min(1e3) * 1e-3;
            let (below, above) = ((self.low[b] - v) / scale, (v - self.high[b]) / scale);
            if below > worst {
                worst = below;
                best = Some((p, true));
            } else if above > worst {
                worst = above;
                best = Some((p, false));
            }
        }
        best
    }

    /// The entering column for leaving row `p`: the smallest dual ratio over
    /// the columns that move the leaving variable towards its bound; among
    /// ratios within a hair of the smallest, the largest pivot.
    fn entering(&self, p: usize, to_low: bool) -> Option<usize> {
        let total = self.n + self.m;
        let row = &self.tableau[p * total..(p + 1) * total];
        // The leaving variable must rise (to_low) or fall: x_B = -T x_N.
        let sign = if to_low { -1.0 } else { 1.0 };
        let mut min_ratio = f64::INFINITY;
        for (j, &t) in row.iter().enumerate() {
            if let Some(r) = self.ratio(j, sign * t) {
                min_ratio = min_ratio.min(r);
            }
        }
        if !min_ratio.is_finite() {
            return None;
        }
        let bound = min_ratio + 1e-12 + 1e-9 * min_ratio;
        let mut best: Option<(usize, f64)> = None;
        for (j, &t) in row.iter().enumerate() {
            if let Some(r) = self.ratio(j, sign * t) {
                if r <= bound && best.is_none_or(|(_, size)| t.abs() > size) {
                    best = Some((j, t.abs()));
                }
            }
        }
        best.map(|(j, _)| j)
    }

    /// `|d_j / t|` when moving nonbasic `j` in its allowed direction moves
    /// the leaving variable the way it must go (`alpha = -+T_pj` > 0 means
    /// raising `x_j` helps: `x_B = -T x_N`).
    fn ratio(&self, j: usize, alpha: f64) -> Option<f64> {
        if alpha.abs() < PIVOT_TOL {
            return None;
        }
        let may_rise = match self.status[j] {
            Status::Basic => return None,
            Status::AtLow => self.low[j] < self.high[j],
            Status::AtHigh => false,
            Status::Free => true,
        };
        let may_fall = match self.status[j] {
            Status::AtHigh => self.low[j] < self.high[j],
            Status::Free => true,
            _ => false,
        };
        let helps = (alpha > 0.0 && may_rise) || (alpha < 0.0 && may_fall);
        helps.then(|| (self.reduced[j] / alpha).abs())
    }

    /// Basic variable of row `p` out to its bound, `q` in; the tableau,
    /// values and reduced costs updated in place.
    fn pivot(&mut self, p: usize, q: usize, to_low: bool) {
        let total = self.n + self.m;
        let leaving = self.basis[p];
        let bound = if to_low {
            self.low[leaving]
        } else {
            self.high[leaving]
        };
        let tpq = self.tableau[p * total + q];
        // x_B = -T x_N: moving x_q by step moves x_leaving by -T_pq step.
        let step = (self.value[leaving] - bound) / tpq;
        for i in 0..self.m {
            let b = self.basis[i];
            self.value[b] -= self.tableau[i * total + q] * step;
        }
        self.value[leaving] = bound;
        self.value[q] += step;
        // Row p scaled so that column q is the unit vector e_p.
        let inv = 1.0 / tpq;
        let (before, rest) = self.tableau.split_at_mut(p * total);
        let (pivot_row, after) = rest.split_at_mut(total);
        pivot_row.iter_mut().for_each(|v| *v *= inv);
        for row in before
            .chunks_exact_mut(total)
            .chain(after.chunks_exact_mut(total))
        {
            let f = row[q];
            if f != 0.0 {
                row.iter_mut()
                    .zip(pivot_row.iter())
                    .for_each(|(r, v)| *r -= f * v);
                row[q] = 0.0;
            }
        }
        let dq = self.reduced[q];
        if dq != 0.0 {
            self.reduced
                .iter_mut()
                .zip(pivot_row.iter())
                .for_each(|(d, v)| *d -= dq * v);
        }
        self.reduced[q] = 0.0;
        self.status[q] = Status::Basic;
        self.status[leaving] = if to_low {
            Status::AtLow
        } else {
            Status::AtHigh
        };
        self.basis[p] = q;
    }

    fn objective(&self) -> f64 {
        self.cost
            .iter()
            .zip(&self.value[..self.n])
            .map(|(c, x)| c * x)
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// min -x - y s.t. x + 2y <= 4, 3x + y <= 6, 0 <= x, y <= 10: the
    /// vertex x = 1.6, y = 1.2, objective -2.8.
    #[test]
    fn a_textbook_vertex() {
        let mut lp = DenseLp::new(2, 2, vec![1.0, 2.0, 3.0, 1.0]);
        lp.cost = vec![-1.0, -1.0];
        for j in 0..2 {
            lp.low[j] = 0.0;
            lp.high[j] = 10.0;
        }
        lp.set_row_bounds(0, f64::NEG_INFINITY, 4.0);
        lp.set_row_bounds(1, f64::NEG_INFINITY, 6.0);
        let s = lp.solve().unwrap();
        assert_relative_eq!(s.objective, -2.8, epsilon = 1e-12);
        assert_relative_eq!(lp.x(0), 1.6, epsilon = 1e-12);
        assert_relative_eq!(lp.x(1), 1.2, epsilon = 1e-12);
    }

    /// A ranged row and a boxed variable: min x + 2y s.t. 3 <= x + y <= 5,
    /// x <= 2: x = 2, y = 1.
    #[test]
    fn a_ranged_row_and_a_box() {
        let mut lp = DenseLp::new(1, 2, vec![1.0, 1.0]);
        lp.cost = vec![1.0, 2.0];
        lp.low[..2].copy_from_slice(&[0.0, 0.0]);
        lp.high[..2].copy_from_slice(&[2.0, f64::INFINITY]);
        lp.set_row_bounds(0, 3.0, 5.0);
        let s = lp.solve().unwrap();
        assert_relative_eq!(s.objective, 4.0, epsilon = 1e-12);
        assert_relative_eq!(lp.x(1), 1.0, epsilon = 1e-12);
        // Bounds changed, the matrix kept: 6 <= x + y forces y = 4.
        lp.set_row_bounds(0, 6.0, 7.0);
        assert_relative_eq!(lp.solve().unwrap().objective, 10.0, epsilon = 1e-12);
    }

    #[test]
    fn infeasible_rows_are_named() {
        let mut lp = DenseLp::new(1, 1, vec![1.0]);
        lp.cost = vec![1.0];
        lp.low[0] = 0.0;
        lp.high[0] = 1.0;
        lp.set_row_bounds(0, 2.0, 3.0);
        assert_eq!(lp.solve(), Err(SimplexError::Infeasible(0)));
    }
}
