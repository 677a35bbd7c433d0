//! Model exchange end to end: a C FMU (a room on a thermostat, with state,
//! time and step events) integrated by fsid and compared with its exact
//! solution, a chain of exponentials.

mod common;

use fmi::{Fmu, ModelExchange, Simulator};

/// The room of `fmus/thermostat.c` with its default parameters.
struct Room {
    r: f64,
    c: f64,
    p: f64,
    low: f64,
    high: f64,
    ta0: f64,
    ta1: f64,
    t_step: f64,
}

const ROOM: Room = Room {
    r: 0.01,
    c: 1e6,
    p: 2500.0,
    low: 20.0,
    high: 22.0,
    ta0: 5.0,
    ta1: 0.0,
    t_step: 5000.0,
};

impl Room {
    /// T at each of `times` (ascending) from 21 degC with the heater off,
    /// and the number of thermostat switches up to the last time.
    fn exact(&self, times: &[f64]) -> (Vec<f64>, usize) {
        let tau = self.r * self.c;
        let (mut t, mut temp, mut on, mut switches) = (0.0, 21.0, false, 0);
        let mut out = Vec::with_capacity(times.len());
        let end = *times.last().unwrap();
        let mut k = 0;
        while k < times.len() {
            let ta = if t >= self.t_step { self.ta1 } else { self.ta0 };
            let inf = ta + if on { self.r * self.p } else { 0.0 };
            let target = if on { self.high } else { self.low };
            let crossing = if (temp - target) * (inf - target) < 0.0 {
                t + tau * ((temp - inf) / (target - inf)).ln()
            } else {
                f64::INFINITY
            };
            let event = if t < self.t_step {
                self.t_step
            } else {
                f64::INFINITY
            };
            let next = crossing.min(event).min(end + 1.0);
            let at = |s: f64| inf + (temp - inf) * (-(s - t) / tau).exp();
            while k < times.len() && times[k] < next {
                out.push(at(times[k]));
                k += 1;
            }
            temp = at(next);
            if crossing <= event && next <= end {
                on = !on;
                switches += 1;
            }
            t = next;
        }
        (out, switches)
    }
}

fn simulate(step: f64, t_step: f64) -> (Vec<f64>, Vec<f64>, ModelExchange) {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&common::build("thermostat", dir.path())).unwrap();
    let mut me = ModelExchange::new(&fmu, "room").unwrap();
    me.set_real(&[12], &[t_step]).unwrap();
    me.enter_initialization(0.0, None, Some(1e-8)).unwrap();
    me.exit_initialization().unwrap();
    let (mut times, mut temps) = (vec![], vec![]);
    let mut y = [0.0];
    for t in fmi::communication_points(0.0, 86_400.0, step).windows(2) {
        me.do_step(t[0], t[1] - t[0]).unwrap();
        me.get_real(&[0], &mut y).unwrap();
        times.push(t[1]);
        temps.push(y[0]);
    }
    (times, temps, me)
}

fn worst(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn a_thermostat_day_matches_the_exact_solution_through_every_event() {
    let (times, temps, mut me) = simulate(60.0, ROOM.t_step);
    let (exact, switches) = ROOM.exact(&times);
    assert!(switches > 20, "the test should switch often: {switches}");
    let error = worst(&temps, &exact);
    eprintln!("max error {error} K; {:?}", me.statistics());
    assert!(error < 2e-3, "max error {error} K");
    // Each switch comes with a second crossing that changes nothing: the
    // room passes back through the threshold it switched at (just above
    // 22 degC as it turns off, just below 20 as it turns on).
    assert_eq!(me.events.state, 2 * switches, "{:?}", me.events);
    assert_eq!(me.events.time, 1, "the outside step at 5000 s");
    assert_eq!(me.events.step, 1);
    let mut n = [0.0];
    me.get_real(&[13], &mut n).unwrap();
    assert_eq!(n[0], 1.0, "the FMU saw its step event once");
}

#[test]
fn events_inside_long_communication_steps_are_found_too() {
    let (times, temps, me) = simulate(3600.0, ROOM.t_step);
    assert_eq!(times.len(), 24);
    let (exact, switches) = ROOM.exact(&times);
    let error = worst(&temps, &exact);
    assert!(error < 2e-3, "max error {error} K; {:?}", me.statistics());
    assert_eq!(me.events.state, 2 * switches);
}

#[test]
fn a_time_event_on_a_communication_point_is_not_lost() {
    // The outside steps at 3600 s, the end of the 60th minute.
    let (times, temps, me) = simulate(60.0, 3600.0);
    let room = Room {
        t_step: 3600.0,
        ..ROOM
    };
    let (exact, _) = room.exact(&times);
    assert_eq!(me.events.time, 1);
    let error = worst(&temps, &exact);
    assert!(error < 2e-3, "max error {error} K");
}

#[test]
fn an_fmu_without_the_asked_interface_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&common::build("thermostat", dir.path())).unwrap();
    let e = fmi::CoSimulation::new(&fmu, "x").err().unwrap().to_string();
    assert!(
        e.ends_with("thermostat.fmu: the FMU has no co-simulation interface (model exchange only)"),
        "{e}"
    );
    // Without a choice, the interface it has.
    assert!(fmi::instantiate(&fmu, None, "x").is_ok());
}

/// A 200-node wall (`fmus/chain.c`): time constants from about a second
/// (the 1.5 mm layers) to a day, the room side stepping from 20 to 22 degC
/// at noon; against the matrix exponential of the same linear system.
#[test]
fn a_stiff_200_node_wall_matches_its_matrix_exponential() {
    use nalgebra::{DMatrix, DVector};
    let n = 200;
    let (c, g, h_in, h_out) = (2.0e6 * 0.3 / n as f64, 1.8 / (0.3 / n as f64), 8.0, 25.0);
    let mut a = DMatrix::zeros(n, n);
    for i in 0..n {
        if i > 0 {
            a[(i, i - 1)] = g / c;
        }
        if i + 1 < n {
            a[(i, i + 1)] = g / c;
        }
        let left = if i == 0 { h_in } else { g };
        let right = if i + 1 == n { h_out } else { g };
        a[(i, i)] = -(left + right) / c;
    }
    let exact = |x: &DVector<f64>, t_in: f64, h: f64| {
        let mut b = DVector::zeros(n);
        b[0] = h_in * t_in / c; // T_out = 0
        let e = (&a * h).exp();
        &e * x
            + a.clone()
                .lu()
                .solve(&((&e - DMatrix::identity(n, n)) * b))
                .unwrap()
    };
    let dir = tempfile::tempdir().unwrap();
    // As written, with each derivative's dependencies (a sparse Jacobian);
    // and without them, which the standard reads as "depends on all" (dense).
    let sparse = common::build("chain", dir.path());
    let dense = common::build_edited("chain", dir.path(), "chain_dense", |xml| {
        xml.split(" dependencies=\"")
            .enumerate()
            .map(|(i, part)| {
                if i == 0 {
                    part.to_string()
                } else {
                    part.split_once('"').unwrap().1.to_string()
                }
            })
            .collect()
    });
    let mut calls = vec![];
    for path in [sparse, dense] {
        let fmu = Fmu::open(&path).unwrap();
        assert_eq!(fmu.description.number_of_states, n);
        let mut me = ModelExchange::new(&fmu, "wall").unwrap();
        me.enter_initialization(0.0, None, Some(1e-6)).unwrap();
        me.exit_initialization().unwrap();
        let mut x = DVector::from_element(n, 15.0);
        let (refs, mut y): (Vec<u32>, Vec<f64>) = ((0..n as u32).collect(), vec![0.0; n]);
        let mut worst: f64 = 0.0;
        for k in 0..96 {
            let t_in = if k < 48 { 20.0 } else { 22.0 };
            me.set_real(&[2 * n as u32], &[t_in]).unwrap();
            me.do_step(k as f64 * 900.0, 900.0).unwrap();
            x = exact(&x, t_in, 900.0);
            me.get_real(&refs, &mut y).unwrap();
            worst = worst.max((DVector::from_column_slice(&y) - &x).amax());
        }
        let s = me.statistics();
        eprintln!("{}: max error {worst} K, {s:?}", path.display());
        assert!(worst < 1e-3, "max error {worst} K, {s:?}");
        assert!(s.steps < 3000, "{s:?}");
        calls.push((s.derivative_calls, s.jacobians));
    }
    // Three derivative calls per sparse Jacobian (the wall is tridiagonal), 200 per dense one.
    let [(sparse_calls, jacobians), (dense_calls, dense_jacobians)] = calls[..] else {
        unreachable!()
    };
    assert_eq!(jacobians, dense_jacobians);
    assert_eq!(
        dense_calls - sparse_calls,
        jacobians * (200 - 3),
        "{calls:?}"
    );
}
