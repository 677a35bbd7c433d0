//! The estimator's speed on the sizes the issues name: one negative
//! log-likelihood of a 3-state model over 1,700 samples, and complete fits
//! with all their starts. Medians over repeats; run with
//! `cargo bench -p fsid-identify --bench estimator`, record in BENCHMARKS.md.
//! (No criterion: a median of wall times is all these figures need, and it
//! spares every build 45 s.) `FSID_BENCH_ONLY=lnl|fit|warm|nested` runs one
//! group alone (for `perf stat` or callgrind on a loaded machine).

#[path = "../tests/common/mod.rs"]
mod common;
#[path = "support/cpu.rs"]
mod cpu;

use std::time::{Duration, Instant};

use identify::estimate::{conclude, fit_with, search};
use identify::scales::Scales;
use identify::structures::{self, Options};
use identify::{fit, nesting, Settings, ZoneModel};

const SAMPLES: usize = 1700;

fn main() {
    println!(
        "identify estimator: {SAMPLES} samples every {} s, {} threads",
        common::TS,
        rayon::current_num_threads()
    );
    println!("{:<44} {:>10} {:>10}", "what", "wall", "CPU");
    if wanted("lnl") {
        likelihoods();
    }
    if std::env::var_os("FSID_BENCH_LNL_ONLY").is_some() {
        return;
    }
    if wanted("fit") {
        fits();
    }
    warm_started_titeth();
}

/// Whether `FSID_BENCH_ONLY` (if set) names this group.
fn wanted(group: &str) -> bool {
    std::env::var("FSID_BENCH_ONLY").map_or(true, |g| g == group)
}

fn likelihoods() {
    for name in ["Ti", "TiTe", "TiTeTh"] {
        let (model, theta, data) = common::synthetic(name, SAMPLES, 11);
        let u = common::input_matrix(&model, &data);
        let nll = median(2000, || {
            std::hint::black_box(model.negative_log_likelihood(&theta, &data, &u));
        });
        let full = median(300, || {
            std::hint::black_box(model.evaluate(&theta, &data, &u, true));
        });
        row(&format!("{name}: -lnL"), nll);
        let theta_ = theta.clone();
        let disc = median(2000, || {
            let ss = model.state_space(&theta_);
            let noise = model.noise(&theta_);
            std::hint::black_box(identify::discretize::discretize_held(
                &ss.a,
                &ss.b,
                &noise.qc,
                data.ts,
                model.holds(),
            ));
        });
        row(&format!("{name}: of which the discretization"), disc);
        row(
            &format!("{name}: -lnL + exact gradient + information"),
            full,
        );
    }
}

fn fits() {
    for name in ["Ti", "TiTe", "TiTeTh"] {
        let (model, _, data) = common::synthetic(name, SAMPLES, 11);
        let settings = Settings::default();
        let t = median(7, || {
            std::hint::black_box(fit(&model, &data, &settings).expect("valid data"));
        });
        row(
            &format!("{name}: complete fit, {} starts", settings.starts),
            t,
        );
    }
}

/// TiTeTh as `fsid fit` fits it: its Latin-hypercube starts plus one embedded
/// from each of Ti, TiTe and TiTh (fitted beforehand, not timed); and the
/// whole nesting-ordered fit of the six structures.
fn warm_started_titeth() {
    if !wanted("warm") && !wanted("nested") {
        return;
    }
    let (_, _, data) = common::synthetic("TiTeTh", SAMPLES, 11);
    let scales = Scales::from_data(&data);
    let model = |name: &str| {
        ZoneModel::new(
            structures::by_name(name).unwrap(),
            Options::default(),
            &scales,
        )
    };
    let settings = Settings::default();
    let big = model("TiTeTh");
    let mut nested_best = f64::NEG_INFINITY;
    let warm: Vec<Vec<f64>> = ["Ti", "TiTe", "TiTh"]
        .iter()
        .map(|n| {
            let small = model(n);
            let est = fit(&small, &data, &settings).expect("valid data");
            nested_best = nested_best.max(est.log_likelihood);
            nesting::embed(&small, &est.theta, &big, &data)
        })
        .collect();
    if wanted("warm") {
        // No reachable lnL known: the continued starts race the screen's best.
        let t = median(7, || {
            std::hint::black_box(fit_with(&big, &data, &settings, &warm).expect("valid data"));
        });
        row("TiTeTh: fit, 8 starts + 3 warm starts", t);
        // As `fit_nested` runs it: every start also races the nested optimum.
        let t = median(7, || {
            let clock = std::time::Instant::now();
            let found =
                search(&big, &data, &settings, &warm, Some(nested_best)).expect("valid data");
            std::hint::black_box(conclude(&big, &data, &settings, found, clock));
        });
        row("TiTeTh: the same, racing the nested optimum", t);
    }
    if !wanted("nested") {
        return;
    }
    let all: Vec<ZoneModel> = structures::all().iter().map(|s| model(s.name())).collect();
    let t = median(5, || {
        std::hint::black_box(nesting::fit_nested(&all, &data, &settings));
    });
    row("all six structures in nesting order", t);
}

fn row(what: &str, (wall, cpu): (Duration, Duration)) {
    let shown = |d: Duration| {
        let s = d.as_secs_f64();
        if s < 1e-3 {
            format!("{:.1} us", s * 1e6)
        } else {
            format!("{:.1} ms", s * 1e3)
        }
    };
    println!("{what:<44} {:>10} {:>10}", shown(wall), shown(cpu));
}

/// The medians of `n` runs of `f` (after one unmeasured): wall time, and the
/// CPU time of the process (every thread, user and system), which a loaded
/// machine distorts far less.
fn median(n: usize, mut f: impl FnMut()) -> (Duration, Duration) {
    f();
    let (mut wall, mut cpu): (Vec<Duration>, Vec<Duration>) = (0..n)
        .map(|_| {
            let (start, used) = (Instant::now(), cpu::cpu_time());
            f();
            (start.elapsed(), cpu::cpu_time().saturating_sub(used))
        })
        .unzip();
    wall.sort();
    cpu.sort();
    (wall[n / 2], cpu[n / 2])
}
