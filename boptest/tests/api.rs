//! The server over loopback, as a client meets it: the error cases leave
//! the test running, a failing or panicking plant ends its own test only,
//! the limits (tests at once, idle time, body size) hold.

mod common;

use std::sync::Arc;
use std::time::Duration;

use boptest::{ServeSettings, TestCase};
use closed_loop::plant::{Plant, PlantError};
use common::defaults;
use serde_json::{json, Value};

/// The house, whose plant fails (or panics) at its `after`-th advance.
struct Breaking {
    inner: Box<dyn Plant + Send>,
    left: usize,
    panic: bool,
}

impl Plant for Breaking {
    fn outputs(&self) -> &[String] {
        self.inner.outputs()
    }
    fn inputs(&self) -> &[String] {
        self.inner.inputs()
    }
    fn time(&self) -> f64 {
        self.inner.time()
    }
    fn read(&mut self) -> Result<Vec<f64>, PlantError> {
        self.inner.read()
    }
    fn advance(&mut self, interval: f64, inputs: &[f64]) -> Result<(), PlantError> {
        if self.left == 0 {
            if self.panic {
                panic!("the test plant panics");
            }
            return Err(PlantError("the test plant fails".into()));
        }
        self.left -= 1;
        self.inner.advance(interval, inputs)
    }
}

fn breaking(house: &TestCase, name: &str, after: usize, panic: bool) -> TestCase {
    let mut case = house.clone();
    case.name = name.into();
    let make = house.plant.clone();
    case.plant = Arc::new(move |start| {
        Ok(Box::new(Breaking {
            inner: make(start)?,
            left: after,
            panic,
        }) as Box<dyn Plant + Send>)
    });
    case
}

fn start(settings: ServeSettings) -> String {
    let house = TestCase::house(&defaults());
    let cases = vec![
        breaking(&house, "fails", 90, false),
        breaking(&house, "panics", 90, true),
        house,
    ];
    common::start(cases, settings)
}

fn agent() -> ureq::Agent {
    ureq::Agent::config_builder()
        .http_status_as_error(false)
        .timeout_global(Some(Duration::from_secs(120)))
        .build()
        .into()
}

/// (HTTP status, the envelope) of a call; `body` None: no body.
fn call(method: &str, url: &str, body: Option<Value>) -> (u16, Value) {
    let a = agent();
    let mut r = match (method, body) {
        ("GET", _) => a.get(url).call(),
        ("POST", Some(b)) => a.post(url).send_json(b),
        ("POST", None) => a.post(url).send_empty(),
        ("PUT", Some(b)) => a.put(url).send_json(b),
        ("PUT", None) => a.put(url).send_empty(),
        _ => unreachable!(),
    }
    .unwrap();
    let status = r.status().as_u16();
    let text = r.body_mut().read_to_string().unwrap();
    (
        status,
        serde_json::from_str(&text).unwrap_or(Value::String(text)),
    )
}

fn select(url: &str, case: &str) -> String {
    let (s, b) = call("POST", &format!("{url}/testcases/{case}/select"), None);
    assert_eq!(s, 200, "{b}");
    assert_eq!(
        b.as_object().unwrap().len(),
        1,
        "BOPTEST's {{\"testid\"}} alone: {b}"
    );
    b["testid"].as_str().unwrap().to_string()
}

fn initialize(url: &str, id: &str) -> Value {
    let (s, b) = call(
        "PUT",
        &format!("{url}/initialize/{id}"),
        Some(json!({"start_time": 864000, "warmup_period": 0})),
    );
    assert_eq!(s, 200, "{b}");
    b["payload"].clone()
}

/// 400 as BOPTEST's web layer answers a testid that is no running test:
/// express-validator's list of errors.
fn invalid_testid(r: (u16, Value), id: &str) {
    let (s, b) = r;
    assert_eq!(s, 400, "{b}");
    assert_eq!(
        b["errors"][0]["msg"],
        format!("Invalid testid: {id}"),
        "{b}"
    );
    assert_eq!(b["errors"][0]["path"], "testid", "{b}");
}

/// 400 with BOPTEST's envelope and a message containing `says`.
fn refused(r: (u16, Value), says: &str) {
    let (s, b) = r;
    assert_eq!(s, 400, "{b}");
    assert_eq!(b["status"], 400);
    let m = b["message"].as_str().unwrap();
    assert!(m.contains(says), "`{m}` should say `{says}`");
}

#[test]
fn bad_requests_get_400_and_the_test_runs_on() {
    let url = start(ServeSettings::default());
    let id = select(&url, "fsid_house");
    invalid_testid(
        call("GET", &format!("{url}/kpi/nosuchtest"), None),
        "nosuchtest",
    );
    invalid_testid(
        call(
            "PUT",
            &format!("{url}/step/nosuchtest"),
            Some(json!({"step": "x"})),
        ),
        "nosuchtest",
    );
    let adv = format!("{url}/advance/{id}");
    refused(call("POST", &adv, Some(json!({}))), "not initialized");
    let init = format!("{url}/initialize/{id}");
    refused(
        call("PUT", &init, Some(json!({"start_time": 0}))),
        "missing argument `warmup_period`",
    );
    refused(
        call(
            "PUT",
            &init,
            Some(json!({"start_time": "noon", "warmup_period": 0})),
        ),
        "`start_time` = \"noon\": expected",
    );
    refused(
        call(
            "PUT",
            &init,
            Some(json!({"start_time": -5, "warmup_period": 0})),
        ),
        "start_time = -5",
    );
    // Past ten years a minute's step would soon not move the time (at 1e308 it never does).
    refused(
        call(
            "PUT",
            &init,
            Some(json!({"start_time": 1e308, "warmup_period": 0})),
        ),
        "start_time = 1e308: expected 0 to",
    );
    refused(
        call("PUT", &format!("{url}/step/{id}"), Some(json!({"step": 0}))),
        "step = 0",
    );
    let y0 = initialize(&url, &id);
    assert_eq!(y0["time"], 864000.0);
    refused(
        call(
            "POST",
            &adv,
            Some(json!({"oveHeaZon_living_u": "lots", "oveHeaZon_living_activate": 1})),
        ),
        "`oveHeaZon_living_u` = \"lots\": expected heat in W",
    );
    refused(
        call(
            "POST",
            &adv,
            Some(json!({"oveHeaZon_living_u": 5, "oveHeaZon_living_activate": 2})),
        ),
        "`oveHeaZon_living_activate` = 2: expected 0 or 1",
    );
    refused(
        call("POST", &adv, Some(json!({"oveHeaZon_living_activate": 1}))),
        "missing argument `oveHeaZon_living_u`",
    );
    refused(
        call("POST", &adv, Some(json!({"oveHeaZon_attic_u": 1}))),
        "Unexpected input variable: oveHeaZon_attic_u",
    );
    refused(
        call(
            "PUT",
            &format!("{url}/scenario/{id}"),
            Some(json!({"electricity_price": "free"})),
        ),
        "electricity_price = `free`: expected constant, dynamic or highly_dynamic",
    );
    refused(
        call(
            "PUT",
            &format!("{url}/forecast/{id}"),
            Some(json!({"point_names": ["Nope"], "horizon": 3600, "interval": 600})),
        ),
        "`Nope` is not a forecast point",
    );
    // Still the same test, still where it was: an hour further after one good call.
    let (s, b) = call(
        "POST",
        &adv,
        Some(json!({"oveHeaZon_living_u": 1500, "oveHeaZon_living_activate": 1})),
    );
    assert_eq!(s, 200, "{b}");
    assert_eq!(b["payload"]["time"], 864000.0 + 3600.0);
    assert_eq!(b["payload"]["oveHeaZon_living_u"], 1500.0);
    assert_eq!(b["payload"]["oveHeaZon_living_activate"], 1);
    assert_eq!(b["payload"]["oveHeaZon_kitchen_activate"], 0);
    // Past its limit a value is held there, with BOPTEST's warning, and the test goes on.
    let (s, b) = call(
        "POST",
        &adv,
        Some(json!({"oveHeaZon_living_u": 2500, "oveHeaZon_living_activate": "true"})),
    );
    assert_eq!(s, 200, "{b}");
    assert_eq!(b["payload"]["time"], 864000.0 + 7200.0);
    assert_eq!(b["payload"]["oveHeaZon_living_u"], 2000.0);
    assert!(
        b["message"]
            .as_str()
            .unwrap()
            .contains("WARNING: value of 2500 for oveHeaZon_living_u is above maximum of 2000"),
        "{b}"
    );
    let (s, b) = call("POST", &format!("{url}/testcases/nope/select"), None);
    assert_eq!(s, 404, "{b}");
    assert!(b.as_str().unwrap().contains("no test case `nope`"), "{b}");
}

#[test]
fn a_plant_that_fails_or_panics_ends_its_own_test_only() {
    let url = start(ServeSettings::default());
    let good = select(&url, "fsid_house");
    initialize(&url, &good);
    for case in ["fails", "panics"] {
        let id = select(&url, case);
        initialize(&url, &id);
        // 90 one-minute steps are fine; the second hour breaks.
        let adv = format!("{url}/advance/{id}");
        assert_eq!(call("POST", &adv, None).0, 200);
        let (s, b) = call("POST", &adv, None);
        assert_eq!(s, 500, "{b}");
        assert_eq!(b["status"], 500);
        assert!(b["message"].as_str().unwrap().contains("is stopped"), "{b}");
        invalid_testid(call("GET", &format!("{url}/status/{id}"), None), &id);
    }
    let (s, b) = call("POST", &format!("{url}/advance/{good}"), None);
    assert_eq!(s, 200, "the other test runs on: {b}");
}

#[test]
fn limits_on_tests_idle_time_and_bodies() {
    let url = start(ServeSettings {
        max_tests: 2,
        idle_timeout: Duration::from_millis(300),
        body_limit: 1024,
    });
    let a = select(&url, "fsid_house");
    let _b = select(&url, "fsid_house");
    let (s, b) = call("POST", &format!("{url}/testcases/fsid_house/select"), None);
    assert_eq!(s, 503, "{b}");
    assert!(b.as_str().unwrap().contains("--max-tests"), "{b}");
    let big = json!({"point_names": vec!["TDryBul"; 200], "horizon": 0, "interval": 1});
    let (s, b) = call("PUT", &format!("{url}/forecast/{a}"), Some(big));
    assert_eq!(s, 413, "a body over the limit: {b}");
    assert!(
        b.as_str()
            .unwrap()
            .contains("over the server's limit of 1024 bytes"),
        "{b}"
    );
    // Every call touches its test, so look only once, after the timeout and a sweep.
    std::thread::sleep(Duration::from_millis(1500));
    invalid_testid(call("GET", &format!("{url}/status/{a}"), None), &a);
    select(&url, "fsid_house");
}

#[test]
fn scenario_time_periods_start_and_end_the_test() {
    let url = start(ServeSettings::default());
    let id = select(&url, "fsid_house");
    let (s, b) = call(
        "PUT",
        &format!("{url}/scenario/{id}"),
        Some(json!({"time_period": "peak_heat_day", "electricity_price": "highly_dynamic"})),
    );
    assert_eq!(s, 200, "{b}");
    assert_eq!(b["payload"]["time_period"]["time"], 345600.0);
    let (_, b) = call("GET", &format!("{url}/scenario/{id}"), None);
    assert_eq!(b["payload"]["electricity_price"], "highly_dynamic");
    assert_eq!(b["payload"]["time_period"], "peak_heat_day");
    // Unactivated all the way: the baseline thermostat heats.
    call(
        "PUT",
        &format!("{url}/step/{id}"),
        Some(json!({"step": 86400 * 7})),
    );
    let (s, b) = call("POST", &format!("{url}/advance/{id}"), None);
    assert_eq!(s, 200, "{b}");
    let (s, b) = call("POST", &format!("{url}/advance/{id}"), None);
    assert_eq!(s, 200, "{b}");
    assert_eq!(b["payload"]["time"], 345600.0 + 14.0 * 86400.0);
    let (s, b) = call("POST", &format!("{url}/advance/{id}"), None);
    assert_eq!(s, 200, "{b}");
    assert!(
        b["message"]
            .as_str()
            .unwrap()
            .contains("end of the test case's time period"),
        "{b}"
    );
    assert_eq!(b["payload"], json!({}));
    let (_, k) = call("GET", &format!("{url}/kpi/{id}"), None);
    assert!(
        k["payload"]["ener_tot"].as_f64().unwrap() > 1.0,
        "the baseline heated: {k}"
    );
    assert!(k["payload"]["idis_tot"].is_null());
}

/// The peak heat period is around the coldest day of the weather, as its file says.
#[test]
fn the_peak_heat_day_is_the_coldest() {
    let d = defaults();
    let case = TestCase::house(&d);
    let mean = |day: usize| -> f64 {
        (0..24)
            .map(|h| d.weather.at((day * 24 + h) as f64 * 3600.0).dry_bulb)
            .sum::<f64>()
            / 24.0
    };
    let coldest = (0..365)
        .min_by(|&a, &b| mean(a).total_cmp(&mean(b)))
        .unwrap();
    let p = &case.time_periods["peak_heat_day"];
    assert_eq!(
        p.start,
        (coldest as f64 - 7.0) * 86400.0,
        "coldest day {coldest}"
    );
}

/// The forecast of a test with an uncertainty scenario: reproducible by
/// seed, different for another seed or level, errors of the size BOPTEST's
/// models give (the first hour's dry-bulb error has sd K0), the truth when
/// no uncertainty is asked, and a bad level refused.
#[test]
fn uncertain_forecasts_are_seeded_and_sized_by_their_level() {
    let url = start(ServeSettings::default());
    let id = select(&url, "fsid_house");
    initialize(&url, &id);
    let scenario = format!("{url}/scenario/{id}");
    let forecast = |points: Value| -> Value {
        let (s, b) = call(
            "PUT",
            &format!("{url}/forecast/{id}"),
            Some(json!({"point_names": points, "horizon": 86400, "interval": 1800})),
        );
        assert_eq!(s, 200, "{b}");
        b["payload"].clone()
    };
    let series = |p: &Value, name: &str| -> Vec<f64> {
        p[name]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    let truth = forecast(json!(["TDryBul", "HGloHor"]));
    let set = |body: Value| {
        let (s, b) = call("PUT", &scenario, Some(body));
        assert_eq!(s, 200, "{b}");
    };
    set(json!({"temperature_uncertainty": "high", "solar_uncertainty": "medium", "seed": 7}));
    let a = forecast(json!(["TDryBul", "HGloHor"]));
    let b = forecast(json!(["TDryBul", "HGloHor"]));
    assert_eq!(a, b, "the same seed, the same forecast");
    let t = series(&a, "TDryBul");
    assert_eq!(t.len(), 49);
    assert_ne!(t, series(&truth, "TDryBul"));
    let g = series(&a, "HGloHor");
    for (g, truth) in g.iter().zip(series(&truth, "HGloHor")) {
        assert!(*g >= 0.2 * truth - 1e-9 && *g <= 2.0 * truth + 1e-9);
    }
    let (_, got) = call("GET", &scenario, None);
    assert_eq!(got["payload"]["temperature_uncertainty"], "high");
    assert_eq!(got["payload"]["seed"], 7);
    set(json!({"seed": 8}));
    assert_ne!(forecast(json!(["TDryBul"])), forecast_with(&a, "TDryBul"));

    // The first hour's error over many seeds: BOPTEST's low level, F0 0 and K0 0.6 K.
    set(json!({"temperature_uncertainty": "low"}));
    let t0 = series(&truth, "TDryBul")[0];
    let first: Vec<f64> = (0..200)
        .map(|seed| {
            set(json!({"seed": seed}));
            t0 - series(&forecast(json!(["TDryBul"])), "TDryBul")[0]
        })
        .collect();
    let mean = first.iter().sum::<f64>() / 200.0;
    let sd = (first.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / 199.0).sqrt();
    assert!(mean.abs() < 4.0 * 0.6 / 200f64.sqrt(), "mean {mean}");
    assert!((sd / 0.6 - 1.0).abs() < 0.2, "sd {sd}");

    set(json!({"temperature_uncertainty": "null", "solar_uncertainty": "null"}));
    assert_eq!(forecast(json!(["TDryBul", "HGloHor"])), truth);
    refused(
        call(
            "PUT",
            &scenario,
            Some(json!({"solar_uncertainty": "extreme"})),
        ),
        "solar_uncertainty = `extreme`: expected low, medium, high or null",
    );
    refused(
        call("PUT", &scenario, Some(json!({"seed": -1}))),
        "seed = -1: expected a whole number",
    );
}

/// Just one point of a forecast payload, with its time.
fn forecast_with(p: &Value, name: &str) -> Value {
    json!({"time": p["time"], name: p[name]})
}

/// `GET /kpi` keeps its sums between calls: a client that asks at every step
/// gets what one that asks once at the end gets, and a price scenario set in
/// the middle costs the whole history at the new price, as BOPTEST does.
#[test]
fn kpis_asked_at_every_step_are_those_asked_once() {
    let url = start(ServeSettings::default());
    let ids: Vec<String> = (0..3).map(|_| select(&url, "fsid_house")).collect();
    for id in &ids {
        initialize(&url, id);
    }
    let kpi = |id: &str| call("GET", &format!("{url}/kpi/{id}"), None).1["payload"].clone();
    let (every_step, once, constant) = (&ids[0], &ids[1], &ids[2]);
    for step in 0..12 {
        if step == 6 {
            for id in [every_step, once] {
                let body = json!({"electricity_price": "highly_dynamic"});
                let (s, b) = call("PUT", &format!("{url}/scenario/{id}"), Some(body));
                assert_eq!(s, 200, "{b}");
            }
        }
        for id in &ids {
            let (s, b) = call("POST", &format!("{url}/advance/{id}"), None);
            assert_eq!(s, 200, "{b}");
        }
        kpi(every_step);
    }
    let without_time = |mut k: Value| {
        k.as_object_mut().unwrap().remove("time_rat");
        k
    };
    let (a, b, c) = (kpi(every_step), kpi(once), kpi(constant));
    assert_eq!(without_time(a.clone()), without_time(b));
    assert_eq!(
        a["ener_tot"], c["ener_tot"],
        "the same plant, the same heat"
    );
    assert!(a["ener_tot"].as_f64().unwrap() > 0.0, "{a}");
    assert_ne!(
        a["cost_tot"], c["cost_tot"],
        "the new price over the whole history"
    );
}
