//! The served KPIs against sums made here from the served minute trajectory
//! (`PUT /results`), with BOPTEST's definitions written out again and the
//! test case's comfort schedule and price typed in by hand: no
//! `KpiCalculator`, no `ComfortSchedule`, no `Price`. The other KPI tests
//! compare one `KpiCalculator` with another (over HTTP against in process),
//! which a mistake in the calculator itself would pass.

mod common;

use std::time::Duration;

use boptest::{ServeSettings, TestCase};
use serde_json::{json, Value};

/// 10 January 00:00 of the weather year, a Thursday (day 0 is a Monday).
const START: f64 = 10.0 * 86_400.0;
const HOURS: usize = 12;
/// The heat given to the living room, W; the other zones run the baseline.
const LIVING: f64 = 500.0;

#[test]
fn served_kpis_are_the_sums_of_the_served_minute_trajectory() {
    let case = TestCase::house(&common::defaults());
    let url = common::start(vec![case.clone()], ServeSettings::default());
    // BOPTEST's select answers `{"testid"}` bare, outside the worker's envelope.
    let id = answer("POST", &format!("{url}/testcases/fsid_house/select"), None)["testid"]
        .as_str()
        .unwrap()
        .to_string();
    let init = json!({"start_time": START, "warmup_period": 86_400.0});
    call("PUT", &format!("{url}/initialize/{id}"), Some(init));
    let heat = json!({"oveHeaZon_living_u": LIVING, "oveHeaZon_living_activate": 1});
    for _ in 0..HOURS {
        call("POST", &format!("{url}/advance/{id}"), Some(heat.clone()));
    }
    let served = call("GET", &format!("{url}/kpi/{id}"), None);

    let mut names = Vec::new();
    for z in &case.zones {
        names.push(format!("reaTZon_{z}_y"));
        names.push(format!("reaQHea_{z}_y"));
    }
    let end = START + HOURS as f64 * 3600.0;
    let body = json!({"point_names": names, "start_time": START, "final_time": end});
    let results = call("PUT", &format!("{url}/results/{id}"), Some(body));
    let time = numbers(&results["time"]);
    assert_eq!(time.len(), HOURS * 60 + 1, "a row every minute, both ends");

    let mut discomfort = 0.0; // K h, all zones
    let mut energy = 0.0; // kWh, all zones
    for z in &case.zones {
        let kelvin = numbers(&results[format!("reaTZon_{z}_y")]);
        let watts = numbers(&results[format!("reaQHea_{z}_y")]);
        let outside = |k: usize| {
            let (low, high) = comfort(time[k]);
            let t = kelvin[k] - 273.15;
            (low - t).max(0.0) + (t - high).max(0.0)
        };
        let mut zone_energy = 0.0;
        for k in 1..time.len() {
            let dt = time[k] - time[k - 1];
            discomfort += 0.5 * (outside(k - 1) + outside(k)) * dt / 3600.0;
            // reaQHea at a row: the mean heat over the minute that ends there.
            zone_energy += watts[k] * dt / 3.6e6;
        }
        if z == "living" {
            let by_hand = LIVING * HOURS as f64 / 1000.0;
            close(zone_energy, by_hand, "the living room's heat, kWh");
        }
        energy += zone_energy;
    }
    let tdis_tot = discomfort / case.zones.len() as f64;
    let ener_tot = energy / case.floor_area;
    let cost_tot = 0.25 * energy / case.floor_area; // boptest/testcases/house.toml's constant price
    assert!(
        tdis_tot > 0.1,
        "the 07:00 rise to 21 degC is missed: {tdis_tot} K h"
    );
    close(served["tdis_tot"].as_f64().unwrap(), tdis_tot, "tdis_tot");
    close(served["ener_tot"].as_f64().unwrap(), ener_tot, "ener_tot");
    close(served["cost_tot"].as_f64().unwrap(), cost_tot, "cost_tot");
}

/// The test case's comfort (mpc's default schedule, as boptest/testcases/house.toml
/// and the README give it), degC: 21-24 on weekdays 07:00-22:00, 20-25 on
/// weekends 09:00-23:00, 17-26 otherwise.
fn comfort(t: f64) -> (f64, f64) {
    let day = (t / 86_400.0).floor();
    let hour = (t - day * 86_400.0) / 3600.0;
    let weekend = (day as i64).rem_euclid(7) >= 5;
    match (weekend, hour) {
        (false, h) if (7.0..22.0).contains(&h) => (21.0, 24.0),
        (true, h) if (9.0..23.0).contains(&h) => (20.0, 25.0),
        _ => (17.0, 26.0),
    }
}

fn close(served: f64, here: f64, what: &str) {
    assert!(
        (served - here).abs() <= 1e-9 * here.abs().max(1e-3),
        "{what}: served {served}, from the trajectory {here}"
    );
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// A call that must succeed; its payload (BOPTEST's envelope opened).
/// The payload of a worker's answer (`{status, message, payload}`).
fn call(method: &str, url: &str, body: Option<Value>) -> Value {
    answer(method, url, body)["payload"].clone()
}

/// The answer's body as JSON, after a 200.
fn answer(method: &str, url: &str, body: Option<Value>) -> Value {
    let agent: ureq::Agent = ureq::Agent::config_builder()
        .http_status_as_error(false)
        .timeout_global(Some(Duration::from_secs(120)))
        .build()
        .into();
    let mut r = match (method, body) {
        ("GET", _) => agent.get(url).call(),
        ("POST", Some(b)) => agent.post(url).send_json(b),
        ("POST", None) => agent.post(url).send_empty(),
        ("PUT", Some(b)) => agent.put(url).send_json(b),
        _ => unreachable!(),
    }
    .unwrap();
    let status = r.status().as_u16();
    let text = r.body_mut().read_to_string().unwrap();
    assert_eq!(status, 200, "{method} {url}: {text}");
    serde_json::from_str(&text).unwrap()
}
