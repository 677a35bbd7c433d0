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

use crate::discretize::Discrete;

/// The largest state dimension the fast path is compiled for.
pub const MAX_STATES: usize = 4;

const LN_2PI: f64 = 1.837_877_066_409_345_5;

/// A single-output discrete model with its noise: `x+ = Ad x + Bd u + w`,
/// `y = c x + v`, `w ~ N(0, Qd)`, `v ~ N(0, r)`, `x_0 ~ N(x0, P0)`.
#[derive(Debug, Clone)]
pub struct Model<'a> {
    pub discrete: &'a Discrete,
    pub c: &'a [f64],
    pub r: f64,
    pub x0: &'a [f64],
    pub p0: &'a DMatrix<f64>,
}

/// The derivative of a [`Model`] with respect to one parameter. Parts that are
/// zero are `None`, which spares their work.
#[derive(Debug, Clone, Default)]
pub struct Sensitivity {
    pub ad: Option<DMatrix<f64>>,
    pub bd: Option<DMatrix<f64>>,
    pub qd: Option<DMatrix<f64>>,
    pub r: f64,
    pub x0: Option<Vec<f64>>,
}

/// Measurements `y` (NaN: missing) and inputs `u` (inputs x samples).
#[derive(Debug, Clone, Copy)]
pub struct Observations<'a> {
    pub y: &'a [f64],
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

/// The per-parameter state of the sensitivity recursion.
struct Direction<const N: usize> {
    dad: Option<Matrix<N>>,
    dqd: Option<Matrix<N>>,
    dbu: Option<DMatrix<f64>>,
    dr: f64,
    /// Whether the parameter moves the covariances at all. An aperture or an
    /// initial state does not: its `dP` stays zero and is never computed.
    moves_covariance: bool,
    dx: Vector<N>,
    /// `dP[k|k-1]` and `dP[k|k]`.
    dp: Matrix<N>,
    dp_updated: Matrix<N>,
    // Cached at the update; constant once the filter is steady.
    ds: f64,
    dk: Vector<N>,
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
    let bu = &model.discrete.bd * data.u;
    let mut x = Vector::<N>::from_column_slice(model.x0);
    let mut p = square::<N>(model.p0);
    let mut dirs: Vec<Direction<N>> = sens
        .iter()
        .map(|s| Direction {
            dad: s.ad.as_ref().map(square::<N>),
            dqd: s.qd.as_ref().map(square::<N>),
            dbu: s.bd.as_ref().map(|b| b * data.u),
            dr: s.r,
            moves_covariance: s.ad.is_some() || s.qd.is_some() || s.r != 0.0,
            dx: s
                .x0
                .as_ref()
                .map_or(Vector::<N>::zeros(), |v| Vector::<N>::from_column_slice(v)),
            dp: Matrix::<N>::zeros(),
            dp_updated: Matrix::<N>::zeros(),
            ds: 0.0,
            dk: Vector::<N>::zeros(),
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
    for (k, &y) in data.y.iter().enumerate() {
        let measured = y.is_finite();
        if !measured {
            steady = false;
        }
        if measured {
            if !steady {
                let pc = p * c;
                s = c.dot(&pc) + r;
                gain = pc / s;
                p_updated = p - gain * pc.transpose();
                for d in dirs.iter_mut().filter(|d| d.moves_covariance) {
                    let dpc = d.dp * c;
                    d.ds = c.dot(&dpc) + d.dr;
                    d.dk = (dpc - gain * d.ds) / s;
                    // d(P - pc pc' / s) = dP - dk pc' - pc dk' - ds K K'
                    d.dp_updated = d.dp
                        - (d.dk * pc.transpose() + pc * d.dk.transpose())
                        - gain * gain.transpose() * d.ds;
                }
            }
            let e = y - c.dot(&x);
            nll += 0.5 * (s.ln() + e * e / s + LN_2PI);
            let (root_s, ds_scale) = (s.sqrt(), std::f64::consts::FRAC_1_SQRT_2 / s);
            for (g, d) in grad.iter_mut().zip(dirs.iter_mut()) {
                let de = -c.dot(&d.dx);
                *g += 0.5 * (d.ds / s + 2.0 * e * de / s - e * e * d.ds / (s * s));
                d.dx += d.dk * e + gain * de;
                if info {
                    de_cols.push(de / root_s);
                    ds_cols.push(d.ds * ds_scale);
                }
            }
            x += gain * e;
        } else {
            p_updated = p;
            for d in dirs.iter_mut() {
                d.dp_updated = d.dp;
            }
        }
        // Predict. The covariance parts only while the filter is not steady.
        for d in dirs.iter_mut() {
            let mut dx = ad * d.dx;
            if let Some(dad) = &d.dad {
                dx += dad * x;
            }
            if let Some(dbu) = &d.dbu {
                dx += Vector::<N>::from_iterator(dbu.column(k).iter().copied());
            }
            d.dx = dx;
        }
        x = ad * x + Vector::<N>::from_iterator(bu.column(k).iter().copied());
        if !steady {
            let pa = p_updated * ad.transpose();
            let p_next = ad * pa + qd;
            let mut settled = measured && changed(&p_next, &p) < STEADY;
            for d in dirs.iter_mut().filter(|d| d.moves_covariance) {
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
