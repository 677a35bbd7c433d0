//! BOPTEST's forecast uncertainty: the error models of its forecaster
//! (IBPSA Project 1, `forecast/error_emulator.py` with the levels of
//! `forecast/forecast_uncertainty_params.json`), for `PUT /scenario` with
//! `temperature_uncertainty` / `solar_uncertainty` of `low`, `medium` or
//! `high` and a `seed`.
//!
//! Both errors are drawn at the hours of the horizon, from the hour the
//! forecast is asked in: the dry-bulb error as an AR(1) with normal
//! innovations (`e_0 ~ N(F0, K0)`, `e_k+1 ~ N(F e_k + mu, K)`, K), the solar
//! one as an AR(1) with Laplace innovations (`e_0 ~ L(ag0, bg0)`,
//! `e_k ~ L(phi e_k-1 + ag, bg)`, W/m2). The forecast is the truth minus the
//! error. As BOPTEST does, a solar draw that leaves an hour of more than
//! 50 W/m2 outside 0.2 to 2 times the truth is drawn again (up to 200 times),
//! then smoothed by a three-hour mean (night hours left as they are) and
//! clipped to 0.2 to 2 times the truth; both are interpolated linearly to
//! the asked interval. Where fsid differs: each hour's draw is seeded by the
//! seed and the hour (BOPTEST reseeds with the same seed each hour, so that
//! every hour gets the same error trajectory), so a forecast is reproducible
//! from (seed, hour) and successive hours' errors differ.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// An uncertainty level, as BOPTEST names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// `low`.
    Low,
    /// `medium`.
    Medium,
    /// `high`.
    High,
}

impl Level {
    /// BOPTEST's name of a level, or `None`.
    pub fn parse(s: &str) -> Option<Level> {
        match s {
            "low" => Some(Level::Low),
            "medium" => Some(Level::Medium),
            "high" => Some(Level::High),
            _ => None,
        }
    }

    /// The level's name, as BOPTEST writes it.
    pub fn name(self) -> &'static str {
        match self {
            Level::Low => "low",
            Level::Medium => "medium",
            Level::High => "high",
        }
    }
}

/// The dry-bulb error model: AR(1), normal innovations, K.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TemperatureModel {
    /// Mean of the first hour's error, K.
    pub f0: f64,
    /// Its standard deviation, K.
    pub k0: f64,
    /// The autocorrelation from one hour to the next.
    pub f: f64,
    /// The innovations' standard deviation, K.
    pub k: f64,
    /// The innovations' mean, K.
    pub mu: f64,
}

/// The global-horizontal error model: AR(1), Laplace innovations, W/m2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolarModel {
    /// Location of the first hour's error, W/m2.
    pub ag0: f64,
    /// Its scale, W/m2.
    pub bg0: f64,
    /// The autocorrelation from one hour to the next.
    pub phi: f64,
    /// The innovations' location, W/m2.
    pub ag: f64,
    /// Their scale, W/m2.
    pub bg: f64,
}

/// BOPTEST's parameters of each level (`forecast_uncertainty_params.json`).
pub fn temperature(level: Level) -> TemperatureModel {
    let (f0, k0, f, k, mu) = match level {
        Level::Low => (0.0, 0.6, 0.92, 0.4, 0.0),
        Level::Medium => (0.15, 1.2, 0.93, 0.6, 0.0),
        Level::High => (-0.58, 1.5, 0.95, 0.7, -0.015),
    };
    TemperatureModel { f0, k0, f, k, mu }
}

/// BOPTEST's solar parameters of each level.
pub fn solar(level: Level) -> SolarModel {
    let (ag0, bg0, phi, ag, bg) = match level {
        Level::Low => (4.44, 57.42, 0.62, 1.86, 45.64),
        Level::Medium => (15.02, 122.6, 0.63, 4.44, 91.97),
        Level::High => (32.09, 119.94, 0.67, 10.63, 87.44),
    };
    SolarModel {
        ag0,
        bg0,
        phi,
        ag,
        bg,
    }
}

/// What a test's forecasts are uncertain by (`PUT /scenario`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Uncertainty {
    /// The dry bulb's level; `None`: perfect.
    pub temperature: Option<Level>,
    /// The global horizontal's level; `None`: perfect.
    pub solar: Option<Level>,
    /// The seed the errors are drawn with.
    pub seed: u64,
}

/// A Laplace draw of location `a` and scale `b` (by its inverse distribution).
fn laplace(rng: &mut ChaCha8Rng, a: f64, b: f64) -> f64 {
    let u: f64 = rng.random::<f64>() - 0.5;
    a - b * u.signum() * (1.0 - 2.0 * u.abs()).max(f64::MIN_POSITIVE).ln()
}

impl TemperatureModel {
    /// `n` hourly errors, K.
    pub fn errors(&self, rng: &mut ChaCha8Rng, n: usize) -> Vec<f64> {
        let normal = |m: f64, s: f64, rng: &mut ChaCha8Rng| {
            Normal::new(m, s)
                .expect("BOPTEST's finite sigmas")
                .sample(rng)
        };
        let mut e = Vec::with_capacity(n);
        if n > 0 {
            e.push(normal(self.f0, self.k0, rng));
        }
        while e.len() < n {
            let last = e[e.len() - 1];
            e.push(normal(self.f * last + self.mu, self.k, rng));
        }
        e
    }
}

impl SolarModel {
    /// `n` hourly errors, W/m2.
    pub fn errors(&self, rng: &mut ChaCha8Rng, n: usize) -> Vec<f64> {
        let mut e = Vec::with_capacity(n);
        if n > 0 {
            e.push(laplace(rng, self.ag0, self.bg0));
        }
        while e.len() < n {
            let last = e[e.len() - 1];
            e.push(laplace(rng, self.phi * last + self.ag, self.bg));
        }
        e
    }

    /// The forecast of the hourly truth `ghi`, W/m2, as BOPTEST makes it.
    pub fn forecast(&self, rng: &mut ChaCha8Rng, ghi: &[f64]) -> Vec<f64> {
        let within = |f: &[f64]| {
            ghi.iter()
                .zip(f)
                .all(|(&g, &v)| g <= 50.0 || (0.2 * g..=2.0 * g).contains(&v))
        };
        let mut f = Vec::new();
        for _ in 0..200 {
            let e = self.errors(rng, ghi.len());
            f = ghi.iter().zip(&e).map(|(g, e)| g - e).collect();
            if within(&f) {
                break;
            }
        }
        let smooth = mean_filter(&f);
        smooth
            .iter()
            .zip(ghi)
            .map(|(v, g)| v.clamp(0.2 * g, 2.0 * g))
            .collect()
    }
}

/// A three-point mean of each inner point that is not zero, as BOPTEST's `mean_filter`.
fn mean_filter(x: &[f64]) -> Vec<f64> {
    let mut y = x.to_vec();
    for i in 1..x.len().saturating_sub(1) {
        if x[i] != 0.0 {
            y[i] = (x[i - 1] + x[i] + x[i + 1]) / 3.0;
        }
    }
    y
}

/// The generator of the forecast asked in `hour` (hours since the year's start).
pub fn rng(seed: u64, hour: i64, which: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream((hour as u64).wrapping_mul(2).wrapping_add(which));
    r
}

/// Linear interpolation of hourly values `v` (from `start`, s) at `t`, s.
pub fn hourly_at(start: f64, v: &[f64], t: f64) -> f64 {
    let x = ((t - start) / 3600.0).max(0.0);
    let i = (x.floor() as usize).min(v.len().saturating_sub(1));
    let j = (i + 1).min(v.len() - 1);
    let w = (x - i as f64).clamp(0.0, 1.0);
    v[i] * (1.0 - w) + v[j] * w
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mean(x: &[f64]) -> f64 {
        x.iter().sum::<f64>() / x.len() as f64
    }

    fn sd(x: &[f64]) -> f64 {
        let m = mean(x);
        (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt()
    }

    /// The errors have the statistics of their AR(1) models: the first
    /// hour's mean and spread (F0, K0), the lag-one regression slope F and
    /// the innovations' spread K; the stationary spread K / sqrt(1 - F^2).
    #[test]
    fn temperature_errors_have_their_models_statistics() {
        for level in [Level::Low, Level::Medium, Level::High] {
            let m = temperature(level);
            let mut r = ChaCha8Rng::seed_from_u64(1);
            let runs: Vec<Vec<f64>> = (0..4000).map(|_| m.errors(&mut r, 48)).collect();
            let first: Vec<f64> = runs.iter().map(|e| e[0]).collect();
            let n = first.len() as f64;
            assert!(
                (mean(&first) - m.f0).abs() < 4.0 * m.k0 / n.sqrt(),
                "{level:?}"
            );
            assert!((sd(&first) / m.k0 - 1.0).abs() < 0.05, "{level:?}");
            let (x, y): (Vec<f64>, Vec<f64>) = runs
                .iter()
                .flat_map(|e| e.windows(2).map(|w| (w[0], w[1])))
                .unzip();
            let (mx, my) = (mean(&x), mean(&y));
            let slope = x
                .iter()
                .zip(&y)
                .map(|(a, b)| (a - mx) * (b - my))
                .sum::<f64>()
                / x.iter().map(|a| (a - mx).powi(2)).sum::<f64>();
            assert!((slope - m.f).abs() < 0.01, "{level:?}: F {slope}");
            let innovations: Vec<f64> = x.iter().zip(&y).map(|(a, b)| b - m.f * a).collect();
            assert!((mean(&innovations) - m.mu).abs() < 0.01, "{level:?}");
            assert!((sd(&innovations) / m.k - 1.0).abs() < 0.02, "{level:?}");
        }
    }

    /// Laplace innovations: mean `ag` and mean absolute deviation `bg`
    /// (the scale), sd `bg sqrt 2`.
    #[test]
    fn solar_errors_have_their_models_statistics() {
        for level in [Level::Low, Level::Medium, Level::High] {
            let m = solar(level);
            let mut r = ChaCha8Rng::seed_from_u64(2);
            let runs: Vec<Vec<f64>> = (0..4000).map(|_| m.errors(&mut r, 24)).collect();
            let first: Vec<f64> = runs.iter().map(|e| e[0]).collect();
            let n = first.len() as f64;
            assert!((mean(&first) - m.ag0).abs() < 4.0 * m.bg0 * 2f64.sqrt() / n.sqrt());
            let mad = first.iter().map(|v| (v - m.ag0).abs()).sum::<f64>() / n;
            assert!((mad / m.bg0 - 1.0).abs() < 0.05, "{level:?}: {mad}");
            let innovations: Vec<f64> = runs
                .iter()
                .flat_map(|e| e.windows(2).map(|w| w[1] - m.phi * w[0]))
                .collect();
            let k = innovations.len() as f64;
            assert!((mean(&innovations) - m.ag).abs() < 4.0 * m.bg * 2f64.sqrt() / k.sqrt());
            assert!((sd(&innovations) / (m.bg * 2f64.sqrt()) - 1.0).abs() < 0.02);
        }
    }

    #[test]
    fn a_solar_forecast_stays_within_bounds_of_the_truth_and_dark_at_night() {
        let ghi: Vec<f64> = (0..48)
            .map(|h| {
                (((h % 24) as f64 - 6.0) / 12.0 * std::f64::consts::PI)
                    .sin()
                    .max(0.0)
                    * 600.0
            })
            .collect();
        let mut r = rng(3, 100, 1);
        let f = solar(Level::High).forecast(&mut r, &ghi);
        for (g, v) in ghi.iter().zip(&f) {
            assert!(*v >= 0.2 * g - 1e-9 && *v <= 2.0 * g + 1e-9, "{g} {v}");
        }
        assert!(
            ghi.iter().zip(&f).any(|(g, v)| g != v),
            "an error was added"
        );
    }

    #[test]
    fn the_same_seed_and_hour_give_the_same_errors() {
        let m = temperature(Level::Medium);
        let a = m.errors(&mut rng(5, 10, 0), 24);
        assert_eq!(a, m.errors(&mut rng(5, 10, 0), 24));
        assert_ne!(a, m.errors(&mut rng(6, 10, 0), 24));
        assert_ne!(a, m.errors(&mut rng(5, 11, 0), 24));
    }
}
