//! The negative log-likelihood of a single-output zone model from its Kalman
//! innovations, `0.5 sum_k (ln S_k + e_k^2 / S_k + ln 2 pi)`, and its exact
//! gradient by the sensitivity equations of the filter.
//!
//! This is the estimator's hot path, so it is written for fixed-size matrices
//! (1 to [`MAX_STATES`] states) rather than over the general
//! [`crate::kalman::KalmanFilter`], whose results it must equal (tested). Two
//! facts make it fast: the input terms `B u_k` are one matrix product up front,
//! and the covariance recursion does not depend on the data, so once `P` (and
//! its derivatives) stop changing the filter runs on with the steady gain
//! until a missing measurement disturbs it.

use nalgebra::{DMatrix, DMatrixView, DVectorView, SMatrix, SVector};

use crate::discretize::Discretized;

/// The largest state dimension the fast path is compiled for.
pub const MAX_STATES: usize = 4;

const LN_2PI: f64 = 1.837_877_066_409_345_5;

/// A single-output discrete model with its noise: `x+ = Ad x + Bd u + w`,
/// `y = c x + v`, `w ~ N(0, Qd)`, `v ~ N(0, r)`, `x_0 ~ N(x0, P0)`.
#[derive(Debug, Clone)]
pub struct Model<'a> {
    /// `Ad`, `Bd` and `Qd` for the sampling time.
    pub discrete: &'a Discretized,
    /// The output row `c`: which combination of states is measured.
    pub c: &'a [f64],
    /// Measurement-noise variance `r`, K^2.
    pub r: f64,
    /// Initial state mean, degC.
    pub x0: &'a [f64],
    /// Initial state covariance `P0`, K^2.
    pub p0: &'a DMatrix<f64>,
}

/// The derivative of a [`Model`] with respect to one parameter. Parts that are
/// zero are `None`, which spares their work.
#[derive(Debug, Clone, Default)]
pub struct Sensitivity {
    /// `dAd/dp`.
    pub ad: Option<DMatrix<f64>>,
    /// `dBd/dp`.
    pub bd: Option<DMatrix<f64>>,
    /// `dQd/dp`.
    pub qd: Option<DMatrix<f64>>,
    /// `dr/dp` (0 unless `p` is the measurement noise).
    pub r: f64,
    /// `dx0/dp` (a unit vector for an initial-state parameter).
    pub x0: Option<Vec<f64>>,
}

/// Measurements `y` (NaN: missing) and inputs `u` (inputs x samples).
#[derive(Debug, Clone, Copy)]
pub struct Observations<'a> {
    /// The measured temperature at every sample, degC; NaN where missing.
    pub y: &'a [f64],
    /// The inputs, one row per input, one column per sample.
    pub u: &'a DMatrix<f64>,
}

/// What one pass of the filter returns.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// `-ln L`.
    pub value: f64,
    /// `d(-ln L)/dp`, one entry per sensitivity.
    pub gradient: Vec<f64>,
    /// The Fisher information of the innovations, `sum_k de_k de_k' / S_k +
    /// 0.5 dS_k dS_k' / S_k^2` (the Gauss-Newton part of the Hessian, as in
    /// prediction-error methods), when asked for: positive semidefinite and,
    /// unlike the outer product of per-sample gradients, not inflated by large
    /// innovations far from the optimum.
    pub information: Option<DMatrix<f64>>,
}

/// `-ln L`.
pub fn negative_log_likelihood(model: &Model, data: Observations) -> f64 {
    dispatch(model, &[], data, false).value
}

/// `-ln L`, its gradient and, if `information`, the Fisher information.
pub fn evaluate(
    model: &Model,
    sens: &[Sensitivity],
    data: Observations,
    information: bool,
) -> Evaluation {
    dispatch(model, sens, data, information)
}

fn dispatch(model: &Model, sens: &[Sensitivity], data: Observations, info: bool) -> Evaluation {
    match model.discrete.ad.nrows() {
        1 => filter::<1>(model, sens, data, info),
        2 => filter::<2>(model, sens, data, info),
        3 => filter::<3>(model, sens, data, info),
        4 => filter::<4>(model, sens, data, info),
        n => panic!("the fast likelihood is built for 1 to {MAX_STATES} states, not {n}"),
    }
}

type Vector<const N: usize> = SVector<f64, N>;
type Matrix<const N: usize> = SMatrix<f64, N, N>;

fn square<const N: usize>(m: &DMatrix<f64>) -> Matrix<N> {
    Matrix::<N>::from_fn(|i, j| m[(i, j)])
}

/// The covariance part of one parameter's sensitivity recursion, needed
/// only until the filter is steady and only for a parameter that moves the
/// covariances (an aperture or an initial state does not).
struct CovarianceDirection<const N: usize> {
    /// Which parameter.
    j: usize,
    dad: Option<Matrix<N>>,
    dqd: Option<Matrix<N>>,
    dr: f64,
    /// `dP[k|k-1]`.
    dp: Matrix<N>,
}

/// The state part of every parameter's sensitivity recursion, laid out by
/// parameter in flat arrays: the per-sample loop over parameters is the hot
/// path of a fit, and so it touches only these.
struct StateDirections<const N: usize> {
    /// `dx[k|k-1]`, per parameter.
    dx: Vec<Vector<N>>,
    /// `dAd`, `None` for a parameter that does not move it (a noise, an
    /// aperture, an initial state): most parameters, whose zero products are skipped.
    dad: Vec<Option<Matrix<N>>>,
    /// Whether the parameter moves `Bd`.
    moves_bd: Vec<bool>,
    /// Whether the parameter is an initial state alone, whose `dx` obeys the
    /// unforced `dx+ = Ad (I - K c') dx` and decays geometrically: left alone it
    /// reaches the subnormal numbers, whose arithmetic is a hundred times
    /// slower (two thirds of a Ti evaluation), so below [`NEGLIGIBLE`] it is
    /// set to 0, where it stays (no branch in the loops: zeros cost what normal numbers do).
    unforced: Vec<bool>,
    /// Every `dBd` by columns, `m` per parameter (zeros where it moves none):
    /// `dBd u_k` is formed in the sample's loop, a few multiply-adds for the 3 or
    /// 4 inputs, where a blocked matrix product cost its packing and a buffer.
    dbd: Vec<Vector<N>>,
    /// `dS` and `dK` at the last update; constant once the filter is steady.
    ds: Vec<f64>,
    dk: Vec<Vector<N>>,
}

impl<const N: usize> StateDirections<N> {
    fn new(sens: &[Sensitivity], m: usize) -> Self {
        let np = sens.len();
        let mut dbd = vec![Vector::<N>::zeros(); np * m];
        for (j, s) in sens.iter().enumerate() {
            if let Some(b) = &s.bd {
                for (i, column) in b.column_iter().enumerate() {
                    dbd[j * m + i] = Vector::<N>::from_iterator(column.iter().copied());
                }
            }
        }
        StateDirections {
            dx: sens
                .iter()
                .map(|s| {
                    s.x0.as_ref()
                        .map_or(Vector::<N>::zeros(), |v| Vector::<N>::from_column_slice(v))
                })
                .collect(),
            dad: sens
                .iter()
                .map(|s| s.ad.as_ref().map(square::<N>))
                .collect(),
            moves_bd: sens.iter().map(|s| s.bd.is_some()).collect(),
            unforced: sens
                .iter()
                .map(|s| s.ad.is_none() && s.bd.is_none() && s.qd.is_none() && s.r == 0.0)
                .collect(),
            dbd,
            ds: vec![0.0; sens.len()],
            dk: vec![Vector::<N>::zeros(); np],
        }
    }

    /// The unforced directions that have decayed below [`NEGLIGIBLE`] set to 0.
    fn drop_decayed(&mut self) {
        for (dx, _) in self.dx.iter_mut().zip(&self.unforced).filter(|(_, &u)| u) {
            if dx.amax() < NEGLIGIBLE {
                *dx = Vector::<N>::zeros();
            }
        }
    }

    /// `dBd u` of parameter `j` for the inputs `u` of one sample.
    fn input_term(&self, j: usize, u: &[f64]) -> Vector<N> {
        let m = u.len();
        let mut v = Vector::<N>::zeros();
        for (b, &ui) in self.dbd[j * m..(j + 1) * m].iter().zip(u) {
            v += b * ui;
        }
        v
    }
}

/// `|dx/dx0|` below which an initial state's sensitivity is 0: its share of the
/// gradient and the information is then 1e-100 of the rest, far below rounding.
const NEGLIGIBLE: f64 = 1e-100;

/// Samples per block of the information's blocked product ([`Information`]) and
/// between the checks for decayed directions ([`StateDirections::drop_decayed`]).
const BLOCK: usize = 128;

/// The Fisher information `sum_k de_k de_k' / S_k + 0.5 dS_k dS_k' / S_k^2`, summed
/// as the filter goes. `dS_k` and `S_k` change only until the filter is steady,
/// so the second half is one rank-1 term per change of `dS` with the weights
/// `0.5 / S_k^2` of its samples added up; the first is a matrix product
/// (a blocked gemm) per [`BLOCK`] samples of `de_k / sqrt(S_k)`.
struct Information {
    np: usize,
    sum: DMatrix<f64>,
    /// `de_k / sqrt(S_k)` of the block's samples, `np` per sample.
    block: Vec<f64>,
    filled: usize,
    /// `0.5 / S_k^2` summed over the samples since `dS` last changed.
    ds_weight: f64,
}

impl Information {
    fn new(np: usize) -> Self {
        Information {
            np,
            sum: DMatrix::zeros(np, np),
            block: vec![0.0; np * BLOCK],
            filled: 0,
            ds_weight: 0.0,
        }
    }

    /// One measured sample's innovation sensitivities `de` and variance `s`.
    fn add(&mut self, de: &[f64], s: f64) {
        let root_s = s.sqrt();
        let column = &mut self.block[self.filled * self.np..(self.filled + 1) * self.np];
        for (c, d) in column.iter_mut().zip(de) {
            *c = d / root_s;
        }
        self.filled += 1;
        if self.filled == BLOCK {
            self.flush_innovations();
        }
        self.ds_weight += 0.5 / (s * s);
    }

    /// The block's `de de'` into the sum.
    fn flush_innovations(&mut self) {
        let (np, n) = (self.np, self.filled);
        if n == 0 {
            return;
        }
        let de = DMatrixView::from_slice(&self.block[..np * n], np, n);
        let de_t = DMatrixView::from_slice_with_strides(&self.block[..np * n], n, np, np, 1);
        self.sum.gemm(1.0, &de, &de_t, 1.0);
        self.filled = 0;
    }

    /// The pending `dS dS'` term, before `ds` (the one it was weighted for) changes.
    fn flush_variance(&mut self, ds: &[f64]) {
        if self.ds_weight != 0.0 {
            let ds = DVectorView::from_slice(ds, self.np);
            self.sum.ger(self.ds_weight, &ds, &ds, 1.0);
            self.ds_weight = 0.0;
        }
    }

    fn finish(mut self, ds: &[f64]) -> DMatrix<f64> {
        self.flush_innovations();
        self.flush_variance(ds);
        self.sum
    }
}

/// Relative change of the predicted covariance below which the filter is steady.
const STEADY: f64 = 1e-13;

fn filter<const N: usize>(
    model: &Model,
    sens: &[Sensitivity],
    data: Observations,
    info: bool,
) -> Evaluation {
    let ad = square::<N>(&model.discrete.ad);
    let qd = square::<N>(&model.discrete.qd);
    let c = Vector::<N>::from_column_slice(model.c);
    let r = model.r;
    // Bd by columns: `Bd u_k` is formed as the filter goes, off its dependency chain.
    let bd: Vec<Vector<N>> = (0..model.discrete.bd.ncols())
        .map(|i| Vector::<N>::from_iterator(model.discrete.bd.column(i).iter().copied()))
        .collect();
    let bu = |k: usize| {
        let mut v = Vector::<N>::zeros();
        for (b, &u) in bd.iter().zip(data.u.column(k).iter()) {
            v += b * u;
        }
        v
    };
    let mut x = Vector::<N>::from_column_slice(model.x0);
    let mut p = square::<N>(model.p0);
    let mut state = StateDirections::<N>::new(sens, data.u.nrows());
    let mut cov: Vec<CovarianceDirection<N>> = sens
        .iter()
        .enumerate()
        .filter(|(_, s)| s.ad.is_some() || s.qd.is_some() || s.r != 0.0)
        .map(|(j, s)| CovarianceDirection {
            j,
            dad: s.ad.as_ref().map(square::<N>),
            dqd: s.qd.as_ref().map(square::<N>),
            dr: s.r,
            dp: Matrix::<N>::zeros(),
        })
        .collect();
    let np = sens.len();
    let n_inputs = data.u.nrows();
    let mut nll = 0.0;
    let mut grad = vec![0.0; np];
    let mut information = info.then(|| Information::new(np));
    let mut steady = false;
    let (mut s, mut gain, mut p_updated) = (0.0, Vector::<N>::zeros(), p);
    // `ln S + ln 2 pi`, taken once per change of `S` (a logarithm per sample was a
    // fifth of a steady filter's time).
    let mut log_term = 0.0;
    let mut de = vec![0.0; np];
    let mut k = 0;
    while k < data.y.len() {
        let y = data.y[k];
        let measured = y.is_finite();
        if !measured {
            steady = false;
        }
        if measured && np == 0 && steady {
            let closed = ClosedLoop::new(&ad, &gain, &c, &bd, s);
            let (value, next) = closed.run(&mut x, data, k);
            nll += value + 0.5 * log_term * (next - k) as f64;
            k = next;
            continue;
        }
        if measured {
            if !steady {
                if let Some(i) = information.as_mut() {
                    i.flush_variance(&state.ds);
                }
                let pc = p * c;
                s = c.dot(&pc) + r;
                log_term = s.ln() + LN_2PI;
                gain = pc / s;
                p_updated = p - gain * pc.transpose();
                for d in cov.iter_mut() {
                    let dpc = d.dp * c;
                    let ds = c.dot(&dpc) + d.dr;
                    let dk = (dpc - gain * ds) / s;
                    state.ds[d.j] = ds;
                    state.dk[d.j] = dk;
                }
            }
            let e = y - c.dot(&x);
            let inv_s = 1.0 / s;
            nll += 0.5 * (log_term + e * e * inv_s);
            // d(-ln L_k) = 0.5 dS (1/S - e^2/S^2) + e de / S
            let (by_ds, by_de) = (0.5 * inv_s * (1.0 - e * e * inv_s), e * inv_s);
            for j in 0..np {
                let dej = -c.dot(&state.dx[j]);
                grad[j] += state.ds[j] * by_ds + dej * by_de;
                state.dx[j] += state.dk[j] * e + gain * dej;
                de[j] = dej;
            }
            if let Some(i) = information.as_mut() {
                i.add(&de, s);
            }
            x += gain * e;
        } else {
            p_updated = p;
        }
        // Predict. The covariance parts only while the filter is not steady.
        if k % BLOCK == 0 {
            state.drop_decayed();
        }
        let uk = &data.u.as_slice()[k * n_inputs..(k + 1) * n_inputs];
        for j in 0..np {
            let mut dx = ad * state.dx[j];
            if let Some(dad) = &state.dad[j] {
                dx += dad * x;
            }
            if state.moves_bd[j] {
                dx += state.input_term(j, uk);
            }
            state.dx[j] = dx;
        }
        x = ad * x + bu(k);
        if !steady {
            let pa = p_updated * ad.transpose();
            let p_next = ad * pa + qd;
            let mut settled = measured && changed(&p_next, &p) < STEADY;
            // d(P - P c c' P / S) = (I - K c') dP (I - K c')' + K K' dr (the
            // Joseph form's derivative), so that each direction's prediction is
            // `Phi dP Phi' + ...` with the closed loop `Phi = Ad (I - K c')` shared
            // by all: half the products of updating `dP` and then predicting it.
            let (phi, adg) = if measured {
                let adg = ad * gain;
                (ad - adg * c.transpose(), adg)
            } else {
                (ad, Vector::<N>::zeros())
            };
            for d in cov.iter_mut() {
                let mut dp = phi * d.dp * phi.transpose();
                if d.dr != 0.0 {
                    dp += adg * adg.transpose() * d.dr;
                }
                if let Some(dad) = &d.dad {
                    let m = dad * pa;
                    dp += m + m.transpose();
                }
                if let Some(dqd) = &d.dqd {
                    dp += dqd;
                }
                // Once one direction still moves, the rest need not be checked:
                // the comparison was an eighth of a fleet fit.
                settled = settled && changed(&dp, &d.dp) < STEADY;
                d.dp = dp;
            }
            p = p_next;
            steady = settled;
        }
        k += 1;
    }
    Evaluation {
        value: nll,
        gradient: grad,
        information: information.map(|i| i.finish(&state.ds)),
    }
}

/// The steady filter for the value alone, in one step per sample,
/// `x+ = (Ad - Ad K c') x + Ad K y + Bd u`: half the dependency chain of
/// update then predict.
struct ClosedLoop<'a, const N: usize> {
    f: Matrix<N>,
    adg: Vector<N>,
    c: Vector<N>,
    bd: &'a [Vector<N>],
    inv_s: f64,
}

impl<'a, const N: usize> ClosedLoop<'a, N> {
    fn new(ad: &Matrix<N>, gain: &Vector<N>, c: &Vector<N>, bd: &'a [Vector<N>], s: f64) -> Self {
        let adg = ad * gain;
        ClosedLoop {
            f: ad - adg * c.transpose(),
            adg,
            c: *c,
            bd,
            inv_s: 1.0 / s,
        }
    }

    /// From sample `k` on to the first missing measurement (or the end): the
    /// samples' `0.5 sum e^2 / S` (the `ln S` terms are the caller's: a count
    /// times one logarithm) and the first sample not taken, `x` carried along.
    fn run(&self, x: &mut Vector<N>, data: Observations, k: usize) -> (f64, usize) {
        let m = self.bd.len();
        let u = data.u.as_slice();
        let mut squares = 0.0;
        let mut next = k;
        while let Some(&y) = data.y.get(next).filter(|y| y.is_finite()) {
            let e = y - self.c.dot(x);
            squares += e * e;
            // The input terms apart, off the dependency chain through `x`.
            let mut forced = self.adg * y;
            for (b, &v) in self.bd.iter().zip(&u[next * m..(next + 1) * m]) {
                forced += b * v;
            }
            *x = self.f * *x + forced;
            next += 1;
        }
        (0.5 * squares * self.inv_s, next)
    }
}

/// `max |new - old| / max |new|`. A plain loop over the `N^2` entries: nalgebra's
/// `amax` folds through its SIMD abstraction, several times the cost at these sizes
/// (the maximum is exact either way, so the result is the same).
fn changed<const N: usize>(new: &Matrix<N>, old: &Matrix<N>) -> f64 {
    let (mut scale, mut diff) = (0.0_f64, 0.0_f64);
    for (a, b) in new.iter().zip(old.iter()) {
        scale = scale.max(a.abs());
        diff = diff.max((a - b).abs());
    }
    diff / scale.max(f64::MIN_POSITIVE)
}
