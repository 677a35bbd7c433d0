//! The closed loop the bench times (and `examples/crossover.rs`): an MPC
//! on the bench's house model, the plant being the model itself at minute
//! steps; wall time and the thread's CPU time per step.

use std::time::Instant;

use identify::statespace::StateSpace;
use mpc::controller::Controller;
use mpc::controllers::mpc::Mpc;
use nalgebra::DVector;
use weather::Weather;

use crate::house::MinutePlant;

/// The CPU time of this thread, s.
fn cpu() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec, which `t` is.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

/// `mpc` closed on `ss` itself for `steps` hours from 11 January, a reading
/// with 0.3 degC noise every minute: median and p90 of wall and CPU ms per
/// step, and the median CPU ms of the 59 readings between decisions.
pub fn closed_loop(mpc: &mut Mpc, ss: &StateSpace, weather: &Weather, steps: usize) -> [f64; 5] {
    let mut plant = MinutePlant::new(ss);
    let (mut wall, mut busy, mut readings) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..steps {
        let t = 10.0 * 86_400.0 + k as f64 * 3600.0;
        let y = plant.read();
        let (clock, c0) = (Instant::now(), cpu());
        let u = mpc.control(t, &y).unwrap();
        let (mut seconds, mut cpu_s) = (clock.elapsed().as_secs_f64(), cpu() - c0);
        let mut between = 0.0;
        let w = weather.at(t);
        let full = DVector::from_vec(u).push(w.dry_bulb).push(w.ghi);
        // The minute readings of the hour, the last being the next step's.
        for minute in 1..=60 {
            plant.step(&full);
            if minute < 60 {
                let y = plant.read();
                let (clock, c0) = (Instant::now(), cpu());
                mpc.measure(t + 60.0 * minute as f64, &y);
                seconds += clock.elapsed().as_secs_f64();
                between += cpu() - c0;
            }
        }
        cpu_s += between;
        wall.push(seconds * 1e3);
        busy.push(cpu_s * 1e3);
        readings.push(between * 1e3);
    }
    assert_eq!(mpc.fallbacks(), 0, "no fallback");
    wall.sort_by(f64::total_cmp);
    busy.sort_by(f64::total_cmp);
    readings.sort_by(f64::total_cmp);
    let at = |v: &[f64], q: usize| v[steps * q / 10];
    [
        at(&wall, 5),
        at(&wall, 9),
        at(&busy, 5),
        at(&busy, 9),
        at(&readings, 5),
    ]
}
