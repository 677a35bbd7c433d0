//! Model exchange follows its inputs (FMI 2.0 section 3.2.1): the room of
//! `fmus/switch.c`, whose fan switches on only at an event once its input
//! `u` passes 0.5, against its exact solution, a chain of exponentials.

mod common;

use fmi::{Fmu, ModelExchange, Simulator};

/// The room from `t0` at `temp`: towards 5 degC with the fan off, towards
/// 25 degC (5 + R P) with it on; time constant R C = 10 000 s.
fn room(temp: f64, fan_on: bool, seconds: f64) -> f64 {
    let target = if fan_on { 25.0 } else { 5.0 };
    target + (temp - target) * (-seconds / 1e4).exp()
}

const T: u32 = 0;
const U: u32 = 2;
const STEADY: u32 = 8;

fn start(fmu: &Fmu, steady: bool, u0: f64) -> ModelExchange {
    let mut me = ModelExchange::new(fmu, "switch").unwrap();
    me.set_real(&[STEADY], &[steady as u8 as f64]).unwrap();
    me.enter_initialization(0.0, None, Some(1e-9)).unwrap();
    me.set_real(&[U], &[u0]).unwrap();
    me.exit_initialization().unwrap();
    me
}

fn temperature(me: &mut ModelExchange) -> f64 {
    let mut y = [0.0];
    me.get_real(&[T], &mut y).unwrap();
    y[0]
}

#[test]
fn an_input_step_at_a_communication_point_is_an_event_the_fmu_sees() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&common::build("switch", dir.path())).unwrap();
    let mut me = start(&fmu, false, 0.0);
    let points = fmi::communication_points(0.0, 7200.0, 600.0);
    let at_1h = room(15.0, false, 3600.0);
    for t in points.windows(2) {
        me.set_real(&[U], &[if t[0] >= 3600.0 { 1.0 } else { 0.0 }])
            .unwrap();
        me.do_step(t[0], t[1] - t[0]).unwrap();
        let exact = if t[1] <= 3600.0 {
            room(15.0, false, t[1])
        } else {
            room(at_1h, true, t[1] - 3600.0)
        };
        let got = temperature(&mut me);
        assert!((got - exact).abs() < 1e-5, "t = {}: {got} vs {exact}", t[1]);
    }
    // One event for the step; the same value set again is none.
    assert_eq!(me.events.input, 1, "{:?}", me.events);
    assert_eq!(me.events.state, 0, "{:?}", me.events);
}

#[test]
fn inputs_set_in_initialization_mode_take_part_in_it() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&common::build("switch", dir.path())).unwrap();
    // At its steady state with the fan on (an initial equation of the FMU), the room stays there.
    let mut me = start(&fmu, true, 1.0);
    assert_eq!(temperature(&mut me), 25.0);
    for t in fmi::communication_points(0.0, 7200.0, 600.0).windows(2) {
        me.set_real(&[U], &[1.0]).unwrap();
        me.do_step(t[0], t[1] - t[0]).unwrap();
    }
    assert!((temperature(&mut me) - 25.0).abs() < 1e-9);
    assert_eq!(me.events.input, 0);
}

#[test]
fn a_ramped_input_is_continuous_and_its_threshold_a_state_event() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&common::build("switch", dir.path())).unwrap();
    let mut me = start(&fmu, false, 0.0);
    // u from 0 to 1 over the first hour, in one step: 0.5 at 1800 s.
    me.set_real_input_derivatives(&[U], &[1.0 / 3600.0])
        .unwrap();
    me.do_step(0.0, 3600.0).unwrap();
    let exact = room(room(15.0, false, 1800.0), true, 1800.0);
    let got = temperature(&mut me);
    assert!((got - exact).abs() < 1e-5, "{got} vs {exact}");
    let mut u = [0.0];
    me.get_real(&[U], &mut u).unwrap();
    assert!((u[0] - 1.0).abs() < 1e-12, "the ramp ends at 1: {}", u[0]);
    assert_eq!(
        (me.events.state, me.events.input),
        (1, 0),
        "{:?}",
        me.events
    );
    // Held at the value the ramp reached: no discontinuity, no event.
    me.set_real(&[U], &[1.0]).unwrap();
    me.do_step(3600.0, 3600.0).unwrap();
    assert_eq!(me.events.input, 0, "{:?}", me.events);
    let got = temperature(&mut me);
    assert!((got - room(exact, true, 3600.0)).abs() < 1e-5);
}

#[test]
fn a_step_from_elsewhere_than_the_fmus_time_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&common::build("switch", dir.path())).unwrap();
    let mut me = start(&fmu, false, 0.0);
    me.do_step(0.0, 600.0).unwrap();
    let e = me.do_step(1200.0, 600.0).unwrap_err().to_string();
    assert_eq!(e, "a step from t = 1200 s, but the FMU is at t = 600 s");
}
