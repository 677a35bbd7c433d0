//! How far inside the comfort bounds the plan aims: a fixed distance, or
//! chance constraints, where each zone's bound holds with a given
//! probability under the model's own uncertainty. The observer's covariance
//! P is propagated over the horizon (`P_{k+1} = A P_k A' + Q`), and the
//! margin of output o at step k is `z_alpha sigma_ok`, with `sigma_ok^2 =
//! (C P_k C')_oo` and `z_alpha` the standard normal quantile of the
//! probability. The measurement noise R does not enter: comfort is scored on
//! the air temperature, not on the sensor's reading of it.

use nalgebra::DMatrix;

/// The margin rule.
#[derive(Debug, Clone)]
pub enum Margin {
    /// The same distance inside every bound, K.
    Fixed(f64),
    Chance(ChanceConstraint),
}

impl Default for Margin {
    fn default() -> Self {
        Margin::Fixed(0.0)
    }
}

/// The model over one control step and its process noise, with the
/// probability each bound is to hold.
#[derive(Debug, Clone)]
pub struct ChanceConstraint {
    pub probability: f64,
    pub a: DMatrix<f64>,
    pub c: DMatrix<f64>,
    /// Process noise covariance over one step, K^2.
    pub q: DMatrix<f64>,
}

impl Margin {
    /// The margin of each output (rows) at the end of each of `n` steps
    /// (columns), from the state covariance `p` now, K.
    pub fn over(&self, p: &DMatrix<f64>, ny: usize, n: usize) -> DMatrix<f64> {
        match self {
            Margin::Fixed(m) => DMatrix::from_element(ny, n, *m),
            Margin::Chance(c) => c.margins(p, n),
        }
    }
}

impl ChanceConstraint {
    /// `z_alpha sigma` for `y_1 .. y_n`.
    pub fn margins(&self, p: &DMatrix<f64>, n: usize) -> DMatrix<f64> {
        let z = normal_quantile(self.probability);
        let mut out = DMatrix::zeros(self.c.nrows(), n);
        let mut pk = p.clone();
        for k in 0..n {
            pk = &self.a * &pk * self.a.transpose() + &self.q;
            let cp = &self.c * &pk;
            for o in 0..self.c.nrows() {
                let var = cp.row(o).dot(&self.c.row(o));
                out[(o, k)] = z * var.max(0.0).sqrt();
            }
        }
        out
    }
}

/// The standard normal quantile, by bisection on `Phi(z) = erfc(-z / sqrt 2) / 2`
/// (libm's erfc is exact to a few ulp): 1e-12 K is far below any margin.
pub fn normal_quantile(p: f64) -> f64 {
    let phi = |z: f64| 0.5 * libm::erfc(-z / std::f64::consts::SQRT_2);
    let (mut lo, mut hi) = (-40.0_f64, 40.0_f64);
    while hi - lo > 1e-12 {
        let mid = 0.5 * (lo + hi);
        if phi(mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Published values of the standard normal quantile (Abramowitz and
    /// Stegun, table 26.5).
    #[test]
    fn quantiles_match_the_tables() {
        assert_relative_eq!(normal_quantile(0.9), 1.281_551_565_5, epsilon = 1e-9);
        assert_relative_eq!(normal_quantile(0.95), 1.644_853_626_9, epsilon = 1e-9);
        assert_relative_eq!(normal_quantile(0.99), 2.326_347_874_0, epsilon = 1e-9);
        assert_relative_eq!(normal_quantile(0.5), 0.0, epsilon = 1e-9);
    }

    /// A random walk x+ = x + w, var w = q, from var p0: var x_k = p0 + k q.
    #[test]
    fn a_random_walk_widens_the_margin_as_the_square_root_of_time() {
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        let c = ChanceConstraint {
            probability: 0.95,
            a: m(1.0),
            c: m(1.0),
            q: m(0.01),
        };
        let margins = c.margins(&m(0.02), 3);
        for k in 0..3 {
            let sigma = (0.02 + (k + 1) as f64 * 0.01_f64).sqrt();
            assert_relative_eq!(margins[(0, k)], 1.644_853_626_9 * sigma, epsilon = 1e-9);
        }
    }
}
