#[path = "../tests/common/mod.rs"]
mod common;
use identify::{fit, Settings};
use std::time::Instant;
fn main() {
    let s = std::env::args().nth(1).unwrap_or("Ti".into());
    let (model, truth, data) = common::synthetic(&s, 2688, 11);
    let u = common::input_matrix(&model, &data);
    let t = Instant::now();
    for _ in 0..100 {
        std::hint::black_box(model.negative_log_likelihood(&truth, &data, &u));
    }
    println!("nll {:?}", t.elapsed() / 100);
    let t = Instant::now();
    for _ in 0..100 {
        std::hint::black_box(model.with_gradient(&truth, &data, &u));
    }
    println!("grad {:?}", t.elapsed() / 100);
    println!("{:?}", identify::scales::Scales::from_data(&data));
    println!(
        "truth nll {}",
        model.negative_log_likelihood(&truth, &data, &u)
    );
    let lk = identify::estimate::Likelihood::new(&model, &data).unwrap();
    let eta = lk.eta(&truth);
    let (v, g) = lk.evaluate(&eta);
    println!("at truth: {v} grad {:?}", g.as_slice());
    let mut e2 = eta.clone();
    e2[0] += 0.5;
    let (v2, g2) = lk.evaluate(&e2);
    println!("Ci*1.65: {v2} grad {:?}", g2.as_slice());
    let t = Instant::now();
    let est = fit(&model, &data, &Settings::default().starts(6).seed(1)).unwrap();
    println!("fit {:?}", t.elapsed());
    for st in &est.starts {
        println!("{:?}", st);
    }
    for ((n, p), t) in est.names.iter().zip(&est.parameters).zip(&truth) {
        println!("{n} {} +- {:?} truth {t}", p.value, p.std_err);
    }
    println!("{:?}", est.flags);
}
#[allow(dead_code)]
fn dbg_start() {}
