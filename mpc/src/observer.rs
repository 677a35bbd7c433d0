//! The observer: the time-varying Kalman filter of `identify` run on the
//! controller model, one predict and one update per reading (split by the
//! model's blocks, see [`KalmanObserver`]). It keeps
//! what the paper draws: the gain K and covariance P of every step (K
//! settles in about two days, figure 6) and the +-1 sigma band of each
//! state (figure 7).

use identify::kalman::{KalmanError, KalmanFilter};
use nalgebra::{DMatrix, DVector};

use crate::zones::{components, nonzeros};

/// The estimate after one measurement.
#[derive(Debug, Clone)]
pub struct StateEstimate {
    /// The updated state.
    pub x: DVector<f64>,
    /// Its covariance P, K^2.
    pub covariance: DMatrix<f64>,
    /// The outputs predicted one step before the measurement came.
    pub predicted: DVector<f64>,
    /// The outputs after the update.
    pub updated: DVector<f64>,
    /// The Kalman gain of this step (states x outputs).
    pub gain: DMatrix<f64>,
}

impl StateEstimate {
    /// The standard deviation of each state, sqrt(diag P), K.
    pub fn sigma(&self, state: usize) -> f64 {
        self.covariance[(state, state)].max(0.0).sqrt()
    }
}

/// An observer turns measurements into a state estimate.
pub trait Observer {
    /// The estimate after measuring `y`, given the model inputs applied over
    /// the previous interval (`None` at the first step).
    fn observe(
        &mut self,
        y: &DVector<f64>,
        previous_inputs: Option<&DVector<f64>>,
    ) -> StateEstimate;
    /// The same, for a reading between decisions: no estimate is asked for.
    fn assimilate(&mut self, y: &DVector<f64>, previous_inputs: Option<&DVector<f64>>) {
        self.observe(y, previous_inputs);
    }
}

/// A Kalman filter with the covariances of identification (or configured
/// ones), split into the independent blocks of its model: the states that
/// `A`, `Q`, the initial `P`, `C` and `R` join. A decoupled aggregate's
/// zones are filtered apart (the same numbers as one filter, for its
/// off-block covariances stay zero), in place, without allocating: the
/// observer assimilates a reading every minute, sixty per hourly step.
pub struct KalmanObserver {
    blocks: Vec<FilterBlock>,
    n_states: usize,
    n_outputs: usize,
}

impl KalmanObserver {
    /// The observer over `filter`, the zone model's Kalman filter.
    pub fn new(filter: KalmanFilter) -> Self {
        let m = &filter.model;
        let (nx, ny) = (m.a.nrows(), m.c.nrows());
        let mut edges: Vec<(usize, usize)> = nonzeros(&m.a).collect();
        edges.extend(nonzeros(&filter.q));
        edges.extend(nonzeros(&filter.p));
        edges.extend(nonzeros(&m.c).map(|(o, s)| (nx + o, s)));
        edges.extend(nonzeros(&filter.r).map(|(o, p)| (nx + o, nx + p)));
        let label = components(nx + ny, edges);
        let count = label.iter().max().map_or(0, |l| l + 1);
        let blocks = (0..count)
            .map(|b| {
                let states: Vec<usize> = (0..nx).filter(|&s| label[s] == b).collect();
                let outputs: Vec<usize> = (0..ny).filter(|&o| label[nx + o] == b).collect();
                FilterBlock::new(&filter, states, outputs)
            })
            .collect();
        Self {
            blocks,
            n_states: nx,
            n_outputs: ny,
        }
    }

    /// How many independent filters run.
    pub fn n_blocks(&self) -> usize {
        self.blocks.len()
    }

    fn step(&mut self, y: &DVector<f64>, previous: Option<&DVector<f64>>) {
        for b in &mut self.blocks {
            if let Some(u) = previous {
                b.predict(u.as_slice());
            }
            if let Err(e) = b.update(y.as_slice()) {
                tracing::warn!("observer: measurement left out: {e}");
            }
        }
    }

    fn estimate(&self) -> StateEstimate {
        let (nx, ny) = (self.n_states, self.n_outputs);
        let mut e = StateEstimate {
            x: DVector::zeros(nx),
            covariance: DMatrix::zeros(nx, nx),
            predicted: DVector::zeros(ny),
            updated: DVector::zeros(ny),
            gain: DMatrix::zeros(nx, ny),
        };
        for b in &self.blocks {
            b.write(&mut e);
        }
        e
    }
}

impl Observer for KalmanObserver {
    fn observe(&mut self, y: &DVector<f64>, previous: Option<&DVector<f64>>) -> StateEstimate {
        self.step(y, previous);
        self.estimate()
    }

    fn assimilate(&mut self, y: &DVector<f64>, previous: Option<&DVector<f64>>) {
        self.step(y, previous);
    }
}

/// One block's filter, row-major matrices and its work space.
struct FilterBlock {
    states: Vec<usize>,
    outputs: Vec<usize>,
    /// `A` (n x n), `B` (n x all inputs), `C` (p x n), `Q`, `R`.
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    q: Vec<f64>,
    r: Vec<f64>,
    x: Vec<f64>,
    p: Vec<f64>,
    /// The outputs before and after the last update, and its gain (n x p).
    predicted: Vec<f64>,
    gain: Vec<f64>,
    // Work space.
    work: Vec<f64>,
    pct: Vec<f64>,
    s: Vec<f64>,
    e: Vec<f64>,
    g: Vec<f64>,
    xw: Vec<f64>,
    rows: Vec<usize>,
    /// The posterior `P` of the last update that read every output.
    last_full: Option<Vec<f64>>,
    /// Once `P` has converged: the filter's fixed prior and posterior `P`
    /// and gain, so that a step costs `n x (n + inputs)` flops, not `n^3`.
    steady: Option<Steady>,
}

/// The steady state of a block's Riccati recursion (see [`STEADY`]).
struct Steady {
    prior: Vec<f64>,
    posterior: Vec<f64>,
    gain: Vec<f64>,
}

/// `P` has converged when two updates that read every output leave it
/// within this share of its largest entry: the time-invariant filter's
/// covariance and gain then stay where they are (to rounding) while every
/// reading comes, and are taken as fixed. A missing reading leaves the
/// steady state, and the recursion runs again.
const STEADY: f64 = 1e-14;

/// The rows and columns `r`, `c` of `m`, row-major.
fn pick(m: &DMatrix<f64>, r: &[usize], c: &[usize]) -> Vec<f64> {
    r.iter()
        .flat_map(|&i| c.iter().map(move |&j| m[(i, j)]))
        .collect()
}

impl FilterBlock {
    fn new(f: &KalmanFilter, states: Vec<usize>, outputs: Vec<usize>) -> Self {
        let (n, p) = (states.len(), outputs.len());
        let inputs: Vec<usize> = (0..f.model.b.ncols()).collect();
        Self {
            a: pick(&f.model.a, &states, &states),
            b: pick(&f.model.b, &states, &inputs),
            c: pick(&f.model.c, &outputs, &states),
            q: pick(&f.q, &states, &states),
            r: pick(&f.r, &outputs, &outputs),
            x: states.iter().map(|&s| f.x[s]).collect(),
            p: pick(&f.p, &states, &states),
            predicted: vec![0.0; p],
            gain: vec![0.0; n * p],
            work: vec![0.0; n * n],
            pct: vec![0.0; n * p],
            s: vec![0.0; p * p],
            e: vec![0.0; p],
            g: vec![0.0; p],
            xw: vec![0.0; n],
            rows: Vec::with_capacity(p),
            last_full: None,
            steady: None,
            states,
            outputs,
        }
    }

    /// `x = A x + B u`, `P = A P A' + Q` (symmetrized).
    fn predict(&mut self, u: &[f64]) {
        let n = self.states.len();
        let (a, nu) = (&self.a, u.len());
        for i in 0..n {
            let ax: f64 = (0..n).map(|j| a[i * n + j] * self.x[j]).sum();
            self.xw[i] = ax + (0..nu).map(|j| self.b[i * nu + j] * u[j]).sum::<f64>();
        }
        std::mem::swap(&mut self.x, &mut self.xw);
        if let Some(steady) = &self.steady {
            self.p.copy_from_slice(&steady.prior);
            return;
        }
        // work = A P, then P = work A' + Q.
        for i in 0..n {
            for j in 0..n {
                self.work[i * n + j] = (0..n).map(|k| a[i * n + k] * self.p[k * n + j]).sum();
            }
        }
        for i in 0..n {
            for j in 0..=i {
                let v: f64 = (0..n)
                    .map(|k| self.work[i * n + k] * a[j * n + k])
                    .sum::<f64>()
                    + 0.5 * (self.q[i * n + j] + self.q[j * n + i]);
                self.p[i * n + j] = v;
                self.p[j * n + i] = v;
            }
        }
    }

    /// `C x` into `out`.
    fn output(&self, out: &mut [f64]) {
        let n = self.states.len();
        for (o, v) in out.iter_mut().enumerate() {
            *v = (0..n).map(|j| self.c[o * n + j] * self.x[j]).sum();
        }
    }

    /// The update with the block's readings of `y` (all outputs; NaN:
    /// missing); the gain of the outputs not read is zero.
    fn update(&mut self, y: &[f64]) -> Result<(), KalmanError> {
        let (n, p) = (self.states.len(), self.outputs.len());
        let mut predicted = std::mem::take(&mut self.predicted);
        self.output(&mut predicted);
        self.predicted = predicted;
        self.gain.fill(0.0);
        self.rows.clear();
        self.rows
            .extend((0..p).filter(|&o| y[self.outputs[o]].is_finite()));
        let k = self.rows.len();
        if k < p {
            // P is the prior now, steady or not: the recursion goes on from it.
            self.steady = None;
            self.last_full = None;
        }
        if k == 0 {
            return Ok(());
        }
        if self.steady.is_some() {
            return self.steady_update(y);
        }
        let prior = (k == p).then(|| self.p.clone());
        // pct = P C' (n x k), s = C P C' + R (k x k), e = y - C x.
        for i in 0..n {
            for (a, &o) in self.rows.iter().enumerate() {
                self.pct[i * k + a] = (0..n).map(|j| self.p[i * n + j] * self.c[o * n + j]).sum();
            }
        }
        for (a, &o) in self.rows.iter().enumerate() {
            for (b, &q) in self.rows.iter().enumerate() {
                self.s[a * k + b] = (0..n)
                    .map(|j| self.c[o * n + j] * self.pct[j * k + b])
                    .sum::<f64>()
                    + self.r[o * p + q];
            }
            self.e[a] = y[self.outputs[o]] - self.predicted[o];
        }
        if let Err(e) = cholesky(&mut self.s[..k * k], k) {
            self.gain.fill(0.0);
            return Err(e);
        }
        // gain' = S^-1 (P C')': solve column by column of pct'.
        for i in 0..n {
            let g = &mut self.g[..k];
            g.copy_from_slice(&self.pct[i * k..(i + 1) * k]);
            solve_cholesky(&self.s[..k * k], k, g);
            for (a, &o) in self.rows.iter().enumerate() {
                self.gain[i * p + o] = g[a];
            }
        }
        for i in 0..n {
            self.xw[i] = self.x[i]
                + self
                    .rows
                    .iter()
                    .enumerate()
                    .map(|(a, &o)| self.gain[i * p + o] * self.e[a])
                    .sum::<f64>();
        }
        if self.xw.iter().any(|v| !v.is_finite()) {
            self.gain.fill(0.0);
            return Err(KalmanError::NonFinite);
        }
        std::mem::swap(&mut self.x, &mut self.xw);
        // P -= K (P C')' (= K S K'), symmetrized.
        for i in 0..n {
            for j in 0..=i {
                let kp = |i: usize, j: usize| -> f64 {
                    self.rows
                        .iter()
                        .enumerate()
                        .map(|(a, &o)| self.gain[i * p + o] * self.pct[j * k + a])
                        .sum()
                };
                let v = self.p[i * n + j] - 0.5 * (kp(i, j) + kp(j, i));
                self.p[i * n + j] = v;
                self.p[j * n + i] = v;
            }
        }
        if let Some(prior) = prior {
            self.settle(prior);
        }
        Ok(())
    }

    /// After an update that read every output: steady if `P` did not move
    /// since the last such update.
    fn settle(&mut self, prior: Vec<f64>) {
        let largest = self.p.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let still = self.last_full.as_ref().is_some_and(|last| {
            last.iter()
                .zip(&self.p)
                .all(|(a, b)| (a - b).abs() <= STEADY * largest)
        });
        if still {
            self.steady = Some(Steady {
                prior,
                posterior: self.p.clone(),
                gain: self.gain.clone(),
            });
        }
        self.last_full = Some(self.p.clone());
    }

    /// The update in the steady state, every output read: the fixed gain.
    fn steady_update(&mut self, y: &[f64]) -> Result<(), KalmanError> {
        let (n, p) = (self.states.len(), self.outputs.len());
        let steady = self.steady.as_ref().expect("steady");
        for i in 0..n {
            self.xw[i] = self.x[i]
                + (0..p)
                    .map(|o| steady.gain[i * p + o] * (y[self.outputs[o]] - self.predicted[o]))
                    .sum::<f64>();
        }
        if self.xw.iter().any(|v| !v.is_finite()) {
            self.gain.fill(0.0);
            return Err(KalmanError::NonFinite);
        }
        std::mem::swap(&mut self.x, &mut self.xw);
        self.p.copy_from_slice(&steady.posterior);
        self.gain.copy_from_slice(&steady.gain);
        Ok(())
    }

    /// The block's part of the full estimate.
    fn write(&self, e: &mut StateEstimate) {
        let (n, p) = (self.states.len(), self.outputs.len());
        let mut updated = vec![0.0; p];
        self.output(&mut updated);
        for (i, &s) in self.states.iter().enumerate() {
            e.x[s] = self.x[i];
            for (j, &t) in self.states.iter().enumerate() {
                e.covariance[(s, t)] = self.p[i * n + j];
            }
            for (o, &out) in self.outputs.iter().enumerate() {
                e.gain[(s, out)] = self.gain[i * p + o];
            }
        }
        for (o, &out) in self.outputs.iter().enumerate() {
            e.predicted[out] = self.predicted[o];
            e.updated[out] = updated[o];
        }
    }
}

/// The lower Cholesky factor of `s` (k x k, row-major) in place.
fn cholesky(s: &mut [f64], k: usize) -> Result<(), KalmanError> {
    if s.iter().any(|v| !v.is_finite()) {
        return Err(KalmanError::NotPositiveDefinite);
    }
    for j in 0..k {
        let d = s[j * k + j] - (0..j).map(|l| s[j * k + l] * s[j * k + l]).sum::<f64>();
        if d <= 0.0 {
            return Err(KalmanError::NotPositiveDefinite);
        }
        let d = d.sqrt();
        s[j * k + j] = d;
        for i in j + 1..k {
            let v = s[i * k + j] - (0..j).map(|l| s[i * k + l] * s[j * k + l]).sum::<f64>();
            s[i * k + j] = v / d;
        }
    }
    Ok(())
}

/// `v = (L L')^-1 v` for the factor of [`cholesky`].
fn solve_cholesky(l: &[f64], k: usize, v: &mut [f64]) {
    for i in 0..k {
        v[i] = (v[i] - (0..i).map(|j| l[i * k + j] * v[j]).sum::<f64>()) / l[i * k + i];
    }
    for i in (0..k).rev() {
        v[i] = (v[i] - (i + 1..k).map(|j| l[j * k + i] * v[j]).sum::<f64>()) / l[i * k + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use identify::statespace::DiscreteStateSpace;

    /// x+ = a x + w, y = x + v: the steady gain solves the scalar Riccati
    /// equation P = a^2 P R / (P + R) + q, a quadratic in the predicted P.
    #[test]
    fn the_gain_settles_at_the_riccati_solution() {
        let (a, q, r) = (0.9_f64, 0.05, 0.09);
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        let model = DiscreteStateSpace {
            a: m(a),
            b: m(0.0),
            c: m(1.0),
            d: m(0.0),
            ts: 3600.0,
            states: vec!["x".into()],
            inputs: vec!["u".into()],
            outputs: vec!["y".into()],
        };
        let filter = KalmanFilter::new(model, m(q), m(r), DVector::from_element(1, 20.0), m(4.0));
        let mut obs = KalmanObserver::new(filter);
        let u = DVector::zeros(1);
        let y = DVector::from_element(1, 21.0);
        let mut gain = obs.observe(&y, None).gain[(0, 0)];
        for _ in 0..200 {
            gain = obs.observe(&y, Some(&u)).gain[(0, 0)];
        }
        // P^2 + (R - a^2 R - q) P - q R = 0, positive root.
        let bq = r - a * a * r - q;
        let p = (-bq + (bq * bq + 4.0 * q * r).sqrt()) / 2.0;
        assert_relative_eq!(gain, p / (p + r), max_relative = 1e-10);
    }

    /// Two blocks, the second with two outputs whose noise is correlated
    /// (a joint update of two readings), one reading missing at times:
    /// the split filter against `identify`'s on the whole model.
    #[test]
    fn the_split_filter_is_the_whole_filter() {
        let a = DMatrix::from_row_slice(3, 3, &[0.9, 0.0, 0.0, 0.0, 0.8, 0.15, 0.0, 0.1, 0.85]);
        let b = DMatrix::from_row_slice(3, 2, &[0.01, 0.1, 0.0, 0.05, 0.02, 0.0]);
        let c = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.5, 0.5]);
        let model = DiscreteStateSpace {
            a,
            b,
            c,
            d: DMatrix::zeros(3, 2),
            ts: 60.0,
            states: vec!["x0".into(), "x1".into(), "x2".into()],
            inputs: vec!["u".into(), "v".into()],
            outputs: vec!["y0".into(), "y1".into(), "y2".into()],
        };
        let q = DMatrix::from_diagonal(&DVector::from_vec(vec![0.01, 0.02, 0.005]));
        let r = DMatrix::from_row_slice(3, 3, &[0.09, 0.0, 0.0, 0.0, 0.09, 0.03, 0.0, 0.03, 0.05]);
        let p0 = DMatrix::from_diagonal(&DVector::from_vec(vec![4.0, 2.0, 1.0]));
        let x0 = DVector::from_vec(vec![20.0, 19.0, 18.0]);
        let whole = KalmanFilter::new(model, q, r, x0, p0);
        let mut split = KalmanObserver::new(whole.clone());
        assert_eq!(split.n_blocks(), 2);
        let mut reference = whole;
        let zero = DVector::zeros(2);
        let mut u: Option<DVector<f64>> = None;
        for k in 0..50 {
            let t = k as f64;
            let mut y = DVector::from_vec(vec![20.0 + t.sin(), 19.0 + 0.3 * t.cos(), 18.5]);
            if k % 7 == 3 {
                y[1] = f64::NAN;
            }
            if let Some(u) = &u {
                reference.predict(u);
            }
            let predicted = reference.output(&zero);
            reference.update(&y, &zero).unwrap();
            let e = split.observe(&y, u.as_ref());
            assert_relative_eq!(e.predicted, predicted, max_relative = 1e-12);
            assert_relative_eq!(e.x, reference.x, max_relative = 1e-12);
            assert_relative_eq!(e.covariance, reference.p, epsilon = 1e-12);
            u = Some(DVector::from_vec(vec![1000.0 * (k % 3) as f64, 5.0]));
        }
    }

    /// Over a long run the blocks reach their steady state and take the
    /// fixed gain (a step then costs no covariance products); a missing
    /// reading leaves it and the recursion resumes: the estimates stay
    /// `identify`'s full filter's, step by step, to rounding.
    #[test]
    fn the_steady_state_filter_is_the_full_filter() {
        let a = DMatrix::from_row_slice(2, 2, &[0.95, 0.03, 0.02, 0.9]);
        let b = DMatrix::from_row_slice(2, 1, &[0.01, 0.002]);
        let c = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
        let model = DiscreteStateSpace {
            a,
            b,
            c,
            d: DMatrix::zeros(1, 1),
            ts: 60.0,
            states: vec!["x0".into(), "x1".into()],
            inputs: vec!["u".into()],
            outputs: vec!["y0".into()],
        };
        let q = DMatrix::from_diagonal(&DVector::from_vec(vec![1e-3, 4e-4]));
        let r = DMatrix::from_element(1, 1, 0.09);
        let p0 = DMatrix::from_diagonal(&DVector::from_vec(vec![4.0, 4.0]));
        let whole = KalmanFilter::new(model, q, r, DVector::from_vec(vec![20.0, 18.0]), p0);
        let mut fast = KalmanObserver::new(whole.clone());
        let mut reference = whole;
        let zero = DVector::zeros(1);
        let (mut u, mut steady_steps, mut left) = (None::<DVector<f64>>, 0, false);
        for k in 0..3000 {
            let t = k as f64 / 50.0;
            let mut y = DVector::from_vec(vec![20.0 + t.sin()]);
            if k == 1500 || k == 1501 {
                y[0] = f64::NAN;
            }
            if let Some(u) = &u {
                reference.predict(u);
            }
            reference.update(&y, &zero).unwrap();
            let e = fast.observe(&y, u.as_ref());
            assert_relative_eq!(e.x, reference.x, max_relative = 1e-10);
            assert_relative_eq!(e.covariance, reference.p, max_relative = 1e-10);
            let steady = fast.blocks[0].steady.is_some();
            steady_steps += usize::from(steady);
            left |= k == 1500 && !steady;
            u = Some(DVector::from_vec(vec![500.0 * (k % 5) as f64]));
        }
        assert!(steady_steps > 2000, "{steady_steps} steps steady");
        assert!(left, "the missing reading left the steady state");
    }
}
