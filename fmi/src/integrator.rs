//! A stiff variable-step integrator for model-exchange FMUs: TR-BDF2
//! (Bank et al. 1985; step control after Hosea and Shampine 1996), an
//! L-stable one-step method whose two implicit stages share one iteration
//! matrix. One-step matters here: an FMU's events and input changes restart
//! the integration many times a day, and a one-step method restarts at full
//! order with no history to rebuild.
//!
//! Our own rather than diffsol (the kept Rust stiff solver): diffsol 0.19
//! needs nalgebra 0.35 while argmin-math pins 0.34, so it would bring a
//! second nalgebra and about a hundred more crates for what is two hundred
//! lines here, and the FMI event protocol wraps the steps anyway.
//!
//! The solver is written over [`Ode`]; it stops at the first step whose
//! event indicators changed sign, with the crossing located on the step's
//! cubic Hermite interpolant.

use nalgebra::{DMatrix, DVector};

use std::sync::Arc;

use crate::jacobian::{Factor, Jacobian, Sparsity};

/// What the integrator needs of a system `x' = f(t, x)` with event indicators.
pub trait Ode {
    /// Why the system cannot be evaluated.
    type Error;
    /// The derivatives `dx = f(t, x)`.
    fn derivatives(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), Self::Error>;
    /// The event indicators at (t, x); none when the system has none.
    fn indicators(&mut self, t: f64, x: &[f64], z: &mut [f64]) -> Result<(), Self::Error>;
}

/// Tolerances and limits, with documented defaults.
#[derive(Debug, Clone)]
pub struct Settings {
    /// Relative tolerance (default 1e-6).
    pub rtol: f64,
    /// Absolute tolerance per state (default `rtol` times the state's nominal value).
    pub atol: Vec<f64>,
    /// The smallest step before giving up, relative to the time (default 1e-12).
    pub min_step: f64,
    /// Which Jacobian entries may be nonzero (default: all, a dense Jacobian).
    pub sparsity: Option<Arc<Sparsity>>,
}

impl Settings {
    /// `rtol`, and absolute tolerances from each state's nominal value.
    pub fn new(rtol: f64, nominals: &[f64]) -> Self {
        Self {
            rtol,
            atol: nominals.iter().map(|n| rtol * n.abs().max(1e-10)).collect(),
            min_step: 1e-12,
            sparsity: None,
        }
    }
}

/// Work done so far, as `solve_ivp` reports it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Statistics {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Evaluations of the derivatives.
    pub derivative_calls: usize,
    /// Jacobians computed (by finite differences).
    pub jacobians: usize,
    /// LU factorizations of the iteration matrix.
    pub factorizations: usize,
}

/// Why [`TrBdf2::advance`] returned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stop {
    /// `x` is the state at the requested time.
    Reached,
    /// An event indicator changed sign; `x` is the state just after the
    /// crossing at `t`. [`TrBdf2::restart`] there before going on.
    StateEvent {
        /// The crossing's time, s.
        t: f64,
    },
    /// A step ended; the caller may check for step events and continue.
    Step,
}

/// Why the integrator stopped short.
#[derive(Debug, Clone, PartialEq)]
pub enum IntegratorError<E> {
    /// The system failed (its derivatives or event indicators).
    System(E),
    /// The step fell below [`Settings::min_step`]: the system is not smooth enough or diverges.
    StepTooSmall {
        /// The time it got to, s.
        t: f64,
        /// The step it would have needed, s.
        h: f64,
    },
}

const GAMMA: f64 = 2.0 - std::f64::consts::SQRT_2;
/// Both stages' implicit coefficient: gamma / 2.
const D: f64 = GAMMA / 2.0;

/// The TR-BDF2 integrator (trapezoidal stage, then BDF2), L-stable, with event location.
pub struct TrBdf2 {
    settings: Settings,
    /// The time the state is at, s.
    pub t: f64,
    /// The state.
    pub x: DVector<f64>,
    f: DVector<f64>,
    z: Vec<f64>,
    h: f64,
    jacobian: Option<Jacobian>,
    /// The LU of I - d h J, with the h it was made for.
    lu: Option<(f64, Option<Factor>)>,
    /// The work done so far.
    pub statistics: Statistics,
}

impl TrBdf2 {
    /// Starts at (t, x); the first step is chosen from the derivatives there.
    pub fn new<S: Ode>(
        system: &mut S,
        settings: Settings,
        t: f64,
        x: &[f64],
        indicators: usize,
    ) -> Result<Self, IntegratorError<S::Error>> {
        let mut me = Self {
            settings,
            t,
            x: DVector::from_column_slice(x),
            f: DVector::zeros(x.len()),
            z: vec![0.0; indicators],
            h: 0.0,
            jacobian: None,
            lu: None,
            statistics: Statistics::default(),
        };
        me.restart(system, t, x)?;
        Ok(me)
    }

    /// New tolerances (an FMU's nominal values changed at an event).
    pub fn set_tolerances(&mut self, settings: Settings) {
        self.settings = settings;
    }

    /// Starts again from (t, x) after a discontinuity of the state or the
    /// dynamics (an event): the step from the derivatives there, no larger
    /// than the last; the Jacobian is kept until it fails.
    pub fn restart<S: Ode>(
        &mut self,
        system: &mut S,
        t: f64,
        x: &[f64],
    ) -> Result<(), IntegratorError<S::Error>> {
        self.t = t;
        self.x.copy_from_slice(x);
        self.resume(system)?;
        // After Hairer, Norsett and Wanner: 1 % of the state's time scale
        // x / x' (in tolerance units); a state at rest does not limit the
        // step, and one near zero is moved by a hundredth of its tolerance.
        let (size, rate) = (
            self.norm(&self.x, &self.x, &self.x),
            self.norm(&self.f, &self.x, &self.x),
        );
        let guess = if rate < 1e-5 {
            f64::INFINITY
        } else {
            0.01 * size.max(1.0) / rate
        };
        self.h = if self.h > 0.0 {
            self.h.min(guess)
        } else {
            guess
        };
        Ok(())
    }

    /// Goes on from the current state after the inputs changed: a kink in
    /// the solution, not a jump, so the step is kept (the error control
    /// shrinks it where the kink needs it); the derivatives and indicators
    /// are evaluated again.
    pub fn resume<S: Ode>(&mut self, system: &mut S) -> Result<(), IntegratorError<S::Error>> {
        let x = self.x.clone();
        self.f = self.eval(system, self.t, &x)?;
        system
            .indicators(self.t, x.as_slice(), &mut self.z)
            .map_err(IntegratorError::System)
    }

    /// Integrates towards `t_end`, returning after one accepted step.
    pub fn step<S: Ode>(
        &mut self,
        system: &mut S,
        t_end: f64,
    ) -> Result<Stop, IntegratorError<S::Error>> {
        let remaining = t_end - self.t;
        if remaining <= self.settings.min_step * self.t.abs().max(1.0) {
            return Ok(Stop::Reached);
        }
        loop {
            // The rest of the way in equal steps no longer than h: the same
            // step (and factorization) to the end, and across communication
            // steps of one length, rather than a clipped last step each time.
            let pieces = (remaining / self.h - 1e-9).ceil().max(1.0);
            let last = pieces == 1.0;
            let h = remaining / pieces;
            if h < self.settings.min_step * self.t.abs().max(1.0) {
                return Err(IntegratorError::StepTooSmall { t: self.t, h });
            }
            match self.attempt(system, h)? {
                Attempt::Accepted { x, f, error } => {
                    let t0 = self.t;
                    // The step's start, kept for the crossing search.
                    let (x0, f0) = (
                        std::mem::replace(&mut self.x, x),
                        std::mem::replace(&mut self.f, f),
                    );
                    self.t = if last { t_end } else { t0 + h };
                    self.statistics.steps += 1;
                    // A last step clipped to t_end says little about the next one.
                    let next = next_step(h, error);
                    self.h = if last { self.h.max(next) } else { next };
                    if let Some(t) = self.crossing(system, t0, &x0, &f0, h)? {
                        return Ok(Stop::StateEvent { t });
                    }
                    return Ok(if last { Stop::Reached } else { Stop::Step });
                }
                Attempt::Rejected { factor } => {
                    self.statistics.rejected += 1;
                    self.h = h * factor;
                }
            }
        }
    }

    fn eval<S: Ode>(
        &mut self,
        system: &mut S,
        t: f64,
        x: &DVector<f64>,
    ) -> Result<DVector<f64>, IntegratorError<S::Error>> {
        let mut dx = DVector::zeros(x.len());
        system
            .derivatives(t, x.as_slice(), dx.as_mut_slice())
            .map_err(IntegratorError::System)?;
        self.statistics.derivative_calls += 1;
        Ok(dx)
    }

    /// Forward differences: one derivative call per column, or per group of
    /// columns that share no row when the sparsity is known.
    fn make_jacobian<S: Ode>(&mut self, system: &mut S) -> Result<(), IntegratorError<S::Error>> {
        let n = self.x.len();
        let delta = |me: &Self, c: usize| {
            f64::EPSILON.sqrt() * me.x[c].abs().max(me.settings.atol[c] / me.settings.rtol)
        };
        let mut xp = self.x.clone();
        let jacobian = match self.settings.sparsity.clone() {
            None => {
                let mut j = DMatrix::zeros(n, n);
                for c in 0..n {
                    let d = delta(self, c);
                    xp[c] = self.x[c] + d;
                    let fp = self.eval(system, self.t, &xp)?;
                    j.set_column(c, &((fp - &self.f) / d));
                    xp[c] = self.x[c];
                }
                Jacobian::Dense(j)
            }
            Some(pattern) => {
                let mut entries = Vec::new();
                for group in &pattern.groups {
                    for &c in group {
                        xp[c] = self.x[c] + delta(self, c);
                    }
                    let fp = self.eval(system, self.t, &xp)?;
                    for &c in group {
                        let d = xp[c] - self.x[c];
                        for &r in &pattern.columns[c] {
                            entries.push((r, c, (fp[r] - self.f[r]) / d));
                        }
                        xp[c] = self.x[c];
                    }
                }
                Jacobian::Sparse { n, entries }
            }
        };
        self.statistics.jacobians += 1;
        self.jacobian = Some(jacobian);
        self.lu = None;
        Ok(())
    }

    fn factorize(&mut self, h: f64) {
        if matches!(&self.lu, Some((hl, _)) if *hl == h) {
            return;
        }
        let j = self
            .jacobian
            .as_ref()
            .expect("a Jacobian before a factorization");
        self.lu = Some((h, j.factor(D * h)));
        self.statistics.factorizations += 1;
    }

    fn solve(&self, b: &DVector<f64>) -> Option<DVector<f64>> {
        self.lu.as_ref()?.1.as_ref()?.solve(b)
    }

    /// One TR-BDF2 step of size h: the trapezoidal stage to t + gamma h,
    /// the BDF2 stage to t + h, and the error against the third-order
    /// quadrature of the three stage derivatives.
    fn attempt<S: Ode>(
        &mut self,
        system: &mut S,
        h: f64,
    ) -> Result<Attempt, IntegratorError<S::Error>> {
        let fresh_jacobian = self.jacobian.is_none();
        if fresh_jacobian {
            self.make_jacobian(system)?;
        }
        self.factorize(h);
        let (t, x0, f0) = (self.t, self.x.clone(), self.f.clone());
        // Stage 1: z - d h f(z) = x0 + d h f0.
        let rhs1 = &x0 + &f0 * (D * h);
        let guess1 = &x0 + &f0 * (GAMMA * h);
        let Some((z, fz)) = self.newton(system, t + GAMMA * h, h, rhs1, guess1)? else {
            return self.newton_failed(system, fresh_jacobian);
        };
        // Stage 2: x1 - d h f(x1) = wz z + wx x0.
        let wz = 1.0 / (GAMMA * (2.0 - GAMMA));
        let wx = -(1.0 - GAMMA).powi(2) / (GAMMA * (2.0 - GAMMA));
        let rhs2 = &z * wz + &x0 * wx;
        let guess2 = &rhs2 + &fz * (D * h);
        let Some((x1, f1)) = self.newton(system, t + h, h, rhs2, guess2)? else {
            return self.newton_failed(system, fresh_jacobian);
        };
        let (w0, w1, w2) = (
            0.5 - 1.0 / (6.0 * GAMMA),
            1.0 / (6.0 * GAMMA * (1.0 - GAMMA)),
            (1.0 / 3.0 - GAMMA / 2.0) / (1.0 - GAMMA),
        );
        let third = &x0 + (&f0 * w0 + &fz * w1 + &f1 * w2) * h;
        // Filtered through (I - d h J)^-1 so that stiff components, which the
        // L-stable method damps, do not drive the step down (Shampine).
        let raw = third - &x1;
        let estimate = self.solve(&raw).unwrap_or(raw);
        let error = self.norm(&estimate, &x0, &x1);
        if error <= 1.0 {
            Ok(Attempt::Accepted {
                x: x1,
                f: f1,
                error,
            })
        } else {
            Ok(Attempt::Rejected {
                factor: (0.9 * error.powf(-1.0 / 3.0)).clamp(0.1, 0.5),
            })
        }
    }

    /// A failed Newton iteration: a fresh Jacobian if ours was old, else a smaller step.
    fn newton_failed<S: Ode>(
        &mut self,
        system: &mut S,
        fresh: bool,
    ) -> Result<Attempt, IntegratorError<S::Error>> {
        if fresh {
            Ok(Attempt::Rejected { factor: 0.25 })
        } else {
            self.make_jacobian(system)?;
            Ok(Attempt::Rejected { factor: 1.0 })
        }
    }

    /// Simplified Newton on y - d h f(t, y) = rhs with the factored matrix.
    fn newton<S: Ode>(
        &mut self,
        system: &mut S,
        t: f64,
        h: f64,
        rhs: DVector<f64>,
        mut y: DVector<f64>,
    ) -> Result<Option<Solved>, IntegratorError<S::Error>> {
        let mut previous = f64::INFINITY;
        for _ in 0..6 {
            let fy = self.eval(system, t, &y)?;
            let residual = &y - &fy * (D * h) - &rhs;
            let Some(delta) = self.solve(&residual) else {
                return Ok(None);
            };
            y -= &delta;
            let size = self.norm(&delta, &y, &y);
            if !size.is_finite() || size > 2.0 * previous {
                return Ok(None);
            }
            if size < 0.01 {
                let fy = self.eval(system, t, &y)?;
                return Ok(Some((y, fy)));
            }
            previous = size;
        }
        Ok(None)
    }

    /// Root-mean-square of v in units of the tolerance at the larger of a and b.
    fn norm(&self, v: &DVector<f64>, a: &DVector<f64>, b: &DVector<f64>) -> f64 {
        let n = v.len().max(1) as f64;
        let sum: f64 = (0..v.len())
            .map(|i| {
                let scale = self.settings.atol[i] + self.settings.rtol * a[i].abs().max(b[i].abs());
                (v[i] / scale).powi(2)
            })
            .sum();
        (sum / n).sqrt()
    }

    /// Where in the last step (from t0, x0, f0 over h) an indicator changed
    /// sign; on a crossing the state is moved back to just after it.
    fn crossing<S: Ode>(
        &mut self,
        system: &mut S,
        t0: f64,
        x0: &DVector<f64>,
        f0: &DVector<f64>,
        h: f64,
    ) -> Result<Option<f64>, IntegratorError<S::Error>> {
        if self.z.is_empty() {
            return Ok(None);
        }
        let before = self.z.clone();
        let mut after = vec![0.0; before.len()];
        system
            .indicators(self.t, self.x.as_slice(), &mut after)
            .map_err(IntegratorError::System)?;
        let changed = |z: &[f64]| before.iter().zip(z).any(|(a, b)| (*a > 0.0) != (*b > 0.0));
        if !changed(&after) {
            self.z = after;
            return Ok(None);
        }
        let (t1, x1, f1) = (self.t, self.x.clone(), self.f.clone());
        let at = |s: f64| hermite(x0, f0, &x1, &f1, h, s);
        // Bisection on the interpolant: keep (lo, hi] with the change in hi.
        let (mut lo, mut hi) = (0.0, 1.0);
        let mut z = vec![0.0; before.len()];
        while (hi - lo) * h > 1e-9 * t1.abs().max(1.0) && hi - lo > 1e-15 {
            let mid = 0.5 * (lo + hi);
            system
                .indicators(t0 + mid * h, at(mid).as_slice(), &mut z)
                .map_err(IntegratorError::System)?;
            if changed(&z) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let t = if hi == 1.0 { t1 } else { t0 + hi * h };
        let x = at(hi);
        self.t = t;
        self.x = x;
        Ok(Some(t))
    }
}

/// A converged stage: its state and derivative.
type Solved = (DVector<f64>, DVector<f64>);

enum Attempt {
    Accepted {
        x: DVector<f64>,
        f: DVector<f64>,
        error: f64,
    },
    Rejected {
        factor: f64,
    },
}

/// The next step from the error of this one (order 2, so the local error goes as h^3).
fn next_step(h: f64, error: f64) -> f64 {
    let factor = if error == 0.0 {
        5.0
    } else {
        (0.9 * error.powf(-1.0 / 3.0)).clamp(0.2, 5.0)
    };
    // Small changes are not worth a new factorization.
    if (1.0..1.5).contains(&factor) {
        h
    } else {
        h * factor
    }
}

/// The cubic Hermite interpolant at s in [0, 1] of a step of size h.
fn hermite(
    x0: &DVector<f64>,
    f0: &DVector<f64>,
    x1: &DVector<f64>,
    f1: &DVector<f64>,
    h: f64,
    s: f64,
) -> DVector<f64> {
    let (s2, s3) = (s * s, s * s * s);
    let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
    let h10 = s3 - 2.0 * s2 + s;
    let h01 = -2.0 * s3 + 3.0 * s2;
    let h11 = s3 - s2;
    x0 * h00 + f0 * (h10 * h) + x1 * h01 + f1 * (h11 * h)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// x' = A x + b with constant A, b: the exact solution by the matrix exponential.
    struct Linear {
        a: DMatrix<f64>,
        b: DVector<f64>,
        /// Indicator: x[0] - threshold.
        threshold: Option<f64>,
    }

    impl Ode for Linear {
        type Error = ();
        fn derivatives(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), ()> {
            let v = &self.a * DVector::from_column_slice(x) + &self.b;
            dx.copy_from_slice(v.as_slice());
            Ok(())
        }
        fn indicators(&mut self, _t: f64, x: &[f64], z: &mut [f64]) -> Result<(), ()> {
            if let Some(c) = self.threshold {
                z[0] = x[0] - c;
            }
            Ok(())
        }
    }

    fn exact(s: &Linear, x0: &DVector<f64>, t: f64) -> DVector<f64> {
        // x(t) = e^{At} x0 + A^-1 (e^{At} - I) b
        let e = (&s.a * t).exp();
        let n = s.a.nrows();
        &e * x0
            + s.a
                .clone()
                .lu()
                .solve(&((&e - DMatrix::identity(n, n)) * &s.b))
                .unwrap()
    }

    fn run(s: &mut Linear, x0: &[f64], t_end: f64, rtol: f64) -> TrBdf2 {
        let settings = Settings::new(rtol, &vec![1.0; x0.len()]);
        let mut i = TrBdf2::new(s, settings, 0.0, x0, 0).unwrap();
        while i.step(s, t_end).unwrap() != Stop::Reached {}
        i
    }

    #[test]
    fn a_stiff_two_node_wall_is_exact_to_the_tolerance_in_few_steps() {
        // Air (1 kJ/K) against a wall (10 MJ/K) through 1 mK/W, the wall to
        // outside through 10 mK/W: time constants of about 1 s and 28 h.
        let (c1, c2, r1, r2, ta, q) = (1e3, 1e7, 1e-3, 1e-2, 0.0, 500.0);
        let mut s = Linear {
            a: DMatrix::from_row_slice(
                2,
                2,
                &[
                    -1.0 / (r1 * c1),
                    1.0 / (r1 * c1),
                    1.0 / (r1 * c2),
                    -1.0 / (r1 * c2) - 1.0 / (r2 * c2),
                ],
            ),
            b: DVector::from_column_slice(&[q / c1, ta / (r2 * c2)]),
            threshold: None,
        };
        let x0 = [20.0, 15.0];
        let day = 86_400.0;
        let i = run(&mut s, &x0, day, 1e-6);
        let truth = exact(&s, &DVector::from_column_slice(&x0), day);
        let error = (&i.x - &truth).amax();
        assert!(error < 1e-3, "error {error} K, {:?}", i.statistics);
        // An explicit method would need about 86 400 / (2 x 1 s) = 43 200 steps.
        assert!(i.statistics.steps < 400, "{:?}", i.statistics);
    }

    #[test]
    fn the_error_falls_with_the_tolerance_as_an_order_2_method_should() {
        let mut s = Linear {
            a: DMatrix::from_row_slice(1, 1, &[-1.0 / 3600.0]),
            b: DVector::from_column_slice(&[5.0 / 3600.0]),
            threshold: None,
        };
        let truth = exact(&s, &DVector::from_column_slice(&[20.0]), 7200.0)[0];
        let mut e = |rtol| (run(&mut s, &[20.0], 7200.0, rtol).x[0] - truth).abs();
        let (coarse, fine) = (e(1e-4) / truth, e(1e-7) / truth);
        // Error-per-step control of an order-2 method: the global error goes
        // as the tolerance to the power 2/3, so 1000x less tolerance gives
        // about 100x less error.
        assert!(
            coarse < 10.0 * 1e-4 && fine < 10.0 * 1e-6,
            "{coarse} {fine}"
        );
        let slope = (coarse / fine).log10() / 3.0;
        assert!(
            (0.55..1.05).contains(&slope),
            "{coarse} {fine}: slope {slope}"
        );
    }

    #[test]
    fn a_crossing_is_located_on_the_interpolant() {
        // T' = (5 - T) / 3600 from 20 degC crosses 10 degC at 3600 ln(15 / 5) s.
        let mut s = Linear {
            a: DMatrix::from_row_slice(1, 1, &[-1.0 / 3600.0]),
            b: DVector::from_column_slice(&[5.0 / 3600.0]),
            threshold: Some(10.0),
        };
        let settings = Settings::new(1e-8, &[1.0]);
        let mut i = TrBdf2::new(&mut s, settings, 0.0, &[20.0], 1).unwrap();
        let t = loop {
            match i.step(&mut s, 1e5).unwrap() {
                Stop::StateEvent { t } => break t,
                Stop::Reached => panic!("no crossing found"),
                Stop::Step => {}
            }
        };
        let truth = 3600.0 * 3.0f64.ln();
        // The interpolant's error (order 3 over steps of minutes) dominates.
        assert!((t - truth).abs() < 0.05, "{t} vs {truth}");
        assert!(i.x[0] <= 10.0 && i.x[0] > 10.0 - 1e-6, "{}", i.x[0]);
    }
}
