//! Offset-free estimation in the closed loop: one room that the model knows
//! exactly but for a 300 W heater nobody logged. The analytic truth is the
//! steady state of the loop. Without a disturbance state the observer
//! (steady gain K) believes its model, the plan holds the predicted air at
//! the bound, and the room sits above it by `e = 300 b / (1 - a (1 - K))`
//! (`a`, `b` the room's discrete dynamics and heat gain over a step): from
//! `T+ - T_b = a (T - x) + 300 b`, `x = T_b + K (T - T_b)`. With the state
//! `Qd_room` the loop settles on the bound.

use identify::controller_model::AirNode;
use identify::statespace::StateSpace;
use mpc::comfort::{Bounds, ComfortSchedule, Period};
use mpc::controllers::from_model::Identified;
use mpc::controllers::mpc::Mpc;
use mpc::disturbance::Disturbance;
use mpc::kpi::KpiCalculator;
use mpc::optimizer::Formulation;
use mpc::plant::{Plant, PlantError};
use mpc::predictor::Tabulated;
use mpc::price::Price;
use mpc::settings::MpcSettings;
use mpc::simulation::{Simulation, SimulationSettings};
use nalgebra::DMatrix;

/// The room: C dT/dt = (Ta - T) / R + Q + Q_unlogged, C = 1 MJ/K, R = 0.01 K/W.
const C: f64 = 1e6;
const R: f64 = 0.01;
const TA: f64 = 5.0;
const UNLOGGED: f64 = 300.0;
const STEP: f64 = 3600.0;
/// The identified process noise of the air node, K^2/s, and the sensor's variance, K^2.
const SIGMA2: f64 = 1e-8;
const R_MEAS: f64 = 0.09;

/// The room stepped exactly under a held input, the heater added.
struct Room {
    t: f64,
    temperature: f64,
    names: (Vec<String>, Vec<String>),
}

impl Plant for Room {
    fn outputs(&self) -> &[String] {
        &self.names.0
    }
    fn inputs(&self) -> &[String] {
        &self.names.1
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn read(&mut self) -> Result<Vec<f64>, PlantError> {
        Ok(vec![self.temperature])
    }
    fn advance(&mut self, interval: f64, inputs: &[f64]) -> Result<(), PlantError> {
        let decay = (-interval / (R * C)).exp();
        let equilibrium = TA + R * (inputs[0] + UNLOGGED);
        self.temperature = equilibrium + (self.temperature - equilibrium) * decay;
        self.t += interval;
        Ok(())
    }
}

fn model() -> StateSpace {
    let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    StateSpace {
        a: DMatrix::from_element(1, 1, -1.0 / (R * C)),
        b: DMatrix::from_row_slice(1, 3, &[1.0 / C, 1.0 / (R * C), 0.0]),
        c: DMatrix::from_element(1, 1, 1.0),
        d: DMatrix::zeros(1, 3),
        states: names(&["Ti_room"]),
        inputs: names(&["Q_room", "Ta", "Isol"]),
        outputs: names(&["T_room"]),
    }
}

/// 21 to 24 degC at every hour.
fn comfort() -> ComfortSchedule {
    let period = |from, to| Period {
        from,
        to,
        low: 21.0,
        high: 24.0,
    };
    ComfortSchedule {
        weekday: period(0.0, 24.0),
        weekend: period(0.0, 24.0),
        night: Bounds {
            low: 21.0,
            high: 24.0,
        },
        ..Default::default()
    }
}

/// The room's temperature at each of eight days of hourly decisions.
fn closed_loop(disturbance: Disturbance, formulation: Formulation) -> Vec<f64> {
    let ss = model();
    let qc = DMatrix::from_element(1, 1, SIGMA2);
    let r = DMatrix::from_element(1, 1, R_MEAS);
    let nodes = [AirNode {
        zone: "room".into(),
        state: "Ti_room".into(),
        capacity: C,
    }];
    let settings = MpcSettings::builder()
        .horizon(6)
        .observe_every(STEP)
        .margin(Some(0.0))
        .comfort(comfort())
        .disturbance(disturbance)
        .formulation(formulation)
        .build()
        .unwrap();
    let forecast = Tabulated {
        time: vec![0.0, 1e8],
        ta: vec![TA; 2],
        isol: vec![0.0; 2],
    };
    let room = Room {
        t: 0.0,
        temperature: 19.0,
        names: (ss.outputs.clone(), vec!["Q_room".into()]),
    };
    let identified = Identified {
        state_space: &ss,
        process_covariance: &qc,
        measurement_covariance: &r,
        air_nodes: &nodes,
    };
    let mpc = Mpc::from_model(
        identified,
        room.inputs(),
        room.outputs(),
        Box::new(forecast),
        settings.clone(),
    )
    .unwrap();
    let days = 8.0;
    let loop_settings = SimulationSettings {
        end: days * 86_400.0,
        step: STEP,
        noise: 0.0,
        reading: STEP,
        ..Default::default()
    };
    let kpis = KpiCalculator::new(comfort(), Price::default(), 20.0, vec!["room".into()], STEP);
    let mut sim = Simulation::new(room, mpc, loop_settings, kpis);
    let out = sim.run(&mut || {});
    out.record.column("T_room").unwrap()
}

/// The steady gain of the hourly filter, from the scalar Riccati equation
/// `P = a^2 P R / (P + R) + q` of the predicted covariance.
fn steady_gain(a: f64) -> f64 {
    let tau = R * C;
    let observer_noise = MpcSettings::default().observer_noise;
    let q = SIGMA2 * tau / 2.0 * (1.0 - a * a) + observer_noise.powi(2);
    let bq = R_MEAS - a * a * R_MEAS - q;
    let p = (-bq + (bq * bq + 4.0 * q * R_MEAS).sqrt()) / 2.0;
    p / (p + R_MEAS)
}

#[test]
fn an_unlogged_heater_leaves_an_offset_without_the_disturbance_state() {
    let a = (-STEP / (R * C)).exp();
    let b = R * (1.0 - a);
    let k = steady_gain(a);
    let offset = UNLOGGED * b / (1.0 - a * (1.0 - k));
    assert!(offset > 1.0, "the case is meant to show: {offset} K");
    let t = closed_loop(Disturbance::None, Formulation::default());
    let last_day = &t[t.len() - 24..];
    for v in last_day {
        assert!(
            (v - 21.0 - offset).abs() < 1e-3,
            "{v} against {}",
            21.0 + offset
        );
    }
}

/// On every formulation: each plans on the augmented model.
#[test]
fn the_disturbance_state_takes_the_offset_away() {
    for f in Formulation::ALL {
        let t = closed_loop(Disturbance::Integrating, f);
        let last_day = &t[t.len() - 24..];
        for v in last_day {
            assert!((v - 21.0).abs() < 1e-3, "{}: {v} K, the bound 21", f.name());
        }
    }
}
