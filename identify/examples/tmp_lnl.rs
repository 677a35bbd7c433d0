#[path = "../tests/common/mod.rs"]
mod common;
fn main() {
    let name = std::env::args().nth(1).unwrap();
    let grad = std::env::args().nth(2).is_some();
    let (model, theta, data) = common::synthetic(&name, 1700, 11);
    let u = common::input_matrix(&model, &data);
    let t = std::time::Instant::now();
    let n = if grad { 300 } else { 5000 };
    for _ in 0..n {
        if grad {
            std::hint::black_box(model.with_gradient(&theta, &data, &u));
        } else {
            std::hint::black_box(model.negative_log_likelihood(&theta, &data, &u));
        }
    }
    eprintln!("{:.1} us", t.elapsed().as_secs_f64() / n as f64 * 1e6);
}
