//! Model exchange's cost: the thermostat test FMU (`tests/fmus/thermostat.c`,
//! a room with 58 state events, a time event and a step event a day)
//! integrated by fsid over one day, at 60 s and at 3600 s communication
//! steps; and the 200-node wall (`tests/fmus/chain.c`, stiff: a second to
//! a day) at 900 s steps, its room side stepping at noon. Median of 5 days.
//! Run: `cargo bench -p fsid-fmi --bench model_exchange`.

#[path = "../tests/common/mod.rs"]
mod common;

use std::time::Instant;

use fmi::{Fmu, ModelExchange, Simulator};

fn main() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&common::build("thermostat", dir.path())).unwrap();
    for step in [60.0, 3600.0] {
        let mut times = vec![];
        let mut last = None;
        for _ in 0..5 {
            let mut me = ModelExchange::new(&fmu, "bench").unwrap();
            me.enter_initialization(0.0, None, Some(1e-6)).unwrap();
            me.exit_initialization().unwrap();
            let clock = Instant::now();
            let points = fmi::communication_points(0.0, 86_400.0, step);
            for t in points.windows(2) {
                me.do_step(t[0], t[1] - t[0]).unwrap();
            }
            times.push(clock.elapsed().as_secs_f64() * 1e3);
            last = Some((me.statistics(), me.events));
        }
        times.sort_by(f64::total_cmp);
        let (stats, events) = last.unwrap();
        println!(
            "communication step {step} s: one day in {:.2} ms; {} steps, {} rejected, {} derivative calls, {} state events",
            times[2], stats.steps, stats.rejected, stats.derivative_calls, events.state
        );
    }
    let fmu = Fmu::open(&common::build("chain", dir.path())).unwrap();
    let mut times = vec![];
    let mut last = None;
    for _ in 0..5 {
        let mut me = ModelExchange::new(&fmu, "bench").unwrap();
        me.enter_initialization(0.0, None, Some(1e-6)).unwrap();
        me.exit_initialization().unwrap();
        let clock = Instant::now();
        for k in 0..96 {
            me.set_real(&[400], &[if k < 48 { 20.0 } else { 22.0 }])
                .unwrap();
            me.do_step(k as f64 * 900.0, 900.0).unwrap();
        }
        times.push(clock.elapsed().as_secs_f64() * 1e3);
        last = Some(me.statistics());
    }
    times.sort_by(f64::total_cmp);
    let s = last.unwrap();
    println!(
        "200-node wall, 900 s steps: one day in {:.1} ms; {} steps, {} rejected, {} derivative calls, {} Jacobians, {} factorizations",
        times[2], s.steps, s.rejected, s.derivative_calls, s.jacobians, s.factorizations
    );
}
