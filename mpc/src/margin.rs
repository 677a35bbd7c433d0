//! How far inside the comfort bounds the plan aims: a fixed distance, or
//! chance constraints, where each zone's bound holds with a given
//! probability under the model's own uncertainty. The observer's covariance
//! P is propagated over the horizon (`P_{k+1} = A P_k A' + Q`), and the
//! margin of output o at step k is `z_alpha sigma_ok`, with `sigma_ok^2 =
//! (C P_k C')_oo` and `z_alpha` the standard normal quantile of the
//! probability. The measurement noise R does not enter: comfort is scored on
//! the air temperature, not on the sensor's reading of it.
//!
//! Only P changes between steps, so the propagation is split once:
//! `P_k = A^k P A'^k + S_k`, `S_k = sum_{i<k} A^i Q A'^i`; a step then costs
//! one quadratic form per output and k over the nonzeros of `C A^k`'s row
//! (a zone's own states in a decoupled aggregate), not products of full matrices.

use nalgebra::DMatrix;

/// The margin rule.
#[derive(Debug, Clone)]
pub enum Margin {
    /// The same distance inside every bound, K.
    Fixed(f64),
    /// Chance constraints from the observer's covariance.
    Chance(ChanceConstraint),
}

impl Default for Margin {
    fn default() -> Self {
        Margin::Fixed(0.0)
    }
}

/// The probability each bound is to hold, with the model over one control
/// step and its process noise, prepared for a horizon.
#[derive(Debug, Clone)]
pub struct ChanceConstraint {
    /// The probability each bound is to hold (0.5 to 1).
    pub probability: f64,
    z: f64,
    /// The nonzeros of each row of `C A^k`, k = 1..=n (index k ny + o):
    /// a decoupled zone's margin then costs its own few states only.
    ca: Vec<(Vec<usize>, Vec<f64>)>,
    /// `diag(C S_k C')` per output (rows), k = 1..=n (columns).
    noise: DMatrix<f64>,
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
    /// For `n` steps of `x+ = a x + w`, `y = c x`, `cov w = q` (K^2 per step).
    pub fn new(
        probability: f64,
        a: &DMatrix<f64>,
        c: &DMatrix<f64>,
        q: &DMatrix<f64>,
        n: usize,
    ) -> Self {
        let ny = c.nrows();
        let (mut ca, mut noise) = (Vec::with_capacity(n * ny), DMatrix::zeros(ny, n));
        let (mut cak, mut s) = (c.clone(), DMatrix::zeros(a.nrows(), a.nrows()));
        for k in 0..n {
            s = a * &s * a.transpose() + q;
            cak = &cak * a;
            let cs = c * &s;
            for o in 0..ny {
                noise[(o, k)] = cs.row(o).dot(&c.row(o));
            }
            for o in 0..ny {
                let row = cak.row(o);
                let nz: Vec<usize> = (0..row.len()).filter(|&j| row[j] != 0.0).collect();
                ca.push((nz.clone(), nz.iter().map(|&j| row[j]).collect()));
            }
        }
        Self {
            probability,
            z: normal_quantile(probability),
            ca,
            noise,
        }
    }

    /// `z_alpha sigma` for `y_1 .. y_n` (at most the horizon it was made for).
    pub fn margins(&self, p: &DMatrix<f64>, n: usize) -> DMatrix<f64> {
        let ny = self.noise.nrows();
        let mut out = DMatrix::zeros(ny, n);
        for k in 0..n.min(self.noise.ncols()) {
            for o in 0..ny {
                let (index, value) = &self.ca[k * ny + o];
                let mut var = self.noise[(o, k)];
                for (&i, vi) in index.iter().zip(value) {
                    let pv: f64 = index.iter().zip(value).map(|(&j, vj)| p[(i, j)] * vj).sum();
                    var += vi * pv;
                }
                out[(o, k)] = self.z * var.max(0.0).sqrt();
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
        let c = ChanceConstraint::new(0.95, &m(1.0), &m(1.0), &m(0.01), 3);
        let margins = c.margins(&m(0.02), 3);
        for k in 0..3 {
            let sigma = (0.02 + (k + 1) as f64 * 0.01_f64).sqrt();
            assert_relative_eq!(margins[(0, k)], 1.644_853_626_9 * sigma, epsilon = 1e-9);
        }
    }

    /// The split propagation against the plain recursion P+ = A P A' + Q, on
    /// a coupled three-state model with two outputs.
    #[test]
    fn the_split_propagation_is_the_recursion() {
        let a = DMatrix::from_row_slice(3, 3, &[0.8, 0.1, 0.0, 0.05, 0.9, 0.03, 0.0, 0.2, 0.7]);
        let c = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
        let q =
            DMatrix::from_row_slice(3, 3, &[0.02, 0.001, 0.0, 0.001, 0.01, 0.0, 0.0, 0.0, 0.005]);
        let p0 = DMatrix::from_row_slice(3, 3, &[0.3, 0.05, 0.01, 0.05, 0.2, 0.0, 0.01, 0.0, 0.1]);
        let margins = ChanceConstraint::new(0.9, &a, &c, &q, 6).margins(&p0, 6);
        let mut p = p0;
        for k in 0..6 {
            p = &a * &p * a.transpose() + &q;
            let y = &c * &p * c.transpose();
            for o in 0..2 {
                let want = normal_quantile(0.9) * y[(o, o)].sqrt();
                assert_relative_eq!(margins[(o, k)], want, max_relative = 1e-12);
            }
        }
    }
}
