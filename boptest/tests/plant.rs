//! fsid's BOPTEST plant against fsid's own server: fsid-loop's closed loop over
//! HTTP must give the same trajectories and KPIs as the same loop on the
//! emulator in process, and the server's own KPIs must agree with both.

mod common;

use boptest::client::BoptestPlant;
use boptest::{ServeSettings, TestCase};
use closed_loop::comfort::ComfortSchedule;
use closed_loop::kpi::KpiCalculator;
use closed_loop::plant::Plant;
use closed_loop::price::Price;
use closed_loop::simulation::{Outcome, Simulation, SimulationSettings, Stop};
use closed_loop::thermostat::Thermostat;
use plants::emulator::EmulatorPlant;

const START: f64 = 10.0 * 86_400.0;
const HOURS: usize = 12;

fn run<P: Plant>(plant: P, case: &TestCase) -> (Outcome, P) {
    let settings = SimulationSettings {
        end: START + HOURS as f64 * 3600.0,
        ..SimulationSettings::default()
    };
    let kpis = KpiCalculator::new(
        ComfortSchedule::default(),
        Price::Constant(case.prices.constant),
        case.floor_area,
        case.zones.clone(),
        3600.0,
    );
    let thermostat = Thermostat::new(ComfortSchedule::default(), case.zones.len(), 1500.0);
    let mut sim = Simulation::new(plant, thermostat, settings, kpis);
    let outcome = sim.run(&mut || {});
    assert_eq!(outcome.stop, Stop::Finished);
    (outcome, sim.plant)
}

fn close(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= 1e-9 * b.abs().max(1.0),
        "{what}: over HTTP {a}, in process {b}"
    );
}

#[test]
fn the_loop_over_http_equals_the_loop_in_process() {
    let d = common::defaults();
    let case = TestCase::house(&d);
    let url = common::start(vec![case.clone()], ServeSettings::default());
    let pairs = |f: &dyn Fn(&str) -> (String, String)| case.zones.iter().map(|z| f(z)).collect();
    let remote = BoptestPlant::new(
        &url,
        "fsid_house",
        pairs(&|z| (format!("T_{z}"), format!("reaTZon_{z}_y"))),
        pairs(&|z| (format!("Q_{z}"), format!("oveHeaZon_{z}_u"))),
        START,
        0.0,
    )
    .unwrap();
    let local = EmulatorPlant::new(d.building.clone(), d.weather.clone(), START, case.initial);
    let (over_http, remote) = run(remote, &case);
    let (in_process, _) = run(local, &case);
    for (i, name) in over_http.record.columns.iter().enumerate() {
        if name == "controller_seconds" {
            continue;
        }
        for (a, b) in over_http.record.rows.iter().zip(&in_process.record.rows) {
            close(a[i], b[i], name);
        }
    }
    let (h, p) = (&over_http.kpis, &in_process.kpis);
    close(h.tdis_tot, p.tdis_tot, "tdis_tot");
    close(h.ener_tot, p.ener_tot, "ener_tot");
    close(h.cost_tot, p.cost_tot, "cost_tot");
    assert!(p.tdis_tot > 0.0 && p.ener_tot > 0.0, "{p:?}");
    let served = remote
        .own_kpis()
        .unwrap()
        .expect("a BOPTEST plant keeps its KPIs");
    close(
        served["tdis_tot"].as_f64().unwrap(),
        p.tdis_tot,
        "the server's tdis_tot",
    );
    close(
        served["ener_tot"].as_f64().unwrap(),
        p.ener_tot,
        "the server's ener_tot",
    );
    close(
        served["cost_tot"].as_f64().unwrap(),
        p.cost_tot,
        "the server's cost_tot",
    );
}

#[test]
fn a_server_that_refuses_is_an_error_naming_the_call() {
    let d = common::defaults();
    let url = common::start(vec![TestCase::house(&d)], ServeSettings::default());
    let e = BoptestPlant::new(&url, "nope", vec![], vec![], 0.0, 0.0)
        .err()
        .unwrap();
    assert!(
        e.to_string().contains("/testcases/nope/select: HTTP 404"),
        "{e}"
    );
    let bad = vec![("Q_living".to_string(), "oveHeaZon_living_u".to_string())];
    let t = vec![("T_living".to_string(), "reaTZon_living_y".to_string())];
    let mut p = BoptestPlant::new(&url, "fsid_house", t, bad, START, 0.0).unwrap();
    let e = p.advance(3600.0, &[5000.0]).unwrap_err();
    assert!(
        e.to_string().contains(
            "held an input to its limits: WARNING: value of 5000 for oveHeaZon_living_u is above maximum of 2000"
        ),
        "{e}"
    );
}
