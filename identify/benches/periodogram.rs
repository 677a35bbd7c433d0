//! The cumulated periodogram of `fsid validate` (by FFT) on records of the
//! lengths users have: a month at 2 minutes (20k), two months at a minute
//! (80k), the 940k-row file that the plain DFT could not finish in 300 s.
//! Run: `cargo bench -p fsid-identify --bench periodogram`.

use std::time::Instant;

use identify::diagnostics::cumulated_periodogram;

fn main() {
    for n in [20_000usize, 80_000, 940_000] {
        // An AR(1) residual, deterministic.
        let mut x = vec![0.0; n];
        let mut state = 12345u64;
        for k in 1..n {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1);
            let e = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            x[k] = 0.7 * x[k - 1] + e;
        }
        let mut times: Vec<f64> = (0..5)
            .map(|_| {
                let t = Instant::now();
                let cp = cumulated_periodogram(&x);
                assert!(cp.ncpbes > 0.0);
                t.elapsed().as_secs_f64()
            })
            .collect();
        times.sort_by(f64::total_cmp);
        println!("{n:>8} samples: {:.1} ms (median of 5)", times[2] * 1e3);
    }
}
