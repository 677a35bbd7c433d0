//! `fsid bench`: the estimator's speed on the sizes the issues name (1,700
//! samples, a 3-state TiTeTh), as medians over repeats. The figures go to
//! BENCHMARKS.md with the machine they ran on.

use std::time::{Duration, Instant};

use anyhow::Result;
use clap::Args;
use identify::scales::Scales;
use identify::structures::{self, Options};
use identify::{simulate, Settings, ZoneData, ZoneModel};

#[derive(Args)]
pub struct BenchArgs {
    /// Samples in the synthetic record.
    #[arg(long, default_value_t = 1700)]
    samples: usize,
    /// Repeats of each timed fit.
    #[arg(long, default_value_t = 5)]
    repeats: usize,
}

const TS: f64 = 900.0;

pub fn run(args: BenchArgs) -> Result<()> {
    println!(
        "fsid bench: {} samples every {TS} s, {} threads",
        args.samples,
        rayon::current_num_threads()
    );
    println!("{:<40} {:>12}", "what", "median");
    for name in ["Ti", "TiTe", "TiTeTh"] {
        let (model, theta, data) = synthetic(name, args.samples);
        let u = data.input_matrix(model.network.inputs())?;
        let nll = median(2000, || {
            std::hint::black_box(model.negative_log_likelihood(&theta, &data, &u));
        });
        let grad = median(300, || {
            std::hint::black_box(model.evaluate(&theta, &data, &u, true));
        });
        println!("{:<40} {:>12}", format!("{name}: -lnL"), show(nll));
        println!(
            "{:<40} {:>12}",
            format!("{name}: -lnL + gradient + information"),
            show(grad)
        );
    }
    for name in ["TiTe", "TiTeTh"] {
        let (model, _, data) = synthetic(name, args.samples);
        let settings = Settings::default();
        let fit = median(args.repeats, || {
            std::hint::black_box(identify::fit(&model, &data, &settings).expect("valid data"));
        });
        println!(
            "{:<40} {:>12}",
            format!("{name}: fit, {} starts", settings.starts),
            show(fit)
        );
    }
    Ok(())
}

/// A zone with plausible parameters and data sampled from it.
fn synthetic(name: &str, n: usize) -> (ZoneModel, Vec<f64>, ZoneData) {
    let s = structures::by_name(name).expect("a known structure");
    let inputs = simulate::winter_inputs(n, TS, 1);
    let mut data = ZoneData {
        ts: TS,
        y: vec![20.0; n],
        inputs,
    };
    let model = ZoneModel::new(s, Options::default(), &Scales::from_data(&data));
    let theta: Vec<f64> = model
        .names()
        .iter()
        .map(|p| match p.as_str() {
            "Ci" => 2e6,
            "Ce" => 1.5e7,
            "Ch" => 1e6,
            "Rie" => 2e-3,
            "Rea" => 7e-3,
            "Rih" => 4e-3,
            "Ria" => 8e-3,
            "Aw" => 3.0,
            "sigma_y" => 0.1,
            p if p.starts_with("sigma_") => 0.03 / TS.sqrt(),
            _ => 19.0,
        })
        .collect();
    let ss = model.state_space(&theta);
    let noise = model.noise(&theta);
    let u = data.input_matrix(model.network.inputs()).expect("inputs");
    let y = simulate::measurements(&ss, &noise.qc, noise.r, &noise.x0, &u, TS, 2);
    data.y = y.row(0).iter().copied().collect();
    let model = ZoneModel::new(s, Options::default(), &Scales::from_data(&data));
    (model, theta, data)
}

fn median(n: usize, mut f: impl FnMut()) -> Duration {
    f();
    let mut t: Vec<Duration> = (0..n.max(1))
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed()
        })
        .collect();
    t.sort();
    t[t.len() / 2]
}

fn show(d: Duration) -> String {
    let s = d.as_secs_f64();
    if s < 1e-3 {
        format!("{:.1} us", s * 1e6)
    } else if s < 1.0 {
        format!("{:.1} ms", s * 1e3)
    } else {
        format!("{s:.2} s")
    }
}
