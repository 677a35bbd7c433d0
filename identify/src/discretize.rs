//! Exact discretization of `dx = (A x + B u) dt + dw`, `E[dw dw'] = Qc dt`:
//! zero-order hold through the matrix exponential of `[[A, B], [0, 0]] ts`, and
//! the discrete process-noise covariance by Van Loan's method (1978).
//!
//! Van Loan's matrix holds `exp(-A ts)`, which overflows for stiff models over
//! long steps (a heater mode of 0.05 1/s over a day is e^4320). So it is taken
//! over a step `ts / 2^k` short enough that `|A| ts / 2^k <= 1/2`, and doubled
//! back up with `Qd(2t) = Qd(t) + Ad(t) Qd(t) Ad(t)'`, which is exact.
//!
//! Also the derivatives of the discrete matrices with respect to a change of the
//! continuous ones, through the Frechet derivative of the exponential (the
//! upper-right block of `exp([[X, E], [0, X]])`), so that the likelihood's
//! gradient is exact rather than a finite difference.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// How an input behaves between its samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Hold {
    /// Constant over the interval that starts at the sample: right for an
    /// interval mean (the heat `fsid excite` logs) or a set-point held by a controller.
    #[default]
    Zoh,
    /// Linear between two samples: right for a quantity sampled at instants
    /// (temperatures, irradiance).
    Foh,
}

impl Hold {
    /// The holds' names as `--hold` and model.json write them.
    pub const NAMES: [&'static str; 2] = ["zoh", "foh"];

    /// The hold named `s` (one of [`Hold::NAMES`]).
    pub fn parse(s: &str) -> Option<Hold> {
        match s {
            "zoh" => Some(Hold::Zoh),
            "foh" => Some(Hold::Foh),
            _ => None,
        }
    }
}

/// The discrete matrices of one model for one sampling time.
#[derive(Debug, Clone, PartialEq)]
pub struct Discretized {
    /// `Ad = exp(A ts)`.
    pub ad: DMatrix<f64>,
    /// `Bd`: one column per input for `u[k]`, then one per first-order-held
    /// input for `u[k+1]` ([`discretize_held`]'s layout).
    pub bd: DMatrix<f64>,
    /// `Qd`, the process noise accumulated over one step (Van Loan), K^2.
    pub qd: DMatrix<f64>,
}

/// `(Ad, Bd)` for a zero-order hold over `ts` seconds.
pub fn zoh(a: &DMatrix<f64>, b: &DMatrix<f64>, ts: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let (n, m) = (a.nrows(), b.ncols());
    let e = expm(&augmented_zoh(a, b, ts));
    (
        e.view((0, 0), (n, n)).into_owned(),
        e.view((0, n), (n, m)).into_owned(),
    )
}

/// `(Ad, Bd0, Bd1)` for a first-order hold over `ts` seconds (every input
/// linear between its samples): `x[k+1] = Ad x[k] + Bd0 u[k] + Bd1 u[k+1]`.
/// In the time `tau = t / ts`, the state `[x, u(tau), u[k+1] - u[k]]` obeys
/// `[[A ts, B ts, 0], [0, 0, I], [0, 0, 0]]`; the blocks `(E12, E13)` of its
/// exponential give `Bd0 = E12 - E13` and `Bd1 = E13`.
pub fn foh(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    ts: f64,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let (n, m) = (a.nrows(), b.ncols());
    let e = expm(&augmented_foh(a, b, ts, true));
    let e12 = e.view((0, n), (n, m)).into_owned();
    let e13 = e.view((0, n + m), (n, m)).into_owned();
    (e.view((0, 0), (n, n)).into_owned(), &e12 - &e13, e13)
}

/// The change of `(Bd0, Bd1)` of [`foh`] for a change `(da, db)` of `A` and `B`:
/// the Frechet derivative of the same exponential.
pub fn foh_derivative(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    ts: f64,
    da: &DMatrix<f64>,
    db: &DMatrix<f64>,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let (n, m) = (a.nrows(), b.ncols());
    let l = input_derivative(a, b, ts, da, db, true);
    let l12 = l.view((0, n), (n, m)).into_owned();
    let l13 = l.view((0, n + m), (n, m)).into_owned();
    (&l12 - &l13, l13)
}

/// The derivative of the augmented exponential's first `n` rows for a change
/// `(da, db)`: the blocks `[dAd | dBd]` (zero-order hold) or `[dAd | dE12 | dE13]`
/// (first-order, `ramp`), from one exponential of
/// `[[A ts, dA ts, dB' ts], [0, A ts, B' ts], [0, 0, N]]`, where `B'` and `N`
/// are the input part of the augmented matrix (`[B, 0]` and the ramp's shift
/// for a first-order hold, `B` and `0` for a zero-order one). That is the
/// Frechet derivative's block matrix `[[Z, dZ], [0, Z]]` without its first
/// input block, which starts at zero and stays there in the columns the
/// derivative is read from: `2n + m` (or `2n + 2m`) rows instead of
/// `2n + 2m` (or `2n + 4m`), a third of the work for three states and inputs.
fn input_derivative(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    ts: f64,
    da: &DMatrix<f64>,
    db: &DMatrix<f64>,
    ramp: bool,
) -> DMatrix<f64> {
    let (n, m) = (a.nrows(), b.ncols());
    let w = if ramp { 2 * m } else { m };
    let mut z = DMatrix::zeros(2 * n + w, 2 * n + w);
    z.view_mut((0, 0), (n, n)).copy_from(&(a * ts));
    z.view_mut((0, n), (n, n)).copy_from(&(da * ts));
    z.view_mut((0, 2 * n), (n, m)).copy_from(&(db * ts));
    z.view_mut((n, n), (n, n)).copy_from(&(a * ts));
    z.view_mut((n, 2 * n), (n, m)).copy_from(&(b * ts));
    if ramp {
        z.view_mut((2 * n, 2 * n + m), (m, m)).fill_with_identity();
    }
    expm(&z).view((0, n), (n, n + w)).into_owned()
}

/// `[[A ts, B ts, 0], [0, 0, I], [0, 0, 0]]`, the identity block only if `ramp`
/// (a direction of change leaves it out).
fn augmented_foh(a: &DMatrix<f64>, b: &DMatrix<f64>, ts: f64, ramp: bool) -> DMatrix<f64> {
    let (n, m) = (a.nrows(), b.ncols());
    let mut z = DMatrix::zeros(n + 2 * m, n + 2 * m);
    z.view_mut((0, 0), (n, n)).copy_from(&(a * ts));
    z.view_mut((0, n), (n, m)).copy_from(&(b * ts));
    if ramp {
        z.view_mut((n, n + m), (m, m)).fill_with_identity();
    }
    z
}

/// The discrete covariance `Qd = int_0^ts e^(A s) Qc e^(A' s) ds` (Van Loan).
pub fn process_noise(a: &DMatrix<f64>, qc: &DMatrix<f64>, ts: f64) -> DMatrix<f64> {
    let n = a.nrows();
    let (halvings, t0) = short_step(a, ts);
    let g = expm(&van_loan_matrix(a, qc, t0));
    let mut ad = g.view((n, n), (n, n)).transpose();
    let mut qd = g.view((n, n), (n, n)).transpose() * g.view((0, n), (n, n));
    for _ in 0..halvings {
        qd = &qd + &ad * &qd * ad.transpose();
        ad = &ad * &ad;
    }
    symmetric(&qd)
}

/// At most this many halvings: 2^1100 exceeds every finite `|A| ts`, so only a
/// non-finite matrix reaches it, and the loop stays bounded (its result is then
/// non-finite too, which the callers check).
const MAX_HALVINGS: u32 = 1100;

/// How often `ts` must be halved for Van Loan's matrix to stay tame, and the short step.
fn short_step(a: &DMatrix<f64>, ts: f64) -> (u32, f64) {
    let size = a.norm() * ts;
    let halvings = if size > 0.5 {
        ((size / 0.5).log2().ceil() as u32).min(MAX_HALVINGS)
    } else {
        0
    };
    (halvings, ts / 2f64.powi(halvings as i32))
}

/// `Ad`, `Bd` and `Qd` together.
pub fn discretize(a: &DMatrix<f64>, b: &DMatrix<f64>, qc: &DMatrix<f64>, ts: f64) -> Discretized {
    let (ad, bd) = zoh(a, b, ts);
    Discretized {
        ad,
        bd,
        qd: process_noise(a, qc, ts),
    }
}

/// [`discretize`] with every input held as `holds` says (all zero-order if
/// `holds` is empty). `Bd` then has one column per input for `u[k]`, then one
/// per first-order-held input for `u[k+1]`, the layout of [`held_inputs`].
pub fn discretize_held(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    qc: &DMatrix<f64>,
    ts: f64,
    holds: &[Hold],
) -> Discretized {
    let mut d = discretize(a, b, qc, ts);
    if holds.contains(&Hold::Foh) {
        let (_, bd0, bd1) = foh(a, b, ts);
        d.bd = held_columns(&d.bd, &bd0, &bd1, holds);
    }
    d
}

/// The input matrix of [`discretize_held`]: `u` (inputs x samples), then every
/// first-order-held input's row once more, one sample ahead (the last sample
/// repeated: nothing after the record is predicted from it).
pub fn held_inputs(u: &DMatrix<f64>, holds: &[Hold]) -> DMatrix<f64> {
    let ahead: Vec<usize> = (0..holds.len())
        .filter(|&i| holds[i] == Hold::Foh)
        .collect();
    if ahead.is_empty() {
        return u.clone();
    }
    let (m, n) = u.shape();
    DMatrix::from_fn(m + ahead.len(), n, |i, k| {
        if i < m {
            u[(i, k)]
        } else {
            u[(ahead[i - m], (k + 1).min(n - 1))]
        }
    })
}

/// `[Bd(u[k]) | Bd(u[k+1])]`: a zero-order-held input's column from `zoh`, a
/// first-order-held one's from `foh0`, then `foh1`'s columns of those.
pub fn held_columns(
    zoh: &DMatrix<f64>,
    foh0: &DMatrix<f64>,
    foh1: &DMatrix<f64>,
    holds: &[Hold],
) -> DMatrix<f64> {
    let ahead: Vec<usize> = (0..holds.len())
        .filter(|&i| holds[i] == Hold::Foh)
        .collect();
    let (n, m) = zoh.shape();
    DMatrix::from_fn(n, m + ahead.len(), |i, j| match j {
        j if j >= m => foh1[(i, ahead[j - m])],
        j if holds.get(j) == Some(&Hold::Foh) => foh0[(i, j)],
        j => zoh[(i, j)],
    })
}

/// `Gamma = int_0^ts e^(A s) ds`, so that `Bd = Gamma B`: the derivative of `Bd`
/// for a parameter that only enters `B` is `Gamma dB`.
pub fn input_integral(a: &DMatrix<f64>, ts: f64) -> DMatrix<f64> {
    let n = a.nrows();
    zoh(a, &DMatrix::identity(n, n), ts).1
}

/// The change of `(Ad, Bd, Qd)` for a change `(da, db, dqc)` of the continuous
/// matrices: the exact directional derivative.
pub fn derivative(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    qc: &DMatrix<f64>,
    ts: f64,
    da: &DMatrix<f64>,
    db: &DMatrix<f64>,
    dqc: &DMatrix<f64>,
) -> Discretized {
    Discretized {
        qd: process_noise_derivative(a, qc, ts, da, dqc),
        ..input_derivative_zoh(a, b, ts, da, db)
    }
}

/// The change of `(Ad, Bd)` of a zero-order hold for a change `(da, db)`; `qd`
/// left empty (0 x 0): [`NoiseDerivative`] gives it.
pub fn input_derivative_zoh(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    ts: f64,
    da: &DMatrix<f64>,
    db: &DMatrix<f64>,
) -> Discretized {
    let (n, m) = (a.nrows(), b.ncols());
    let l = input_derivative(a, b, ts, da, db, false);
    Discretized {
        ad: l.view((0, 0), (n, n)).into_owned(),
        bd: l.view((0, n), (n, m)).into_owned(),
        qd: DMatrix::zeros(0, 0),
    }
}

/// The derivatives of `Qd` at one point `(A, Qc)`, from the Lyapunov equation
/// that `Qd` satisfies, `A Qd + Qd A' = Ad Qc Ad' - Qc` (the integral of
/// `d(e^(As) Qc e^(A's))/ds`). Its derivative is the same equation in `dQd`,
/// `A dQd + dQd A' = dAd Qc Ad' + Ad Qc dAd' + Ad dQc Ad' - dQc - dA Qd - Qd dA'`,
/// so that one factorization of `I (x) A + A (x) I` (`n^2` rows) serves every
/// parameter: a solve each, where the Frechet derivative of Van Loan's matrix
/// was an exponential of `4n` rows each. Where that operator is nearly singular
/// (a mode so slow that `|lambda| ts` is below [`SLOW_MODE`], or eigenvalues
/// too far apart), the right-hand side loses its digits to cancellation, and
/// the Frechet derivative is taken instead.
pub struct NoiseDerivative<'a> {
    a: &'a DMatrix<f64>,
    qc: &'a DMatrix<f64>,
    ts: f64,
    ad: &'a DMatrix<f64>,
    qd: &'a DMatrix<f64>,
    lyapunov: Option<nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>>,
}

/// `|lambda| ts` of the slowest mode below which [`NoiseDerivative`] takes the Frechet derivative.
pub const SLOW_MODE: f64 = 1e-6;

impl<'a> NoiseDerivative<'a> {
    /// At `(A, Qc)` over `ts`, whose discretization is `(Ad, Qd)`.
    pub fn new(
        a: &'a DMatrix<f64>,
        qc: &'a DMatrix<f64>,
        ts: f64,
        ad: &'a DMatrix<f64>,
        qd: &'a DMatrix<f64>,
    ) -> Self {
        let n = a.nrows();
        let eye = DMatrix::<f64>::identity(n, n);
        let lu = (eye.kronecker(a) + a.kronecker(&eye)).lu();
        let pivots = lu.u().diagonal().map(f64::abs);
        let (small, large) = (pivots.min(), pivots.max());
        let tame = small.is_finite()
            && large.is_finite()
            && small * ts > SLOW_MODE
            && small > SLOW_MODE * large;
        NoiseDerivative {
            a,
            qc,
            ts,
            ad,
            qd,
            lyapunov: tame.then_some(lu),
        }
    }

    /// `dQd` for a change `(da, dqc)` of `(A, Qc)` that changes `Ad` by `dad`.
    pub fn of(&self, da: &DMatrix<f64>, dad: &DMatrix<f64>, dqc: &DMatrix<f64>) -> DMatrix<f64> {
        let n = self.a.nrows();
        let solved = self.lyapunov.as_ref().and_then(|lu| {
            let m = dad * self.qc * self.ad.transpose();
            let k = da * self.qd;
            let rhs =
                &m + m.transpose() + self.ad * dqc * self.ad.transpose() - dqc - &k - k.transpose();
            let x = lu.solve(&nalgebra::DVector::from_column_slice(rhs.as_slice()))?;
            Some(DMatrix::from_column_slice(n, n, x.as_slice()))
        });
        match solved {
            Some(x) if x.iter().all(|v| v.is_finite()) => symmetric(&x),
            _ => process_noise_derivative(self.a, self.qc, self.ts, da, dqc),
        }
    }
}

/// The derivative of [`process_noise`]: Van Loan's Frechet derivative over the
/// short step, then the product rule through every doubling.
fn process_noise_derivative(
    a: &DMatrix<f64>,
    qc: &DMatrix<f64>,
    ts: f64,
    da: &DMatrix<f64>,
    dqc: &DMatrix<f64>,
) -> DMatrix<f64> {
    let n = a.nrows();
    let (halvings, t0) = short_step(a, ts);
    let (g, dg) = exp_and_frechet(&van_loan_matrix(a, qc, t0), &van_loan_matrix(da, dqc, t0));
    let (g12, g22) = (g.view((0, n), (n, n)), g.view((n, n), (n, n)));
    let (dg12, dg22) = (dg.view((0, n), (n, n)), dg.view((n, n), (n, n)));
    let mut ad = g22.transpose();
    let mut qd = g22.transpose() * g12;
    let mut dad = dg22.transpose();
    let mut dqd = dg22.transpose() * g12 + g22.transpose() * dg12;
    for _ in 0..halvings {
        let m = &dad * &qd * ad.transpose();
        dqd = &dqd + &ad * &dqd * ad.transpose() + &m + m.transpose();
        qd = &qd + &ad * &qd * ad.transpose();
        dad = &dad * &ad + &ad * &dad;
        ad = &ad * &ad;
    }
    symmetric(&dqd)
}

fn augmented_zoh(a: &DMatrix<f64>, b: &DMatrix<f64>, ts: f64) -> DMatrix<f64> {
    let (n, m) = (a.nrows(), b.ncols());
    let mut z = DMatrix::zeros(n + m, n + m);
    z.view_mut((0, 0), (n, n)).copy_from(&(a * ts));
    z.view_mut((0, n), (n, m)).copy_from(&(b * ts));
    z
}

fn van_loan_matrix(a: &DMatrix<f64>, qc: &DMatrix<f64>, ts: f64) -> DMatrix<f64> {
    let n = a.nrows();
    let mut f = DMatrix::zeros(2 * n, 2 * n);
    f.view_mut((0, 0), (n, n)).copy_from(&(-a * ts));
    f.view_mut((0, n), (n, n)).copy_from(&(qc * ts));
    f.view_mut((n, n), (n, n)).copy_from(&(a.transpose() * ts));
    f
}

/// `exp(X)` and the Frechet derivative `L(X, E)` of the exponential at `X` in direction `E`.
pub fn exp_and_frechet(x: &DMatrix<f64>, e: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = x.nrows();
    let mut big = DMatrix::zeros(2 * n, 2 * n);
    big.view_mut((0, 0), (n, n)).copy_from(x);
    big.view_mut((0, n), (n, n)).copy_from(e);
    big.view_mut((n, n), (n, n)).copy_from(x);
    let eb = expm(&big);
    (
        eb.view((0, 0), (n, n)).into_owned(),
        eb.view((0, n), (n, n)).into_owned(),
    )
}

/// `e^X` by scaling and squaring with a diagonal Pade approximant of degree
/// 3, 5, 7, 9 or 13 chosen by the 1-norm (Higham 2005, the algorithm of
/// MATLAB's `expm` and of SciPy's before 2019). nalgebra's `exp` (Al-Mohy and
/// Higham 2009) estimates norms of matrix powers to pick the degree, which on
/// these small matrices (at most about 14 rows) cost more than the
/// approximant itself: a fifth of a likelihood evaluation.
pub fn expm(x: &DMatrix<f64>) -> DMatrix<f64> {
    let n = x.nrows();
    let norm = x
        .column_iter()
        .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    if !norm.is_finite() {
        return DMatrix::from_element(n, n, f64::NAN);
    }
    let eye = DMatrix::<f64>::identity(n, n);
    for (b, theta) in PADE_LOW.iter().zip(THETA_LOW) {
        if norm <= theta {
            let (u, v) = pade_low(x, b, &eye);
            return pade_quotient(&u, &v);
        }
    }
    let squarings = if norm > THETA_13 {
        ((norm / THETA_13).log2().ceil() as i32).min(MAX_HALVINGS as i32)
    } else {
        0
    };
    let scaled = x / 2f64.powi(squarings);
    let (u, v) = pade_13(&scaled, &eye);
    let mut e = pade_quotient(&u, &v);
    for _ in 0..squarings {
        e = mul(&e, &e);
    }
    e
}

/// `a b`, exactly as nalgebra forms it (the same rounding), for less. nalgebra
/// hands a dynamic product whose sides all exceed 5 to matrixmultiply, which
/// packs both factors into aligned buffers (an allocation per product) and
/// tiles them: at the exponential's sizes (6 to 14 rows) that costs more than
/// the arithmetic. matrixmultiply's kernels sum each entry over `k` in order
/// from 0, with fused multiply-adds where the processor has them: this loop
/// does the same. Smaller products stay nalgebra's own.
fn mul(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    const SMALL: usize = 5;
    let sides = [a.nrows(), a.ncols(), b.nrows(), b.ncols()];
    if sides.iter().any(|&s| s <= SMALL) || a.ncols() != b.nrows() {
        return a * b;
    }
    let mut c = DMatrix::<f64>::zeros(a.nrows(), b.ncols());
    #[cfg(target_arch = "x86_64")]
    if fused_multiply_add() {
        // SAFETY: the processor has the features the function is compiled for.
        unsafe { mul_fused(a, b, &mut c) };
        return c;
    }
    mul_in_order(a, b, &mut c, |x, y, acc| acc + x * y);
    c
}

/// Whether the processor multiplies and adds in one rounding (and has the
/// 256-bit vectors the fused loops are compiled for), as matrixmultiply's kernels
/// then do: the loops that stand in for it must round as it does.
#[cfg(target_arch = "x86_64")]
pub(crate) fn fused_multiply_add() -> bool {
    std::arch::is_x86_feature_detected!("fma") && std::arch::is_x86_feature_detected!("avx2")
}

/// [`mul_in_order`] with fused multiply-adds (matrixmultiply's FMA kernels).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn mul_fused(a: &DMatrix<f64>, b: &DMatrix<f64>, c: &mut DMatrix<f64>) {
    mul_in_order(a, b, c, |x, y, acc| x.mul_add(y, acc));
}

/// `c += a b` by columns, each entry summed over `k` in order by `step(a_ik, b_kj, c_ij)`.
#[inline(always)]
fn mul_in_order(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &mut DMatrix<f64>,
    step: impl Fn(f64, f64, f64) -> f64,
) {
    let (n, inner) = (a.nrows(), a.ncols());
    let (a, b) = (a.as_slice(), b.as_slice());
    for (column, b_j) in c
        .as_mut_slice()
        .chunks_exact_mut(n)
        .zip(b.chunks_exact(inner))
    {
        for (a_k, &b_kj) in a.chunks_exact(n).zip(b_j) {
            for (c_ij, &a_ik) in column.iter_mut().zip(a_k) {
                *c_ij = step(a_ik, b_kj, *c_ij);
            }
        }
    }
}

/// 1-norms up to which the Pade approximants of degree 3, 5, 7, 9 are accurate to unit roundoff.
const THETA_LOW: [f64; 4] = [
    1.495_585_217_958_292e-2,
    2.539_398_330_063_23e-1,
    9.504_178_996_162_932e-1,
    2.097_847_961_257_068,
];
const THETA_13: f64 = 5.371_920_351_148_152;

/// The Pade coefficients `b_0..b_m` of degree 3, 5, 7 and 9.
const PADE_LOW: [&[f64]; 4] = [
    &[120.0, 60.0, 12.0, 1.0],
    &[30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0],
    &[
        17_297_280.0,
        8_648_640.0,
        1_995_840.0,
        277_200.0,
        25_200.0,
        1_512.0,
        56.0,
        1.0,
    ],
    &[
        17_643_225_600.0,
        8_821_612_800.0,
        2_075_673_600.0,
        302_702_400.0,
        30_270_240.0,
        2_162_160.0,
        110_880.0,
        3_960.0,
        90.0,
        1.0,
    ],
];

const PADE_13: [f64; 14] = [
    64_764_752_532_480_000.0,
    32_382_376_266_240_000.0,
    7_771_770_303_897_600.0,
    1_187_353_796_428_800.0,
    129_060_195_264_000.0,
    10_559_470_521_600.0,
    670_442_572_800.0,
    33_522_128_640.0,
    1_323_241_920.0,
    40_840_800.0,
    960_960.0,
    16_380.0,
    182.0,
    1.0,
];

/// The odd part `U` and the even part `V` of a low-degree approximant with coefficients `b`.
fn pade_low(x: &DMatrix<f64>, b: &[f64], eye: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
    let x2 = mul(x, x);
    let mut power = eye.clone();
    let mut odd = eye * b[1];
    let mut even = eye * b[0];
    for k in (2..b.len()).step_by(2) {
        power = mul(&power, &x2);
        even += &power * b[k];
        if k + 1 < b.len() {
            odd += &power * b[k + 1];
        }
    }
    (mul(x, &odd), even)
}

/// `U` and `V` of the degree-13 approximant, with six products.
fn pade_13(x: &DMatrix<f64>, eye: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
    let b = &PADE_13;
    let x2 = mul(x, x);
    let x4 = mul(&x2, &x2);
    let x6 = mul(&x4, &x2);
    let inner_u = &x6 * b[13] + &x4 * b[11] + &x2 * b[9];
    let odd = mul(&x6, &inner_u) + &x6 * b[7] + &x4 * b[5] + &x2 * b[3] + eye * b[1];
    let inner_v = &x6 * b[12] + &x4 * b[10] + &x2 * b[8];
    let even = mul(&x6, &inner_v) + &x6 * b[6] + &x4 * b[4] + &x2 * b[2] + eye * b[0];
    (mul(x, &odd), even)
}

/// `(V - U)^-1 (V + U)`.
fn pade_quotient(u: &DMatrix<f64>, v: &DMatrix<f64>) -> DMatrix<f64> {
    let n = u.nrows();
    (v - u)
        .lu()
        .solve(&(v + u))
        .unwrap_or_else(|| DMatrix::from_element(n, n, f64::NAN))
}

fn symmetric(m: &DMatrix<f64>) -> DMatrix<f64> {
    (m + m.transpose()) * 0.5
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::DVector;

    /// One state `dx = -x/tau + u/C`: `Ad = e^(-ts/tau)`, `Bd = tau/C (1 - Ad)`,
    /// `Qd = q tau/2 (1 - Ad^2)`.
    #[test]
    fn one_state_matches_the_analytic_solution() {
        let (tau, cap, q, ts) = (3600.0 * 20.0, 1e7, 1e-5, 900.0);
        let a = DMatrix::from_element(1, 1, -1.0 / tau);
        let b = DMatrix::from_element(1, 1, 1.0 / cap);
        let qc = DMatrix::from_element(1, 1, q);
        let d = discretize(&a, &b, &qc, ts);
        let ad = (-ts / tau).exp();
        assert_relative_eq!(d.ad[0], ad, max_relative = 1e-14);
        assert_relative_eq!(d.bd[0], tau / cap * (1.0 - ad), max_relative = 1e-12);
        assert_relative_eq!(
            d.qd[0],
            q * tau / 2.0 * (1.0 - ad * ad),
            max_relative = 1e-12
        );
    }

    /// One state `dx = a x + b u` with `u` linear from `u0` to `u1`:
    /// `x(ts) = e^(a ts) x0 + b int_0^ts e^(a (ts - s)) (u0 + (u1 - u0) s / ts) ds`,
    /// written out.
    #[test]
    fn first_order_hold_matches_the_analytic_ramp_response() {
        let (a, b, ts) = (-1.0 / 7200.0, 2e-6, 900.0);
        let (ad, bd0, bd1) = foh(
            &DMatrix::from_element(1, 1, a),
            &DMatrix::from_element(1, 1, b),
            ts,
        );
        let e = (a * ts).exp();
        // int_0^ts e^(a (ts - s)) ds and int_0^ts e^(a (ts - s)) s ds.
        let i0 = (e - 1.0) / a;
        let i1 = (e - 1.0 - a * ts) / (a * a);
        assert_relative_eq!(ad[0], e, max_relative = 1e-14);
        assert_relative_eq!(bd1[0], b * i1 / ts, max_relative = 1e-10);
        assert_relative_eq!(bd0[0], b * (i0 - i1 / ts), max_relative = 1e-10);
    }

    /// A stiff two-state model under a ramp, against a fine-step simulation
    /// (classical Runge-Kutta, 20,000 steps, the input interpolated exactly).
    #[test]
    fn first_order_hold_matches_a_fine_step_simulation() {
        let a = DMatrix::from_row_slice(2, 2, &[-2e-3, 1e-3, 5e-4, -6e-4]);
        let b = DMatrix::from_row_slice(2, 2, &[1e-4, 2e-3, 0.0, 1e-4]);
        let ts = 1800.0;
        let (x0, u0, u1) = ([20.0, 15.0], [500.0, 5.0], [1500.0, -3.0]);
        let (ad, bd0, bd1) = foh(&a, &b, ts);
        let discrete = &ad * DVector::from_column_slice(&x0)
            + &bd0 * DVector::from_column_slice(&u0)
            + &bd1 * DVector::from_column_slice(&u1);
        let input =
            |t: f64| DVector::from_iterator(2, (0..2).map(|i| u0[i] + (u1[i] - u0[i]) * t / ts));
        let f = |t: f64, x: &DVector<f64>| &a * x + &b * input(t);
        let steps = 20_000;
        let h = ts / steps as f64;
        let mut x = DVector::from_column_slice(&x0);
        for k in 0..steps {
            let t = k as f64 * h;
            let k1 = f(t, &x);
            let k2 = f(t + h / 2.0, &(&x + &k1 * (h / 2.0)));
            let k3 = f(t + h / 2.0, &(&x + &k2 * (h / 2.0)));
            let k4 = f(t + h, &(&x + &k3 * h));
            x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        }
        assert_relative_eq!(discrete, x, max_relative = 1e-10);
    }

    #[test]
    fn first_order_hold_derivative_matches_a_central_difference() {
        let a = DMatrix::from_row_slice(2, 2, &[-2e-4, 1e-4, 5e-5, -1.5e-4]);
        let b = DMatrix::from_row_slice(2, 2, &[1e-4, 1e-7, 5e-5, 0.0]);
        let da = DMatrix::from_row_slice(2, 2, &[-1e-5, 1e-5, 0.0, 3e-6]);
        let db = DMatrix::from_row_slice(2, 2, &[2e-6, 0.0, 0.0, 1e-9]);
        let ts = 1800.0;
        let (d0, d1) = foh_derivative(&a, &b, ts, &da, &db);
        let h = 1e-3;
        let plus = foh(&(&a + &da * h), &(&b + &db * h), ts);
        let minus = foh(&(&a - &da * h), &(&b - &db * h), ts);
        assert_relative_eq!(d0, (&plus.1 - &minus.1) / (2.0 * h), max_relative = 1e-6);
        assert_relative_eq!(d1, (&plus.2 - &minus.2) / (2.0 * h), max_relative = 1e-6);
    }

    /// The Frechet derivative against a central difference of the discretization.
    #[test]
    fn derivative_matches_a_central_difference() {
        let a = DMatrix::from_row_slice(2, 2, &[-2e-4, 1e-4, 5e-5, -1.5e-4]);
        let b = DMatrix::from_row_slice(2, 2, &[1e-4, 1e-7, 5e-5, 0.0]);
        let qc = DMatrix::from_row_slice(2, 2, &[1e-6, 0.0, 0.0, 4e-6]);
        let da = DMatrix::from_row_slice(2, 2, &[-1e-5, 1e-5, 0.0, 3e-6]);
        let db = DMatrix::from_row_slice(2, 2, &[2e-6, 0.0, 0.0, 1e-9]);
        let dqc = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, 1e-6]);
        let ts = 1800.0;
        let d = derivative(&a, &b, &qc, ts, &da, &db, &dqc);
        let h = 1e-3;
        let plus = discretize(&(&a + &da * h), &(&b + &db * h), &(&qc + &dqc * h), ts);
        let minus = discretize(&(&a - &da * h), &(&b - &db * h), &(&qc - &dqc * h), ts);
        let fd = |p: &DMatrix<f64>, m: &DMatrix<f64>| (p - m) / (2.0 * h);
        assert_relative_eq!(d.ad, fd(&plus.ad, &minus.ad), max_relative = 1e-6);
        assert_relative_eq!(d.bd, fd(&plus.bd, &minus.bd), max_relative = 1e-6);
        assert_relative_eq!(d.qd, fd(&plus.qd, &minus.qd), max_relative = 1e-6);
    }

    /// The reduced block exponential of `derivative` and `foh_derivative`
    /// against the full Frechet derivative `[[Z, dZ], [0, Z]]` of the augmented
    /// matrix it stands for, to rounding.
    #[test]
    fn reduced_derivative_equals_the_full_frechet_derivative() {
        let a = DMatrix::from_row_slice(
            3,
            3,
            &[-2e-3, 1e-3, 0.0, 5e-4, -9e-4, 4e-4, 0.0, 2e-4, -3e-4],
        );
        let b = DMatrix::from_row_slice(3, 2, &[1e-3, 2e-6, 4e-4, 0.0, 1e-4, 0.0]);
        let da = DMatrix::from_row_slice(3, 3, &[-1e-4, 1e-4, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let db = DMatrix::from_row_slice(3, 2, &[1e-4, 3e-7, 0.0, 0.0, 0.0, 0.0]);
        let ts = 900.0;
        let (n, m) = (3, 2);
        let full = exp_and_frechet(&augmented_zoh(&a, &b, ts), &augmented_zoh(&da, &db, ts)).1;
        let d = derivative(
            &a,
            &b,
            &DMatrix::identity(3, 3),
            ts,
            &da,
            &db,
            &DMatrix::zeros(3, 3),
        );
        assert_relative_eq!(
            d.ad,
            full.view((0, 0), (n, n)).into_owned(),
            max_relative = 1e-11
        );
        assert_relative_eq!(
            d.bd,
            full.view((0, n), (n, m)).into_owned(),
            max_relative = 1e-11
        );
        let full = exp_and_frechet(
            &augmented_foh(&a, &b, ts, true),
            &augmented_foh(&da, &db, ts, false),
        )
        .1;
        let (d0, d1) = foh_derivative(&a, &b, ts, &da, &db);
        let e13 = full.view((0, n + m), (n, m)).into_owned();
        assert_relative_eq!(d1, e13.clone(), max_relative = 1e-11);
        assert_relative_eq!(d0, full.view((0, n), (n, m)) - e13, max_relative = 1e-11);
    }

    /// `dQd` from the Lyapunov equation against Van Loan's Frechet derivative,
    /// for a change of `A` and one of `Qc`, on a stiff three-state model; and a
    /// mode too slow for it falls back to the Frechet derivative.
    #[test]
    fn lyapunov_noise_derivative_equals_the_frechet_one() {
        let a = DMatrix::from_row_slice(
            3,
            3,
            &[-2e-3, 1e-3, 0.0, 5e-4, -9e-4, 4e-4, 0.0, 2e-2, -3e-2],
        );
        let qc = DMatrix::from_diagonal(&DVector::from_column_slice(&[1e-6, 4e-7, 2e-8]));
        let da = DMatrix::from_row_slice(3, 3, &[-1e-4, 1e-4, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let dqc = DMatrix::from_diagonal(&DVector::from_column_slice(&[0.0, 3e-7, 0.0]));
        let zero = DMatrix::zeros(3, 3);
        let ts = 900.0;
        let d = discretize(&a, &DMatrix::zeros(3, 1), &qc, ts);
        let dad =
            input_derivative_zoh(&a, &DMatrix::zeros(3, 1), ts, &da, &DMatrix::zeros(3, 1)).ad;
        let lyapunov = NoiseDerivative::new(&a, &qc, ts, &d.ad, &d.qd);
        assert!(lyapunov.lyapunov.is_some());
        let frechet = process_noise_derivative(&a, &qc, ts, &da, &zero);
        assert_relative_eq!(lyapunov.of(&da, &dad, &zero), frechet, max_relative = 1e-9);
        let frechet = process_noise_derivative(&a, &qc, ts, &zero, &dqc);
        assert_relative_eq!(
            lyapunov.of(&zero, &zero, &dqc),
            frechet,
            max_relative = 1e-9
        );
        let slow = DMatrix::from_diagonal(&DVector::from_column_slice(&[-1e-3, -1e-12, -2e-3]));
        let d = discretize(&slow, &DMatrix::zeros(3, 1), &qc, ts);
        assert!(NoiseDerivative::new(&slow, &qc, ts, &d.ad, &d.qd)
            .lyapunov
            .is_none());
    }

    /// `expm` against nalgebra's `exp` at 1-norms that pick every Pade degree
    /// and the squarings, on a non-normal matrix with a zero block (as the
    /// augmented ones).
    #[test]
    fn expm_matches_nalgebra_at_every_degree() {
        let base = DMatrix::from_row_slice(
            4,
            4,
            &[
                -1.0, 0.5, 0.0, 2.0, 0.3, -2.0, 1.0, 0.0, 0.0, 0.7, -0.4, 1.0, 0.0, 0.0, 0.0, 0.0,
            ],
        );
        let norm = base
            .column_iter()
            .map(|c| c.abs().sum())
            .fold(0.0, f64::max);
        for target in [0.01, 0.2, 0.9, 2.0, 5.0, 60.0, 4000.0] {
            let x = &base * (target / norm);
            let (ours, theirs) = (expm(&x), x.clone().exp());
            let scale = theirs.amax();
            assert!((ours - theirs).amax() <= 1e-13 * scale, "at norm {target}");
        }
    }

    /// The exponential's product rounds exactly as nalgebra's (matrixmultiply
    /// above 5 rows, its own below), at every size the augmented matrices take
    /// and at sizes matrixmultiply tiles unevenly.
    #[test]
    fn the_small_product_rounds_as_nalgebra() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for (n, k, m) in [
            (4, 4, 4),
            (6, 6, 6),
            (9, 9, 9),
            (14, 14, 14),
            (7, 13, 6),
            (6, 9, 17),
        ] {
            let mut draw = |r, c| DMatrix::from_fn(r, c, |_, _| rng.random_range(-3.0..3.0));
            let (a, b) = (draw(n, k), draw(k, m));
            assert_eq!(mul(&a, &b), &a * &b, "{n} x {k} times {k} x {m}");
        }
    }

    /// An absurd entry (a damaged model file) costs a bounded number of
    /// halvings instead of the four billion of a saturated count.
    #[test]
    fn a_huge_matrix_has_a_bounded_cost() {
        let a = DMatrix::from_element(1, 1, -1e308);
        let qc = DMatrix::from_element(1, 1, 1e-6);
        let (halvings, _) = short_step(&a, 3600.0);
        assert_eq!(halvings, MAX_HALVINGS);
        let _ = process_noise(&a, &qc, 3600.0);
    }
}
