//! Parameters as the optimizer sees them: every physical value maps to an
//! unbounded free coordinate, by a logit of the logarithm for positive ones
//! spanning decades (`R`, `C`) and a logit for bounded ones (`Aw`, noise
//! intensities), so the search never leaves the bounds. (A plain log once
//! let a collapsed heater node run to `Rih` 1e-12 K/W and `Ch Rih` 1e-10 s,
//! where the discretization's rounding, not the data, raised `ln L` by 1.5:
//! docs/benchmarks/2026-12-16.md, "Nested warm starts".)

use serde::{Deserialize, Serialize};

/// The map between a parameter's value and its free coordinate `eta`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Transform {
    /// `ln value = ln lower + S / (1 + exp(-4 eta / S))`, `S = ln(upper / lower)`:
    /// positive, strictly inside the bounds, and between them `eta` moves
    /// `ln value` one for one (the slope is 1 at the middle), as a plain log did.
    Log,
    /// `value = lower + (upper - lower) / (1 + exp(-eta))`: strictly inside the bounds.
    Logit,
    /// `value = eta`: unconstrained, such as an initial temperature.
    None,
}

/// One parameter: its name, bounds, transform, the range initial guesses are
/// drawn from, and whether it is held fixed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParamSpec {
    /// Its name in model.json and reports (`Ria`, `Ci`, `sigma_i`, `x0_Ti`).
    pub name: String,
    /// Lower bound, SI units (K/W, J/K, m2, K/sqrt(s), degC).
    pub lower: f64,
    /// Upper bound, same units.
    pub upper: f64,
    /// How the estimator's free coordinate maps onto the bounded value.
    pub transform: Transform,
    /// Initial guesses are drawn between these two values (log-uniformly for `Log`).
    pub start_range: (f64, f64),
    /// A value the estimator must not change.
    pub fixed: Option<f64>,
}

/// How close to a bound, as a share of the range (or of the log range), counts as "at" it.
const AT_BOUND: f64 = 1e-3;

impl ParamSpec {
    /// The free coordinate `eta` of `value` (the inverse of [`ParamSpec::from_free`]).
    pub fn to_free(&self, value: f64) -> f64 {
        match self.transform {
            Transform::Log => logit(self.log_share(value)) * self.log_span() / 4.0,
            Transform::Logit => {
                let z =
                    ((value - self.lower) / (self.upper - self.lower)).clamp(1e-12, 1.0 - 1e-12);
                logit(z)
            }
            Transform::None => value,
        }
    }

    /// The parameter's value at free coordinate `eta`, inside the bounds.
    pub fn from_free(&self, eta: f64) -> f64 {
        match self.transform {
            Transform::Log => {
                (self.lower.ln() + self.log_span() * sigmoid(self.log_rate(eta))).exp()
            }
            Transform::Logit => self.lower + (self.upper - self.lower) * sigmoid(eta),
            Transform::None => eta,
        }
    }

    /// `ln(upper / lower)`: the decades a `Log` parameter spans, in nepers.
    fn log_span(&self) -> f64 {
        (self.upper / self.lower).ln()
    }

    /// The logit's argument of a `Log` parameter: `eta` scaled so that the
    /// slope of `ln value` is 1 at the middle of the bounds.
    fn log_rate(&self, eta: f64) -> f64 {
        4.0 * eta / self.log_span()
    }

    /// Where `value` lies between the bounds on a log scale, 0 to 1 (strictly inside).
    fn log_share(&self, value: f64) -> f64 {
        ((value.ln() - self.lower.ln()) / self.log_span()).clamp(1e-12, 1.0 - 1e-12)
    }

    /// `d value / d eta`.
    pub fn slope(&self, eta: f64) -> f64 {
        match self.transform {
            Transform::Log => {
                let s = sigmoid(self.log_rate(eta));
                self.from_free(eta) * 4.0 * s * (1.0 - s)
            }
            Transform::Logit => {
                let s = sigmoid(eta);
                (self.upper - self.lower) * s * (1.0 - s)
            }
            Transform::None => 1.0,
        }
    }

    /// Whether an estimate sits at a bound (within [`AT_BOUND`] of its range).
    pub fn at_bound(&self, value: f64) -> bool {
        match self.transform {
            Transform::Log => {
                let span = (self.upper / self.lower).ln();
                value.ln() < self.lower.ln() + AT_BOUND * span
                    || value.ln() > self.upper.ln() - AT_BOUND * span
            }
            Transform::Logit => {
                let z = (value - self.lower) / (self.upper - self.lower);
                !(AT_BOUND..=1.0 - AT_BOUND).contains(&z)
            }
            Transform::None => value < self.lower || value > self.upper,
        }
    }

    /// The free coordinate at share `q` in [0, 1] of the start range.
    pub fn start_at(&self, q: f64) -> f64 {
        let (a, b) = self.start_range;
        match self.transform {
            Transform::Log => self.to_free((a.ln() + q * (b.ln() - a.ln())).exp()),
            _ => self.to_free(a + q * (b - a)),
        }
    }
}

fn sigmoid(x: f64) -> f64 {
    1.0 / (1.0 + (-x).exp())
}

fn logit(z: f64) -> f64 {
    (z / (1.0 - z)).ln()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn spec(transform: Transform) -> ParamSpec {
        ParamSpec {
            name: "p".into(),
            lower: 0.5,
            upper: 4.0,
            transform,
            start_range: (1.0, 2.0),
            fixed: None,
        }
    }

    #[test]
    fn transforms_round_trip_and_their_slopes_are_derivatives() {
        for t in [Transform::Log, Transform::Logit, Transform::None] {
            let s = spec(t);
            for v in [0.7, 1.3, 3.9] {
                let eta = s.to_free(v);
                assert_relative_eq!(s.from_free(eta), v, max_relative = 1e-12);
                let h = 1e-6;
                let fd = (s.from_free(eta + h) - s.from_free(eta - h)) / (2.0 * h);
                assert_relative_eq!(s.slope(eta), fd, max_relative = 1e-7);
            }
        }
    }

    #[test]
    fn logit_flags_values_near_its_bounds() {
        let s = spec(Transform::Logit);
        assert!(s.at_bound(0.5 + 1e-5));
        assert!(s.at_bound(4.0 - 1e-5));
        assert!(!s.at_bound(2.0));
    }

    /// No free coordinate takes an `R` or `C` outside its bounds: the plain
    /// log this replaced reached `Rih` 1e-12 K/W below a bound of 6e-6.
    #[test]
    fn log_stays_inside_its_bounds() {
        let s = spec(Transform::Log);
        for eta in [-1e4, -40.0, -5.0, 0.0, 5.0, 40.0, 1e4] {
            let v = s.from_free(eta);
            assert!((0.5..=4.0).contains(&v), "eta {eta}: {v}");
        }
        assert_relative_eq!(
            s.from_free(0.0),
            (0.5f64 * 4.0).sqrt(),
            max_relative = 1e-12
        );
        assert!(s.at_bound(s.from_free(-100.0)) && s.at_bound(s.from_free(100.0)));
        // One for one in the middle, as the plain log: d ln value / d eta = 1.
        assert_relative_eq!(s.slope(0.0) / s.from_free(0.0), 1.0, max_relative = 1e-12);
        assert!(!s.at_bound(1.3));
    }
}
