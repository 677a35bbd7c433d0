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

use nalgebra::{DMatrix, SMatrix, SVector};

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
    /// `dP[k|k-1]` and `dP[k|k]`.
    dp: Matrix<N>,
    dp_updated: Matrix<N>,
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
    /// `dBd u_k` of every parameter stacked (`N` rows each), one column per sample.
    dbu: DMatrix<f64>,
    /// `dS` and `dK` at the last update; constant once the filter is steady.
    ds: Vec<f64>,
    dk: Vec<Vector<N>>,
}

impl<const N: usize> StateDirections<N> {
    fn new(sens: &[Sensitivity], u: &DMatrix<f64>) -> Self {
        let np = sens.len();
        let m = u.nrows();
        // Every dBd stacked, so that dBd u is one product for all parameters.
        let mut dbd = DMatrix::zeros(N * np, m);
        for (j, s) in sens.iter().enumerate() {
            if let Some(b) = &s.bd {
                dbd.view_mut((j * N, 0), (N, m)).copy_from(b);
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
            dbu: dbd * u,
            ds: vec![0.0; sens.len()],
            dk: vec![Vector::<N>::zeros(); np],
        }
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
    let mut state = StateDirections::<N>::new(sens, data.u);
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
            dp_updated: Matrix::<N>::zeros(),
        })
        .collect();
    let np = sens.len();
    let mut nll = 0.0;
    let mut grad = vec![0.0; np];
    // Columns de_k / sqrt(S_k) and dS_k / (sqrt(2) S_k), so that the information is
    // one matrix product (a blocked gemm) at the end rather than a rank-1 update per sample.
    let capacity = if info { np * data.y.len() } else { 0 };
    let (mut de_cols, mut ds_cols) = (Vec::with_capacity(capacity), Vec::with_capacity(capacity));
    let mut steady = false;
    let (mut s, mut gain, mut p_updated) = (0.0, Vector::<N>::zeros(), p);
    // `ln S + ln 2 pi`, taken once per change of `S` (a logarithm per sample was a
    // fifth of a steady filter's time).
    let mut log_term = 0.0;
    // The steady filter in one step, `x+ = (Ad - Ad K c') x + Ad K y + Bd u`,
    // for the value alone: half the dependency chain of update then predict.
    let mut closed_loop: Option<(Matrix<N>, Vector<N>)> = None;
    let mut de = vec![0.0; np];
    for (k, &y) in data.y.iter().enumerate() {
        let measured = y.is_finite();
        if !measured {
            steady = false;
            closed_loop = None;
        }
        if measured && np == 0 && steady {
            let (f, adg) = closed_loop.get_or_insert_with(|| {
                let adg = ad * gain;
                (ad - adg * c.transpose(), adg)
            });
            let e = y - c.dot(&x);
            nll += 0.5 * (log_term + e * e / s);
            x = *f * x + *adg * y + bu(k);
            continue;
        }
        if measured {
            if !steady {
                let pc = p * c;
                s = c.dot(&pc) + r;
                log_term = s.ln() + LN_2PI;
                gain = pc / s;
                p_updated = p - gain * pc.transpose();
                for d in cov.iter_mut() {
                    let dpc = d.dp * c;
                    let ds = c.dot(&dpc) + d.dr;
                    let dk = (dpc - gain * ds) / s;
                    // d(P - pc pc' / s) = dP - dk pc' - pc dk' - ds K K'
                    d.dp_updated = d.dp
                        - (dk * pc.transpose() + pc * dk.transpose())
                        - gain * gain.transpose() * ds;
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
            if info {
                let (root_s, ds_scale) = (s.sqrt(), std::f64::consts::FRAC_1_SQRT_2 / s);
                de_cols.extend(de.iter().map(|d| d / root_s));
                ds_cols.extend(state.ds.iter().map(|d| d * ds_scale));
            }
            x += gain * e;
        } else {
            p_updated = p;
            for d in cov.iter_mut() {
                d.dp_updated = d.dp;
            }
        }
        // Predict. The covariance parts only while the filter is not steady.
        let dbu = state.dbu.column(k);
        for j in 0..np {
            let mut dx = ad * state.dx[j];
            if let Some(dad) = &state.dad[j] {
                dx += dad * x;
            }
            if state.moves_bd[j] {
                dx += dbu.fixed_rows::<N>(j * N);
            }
            state.dx[j] = dx;
        }
        x = ad * x + bu(k);
        if !steady {
            let pa = p_updated * ad.transpose();
            let p_next = ad * pa + qd;
            let mut settled = measured && changed(&p_next, &p) < STEADY;
            for d in cov.iter_mut() {
                let mut dp = ad * d.dp_updated * ad.transpose();
                if let Some(dad) = &d.dad {
                    let m = dad * pa;
                    dp += m + m.transpose();
                }
                if let Some(dqd) = &d.dqd {
                    dp += dqd;
                }
                settled &= changed(&dp, &d.dp) < STEADY;
                d.dp = dp;
            }
            p = p_next;
            steady = settled;
        }
    }
    let information = info.then(|| {
        let samples = de_cols.len() / np.max(1);
        let de = DMatrix::from_vec(np, samples, de_cols);
        let ds = DMatrix::from_vec(np, samples, ds_cols);
        &de * de.transpose() + &ds * ds.transpose()
    });
    Evaluation {
        value: nll,
        gradient: grad,
        information,
    }
}

fn changed<const N: usize>(new: &Matrix<N>, old: &Matrix<N>) -> f64 {
    let scale = new.amax().max(f64::MIN_POSITIVE);
    (new - old).amax() / scale
}
