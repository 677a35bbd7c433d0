//! Residual diagnostics: is what the model leaves over white noise? The
//! sample autocorrelation with its 95 % band, the Ljung-Box portmanteau test,
//! and the cumulated periodogram with its Kolmogorov-Smirnov band and the
//! nCPBES number of Leprince et al. (2022).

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

/// The half-width of the 95 % band of a white-noise autocorrelation, `1.96 / sqrt(n)`.
pub fn acf_band(n: usize) -> f64 {
    1.96 / (n.max(1) as f64).sqrt()
}

/// The Ljung-Box test over `lags`: the statistic and its p-value (chi-square, `lags` degrees of freedom).
pub fn ljung_box_test(x: &[f64], lags: usize) -> (f64, f64) {
    let q = ljung_box(x, lags);
    (q, chi_square_survival(q, lags as f64))
}

/// `P(X > x)` for a chi-square law with `k` degrees of freedom: the regularized
/// upper incomplete gamma function `Q(k/2, x/2)`, by its series below `a + 1`
/// and Lentz's continued fraction above (Numerical Recipes' split).
pub fn chi_square_survival(x: f64, k: f64) -> f64 {
    let (a, z) = (k / 2.0, x / 2.0);
    if z <= 0.0 {
        return 1.0;
    }
    let log_prefix = a * z.ln() - z - ln_gamma(a);
    if z < a + 1.0 {
        let (mut term, mut sum, mut n) = (1.0 / a, 1.0 / a, a);
        while term.abs() > sum.abs() * 1e-16 {
            n += 1.0;
            term *= z / n;
            sum += term;
        }
        1.0 - sum * log_prefix.exp()
    } else {
        let tiny = 1e-300;
        let mut b = z + 1.0 - a;
        let (mut c, mut d) = (1.0 / tiny, 1.0 / b);
        let mut h = d;
        for i in 1..1000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            d = if d.abs() < tiny { tiny } else { d };
            c = b + an / c;
            c = if c.abs() < tiny { tiny } else { c };
            d = 1.0 / d;
            let delta = d * c;
            h *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        log_prefix.exp() * h
    }
}

/// `ln Gamma(x)` for `x > 0` (Lanczos, g = 7, 9 terms; relative error below 1e-15).
fn ln_gamma(x: f64) -> f64 {
    const G: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let t = x + 7.5;
    let series: f64 = G[0] + (1..9).map(|i| G[i] / (x + i as f64)).sum::<f64>();
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + series.ln()
}

/// The cumulated periodogram of a residual series.
#[derive(Debug, Clone, PartialEq)]
pub struct CumulatedPeriodogram {
    /// Frequencies in cycles per sample, from 0 to at most 0.5.
    pub frequency: Vec<f64>,
    /// The cumulated, normalised periodogram: white noise follows `2 f`.
    pub cumulated: Vec<f64>,
    /// Half-width of the 95 % Kolmogorov-Smirnov band around `2 f`.
    pub band: f64,
    /// The normalised cumulated-periodogram boundary excess sum (Leprince et
    /// al. 2022): the mean distance by which the curve leaves the band; 0 for white.
    pub ncpbes: f64,
}

/// The cumulated periodogram as R's `cpgram` draws it (mean removed, 10 %
/// split-cosine taper), with the nCPBES number of Leprince et al. (2022).
/// Missing samples are left out.
pub fn cumulated_periodogram(x: &[f64]) -> CumulatedPeriodogram {
    let mut v: Vec<f64> = x.iter().copied().filter(|v| v.is_finite()).collect();
    let n = v.len();
    let mean = v.iter().sum::<f64>() / n.max(1) as f64;
    v.iter_mut().for_each(|x| *x -= mean);
    taper(&mut v, 0.1);
    let mut frequency: Vec<f64> = (0..=n / 2).map(|k| k as f64 / n as f64).collect();
    let mut power: Vec<f64> = frequency.iter().map(|&f| periodogram_at(&v, f)).collect();
    power[0] = 0.0;
    if frequency.len().is_multiple_of(2) {
        frequency.pop();
        power.pop();
    }
    let total: f64 = power.iter().sum();
    let mut acc = 0.0;
    let cumulated: Vec<f64> = power
        .iter()
        .map(|p| {
            acc += p;
            acc / total
        })
        .collect();
    let mp = (frequency.len() - 1) as f64;
    let band = 1.358 / (mp.sqrt() + 0.12 + 0.11 / mp.sqrt());
    let excess: f64 = frequency
        .iter()
        .zip(&cumulated)
        .map(|(f, c)| (c - (2.0 * f + band)).max((2.0 * f - band) - c).max(0.0))
        .sum();
    CumulatedPeriodogram {
        ncpbes: excess / frequency.len() as f64,
        frequency,
        cumulated,
        band,
    }
}

/// `|sum_t x_t e^(-2 pi i f t)|^2 / n`.
fn periodogram_at(x: &[f64], f: f64) -> f64 {
    let w = std::f64::consts::TAU * f;
    let (mut re, mut im) = (0.0, 0.0);
    for (t, v) in x.iter().enumerate() {
        let (s, c) = (w * t as f64).sin_cos();
        re += v * c;
        im -= v * s;
    }
    (re * re + im * im) / x.len() as f64
}

/// A split cosine bell over the share `p` at each end.
fn taper(x: &mut [f64], p: f64) {
    let n = x.len();
    let m = (n as f64 * p).floor() as usize;
    for i in 0..m {
        let w = 0.5 * (1.0 - (std::f64::consts::PI * (2 * i + 1) as f64 / (2 * m) as f64).cos());
        x[i] *= w;
        x[n - 1 - i] *= w;
    }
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
        // White noise stays inside the Kolmogorov-Smirnov band; an AR(1) leaves it.
        let cp = cumulated_periodogram(&white[..4000]);
        assert_eq!(cp.ncpbes, 0.0);
        assert!(cumulated_periodogram(&x[..4000]).ncpbes > 0.05);
        let (_, p) = ljung_box_test(&white, 20);
        assert!(p > 0.01, "white noise p = {p}");
    }

    /// The survival function against scipy.stats.chi2.sf (fixtures/make_chi2.py).
    #[test]
    fn chi_square_survival_matches_scipy() {
        let text = include_str!("../tests/fixtures/chi2_sf.json");
        let cases: Vec<std::collections::HashMap<String, f64>> =
            serde_json::from_str(text).unwrap();
        assert_eq!(cases.len(), 24);
        for c in cases {
            let got = chi_square_survival(c["x"], c["dof"]);
            let want = c["sf"];
            assert!(
                (got - want).abs() <= 1e-12 + 1e-10 * want,
                "x {} k {}: {got} vs {want}",
                c["x"],
                c["dof"]
            );
        }
    }
}
