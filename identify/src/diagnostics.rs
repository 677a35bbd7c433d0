//! Residual diagnostics: is what the model leaves over white noise? The
//! sample autocorrelation and the Ljung-Box portmanteau statistic.

/// The sample autocorrelation of `x` at lags `0..=max_lag`, NaN samples left out
/// of every product (the gaps of a record with missing measurements).
pub fn autocorrelation(x: &[f64], max_lag: usize) -> Vec<f64> {
    let finite: Vec<f64> = x.iter().copied().filter(|v| v.is_finite()).collect();
    let n = finite.len().max(1) as f64;
    let mean = finite.iter().sum::<f64>() / n;
    let c = |lag: usize| -> f64 {
        x.iter()
            .zip(&x[lag.min(x.len())..])
            .filter(|(a, b)| a.is_finite() && b.is_finite())
            .map(|(a, b)| (a - mean) * (b - mean))
            .sum::<f64>()
            / n
    };
    let c0 = c(0);
    (0..=max_lag).map(|lag| c(lag) / c0).collect()
}

/// The Ljung-Box statistic `Q = n (n + 2) sum_{k=1..h} r_k^2 / (n - k)`; for
/// white noise it follows a chi-square law with `h` degrees of freedom, so
/// smaller is whiter.
pub fn ljung_box(x: &[f64], lags: usize) -> f64 {
    let n = x.iter().filter(|v| v.is_finite()).count() as f64;
    let r = autocorrelation(x, lags);
    n * (n + 2.0)
        * (1..=lags)
            .map(|k| r[k] * r[k] / (n - k as f64))
            .sum::<f64>()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An AR(1) series `x_k = a x_{k-1} + e_k` has autocorrelation `a^k`.
    #[test]
    fn ar1_autocorrelation_is_a_power_of_its_coefficient() {
        use rand::SeedableRng;
        use rand_distr::{Distribution, StandardNormal};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let a = 0.7;
        let mut x = vec![0.0; 200_000];
        for k in 1..x.len() {
            let e: f64 = StandardNormal.sample(&mut rng);
            x[k] = a * x[k - 1] + e;
        }
        let r = autocorrelation(&x, 3);
        for (k, rk) in r.iter().enumerate() {
            assert!((rk - a.powi(k as i32)).abs() < 0.01, "lag {k}: {rk}");
        }
        // White noise: Q is about its degrees of freedom; the AR(1) is far above.
        let white: Vec<f64> = (0..20_000)
            .map(|_| StandardNormal.sample(&mut rng))
            .collect();
        let q = ljung_box(&white, 20);
        assert!(q < 45.0, "white noise Q = {q}");
        assert!(ljung_box(&x[..20_000], 20) > 1000.0);
    }
}
