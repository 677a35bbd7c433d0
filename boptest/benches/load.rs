//! Load on loopback: 8 concurrent tests of the built-in house, each
//! advanced one hour per call (every zone activated), through the whole
//! HTTP path (ureq client, axum server, the plant on the blocking pool).
//! Bounded: 250 calls per test or 60 s, whichever comes first.
//! Run: `cargo bench -p boptest --bench load`.

use std::path::Path;
use std::time::{Duration, Instant};

use boptest::{Defaults, ServeSettings, TestCase};
use serde_json::{json, Value};

const TESTS: usize = 8;
const CALLS: usize = 250;
const LIMIT: Duration = Duration::from_secs(60);

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let case = TestCase::house(&Defaults {
        building: emulator::Building::read(&root.join("datasets/house.toml")).unwrap(),
        weather: weather::Weather::read(&root.join("datasets/weather/Uccle.TMY")).unwrap(),
    });
    let zones = case.zones.clone();
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("http://{}", listener.local_addr().unwrap());
    listener.set_nonblocking(true).unwrap();
    std::thread::spawn(move || {
        let rt = tokio::runtime::Runtime::new().unwrap();
        rt.block_on(async move {
            let l = tokio::net::TcpListener::from_std(listener).unwrap();
            let settings = ServeSettings {
                max_tests: TESTS,
                ..ServeSettings::default()
            };
            boptest::serve(l, vec![case], settings).await.unwrap();
        });
    });
    let mut u = serde_json::Map::new();
    for z in &zones {
        u.insert(format!("oveHeaZon_{z}_u"), json!(800.0));
        u.insert(format!("oveHeaZon_{z}_activate"), json!(1));
    }
    let u = Value::Object(u);
    let started = Instant::now();
    let workers: Vec<_> = (0..TESTS)
        .map(|_| {
            let (url, u) = (url.clone(), u.clone());
            std::thread::spawn(move || run_test(&url, &u, started))
        })
        .collect();
    let calls: usize = workers.into_iter().map(|w| w.join().unwrap()).sum();
    let seconds = started.elapsed().as_secs_f64();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let rate = calls as f64 / seconds;
    println!(
        "{TESTS} tests, {calls} one-hour advance calls in {seconds:.2} s: {rate:.0} calls/s, {:.0} per core ({cores} cores)",
        rate / cores as f64
    );
}

/// One test: select, initialize, advance until the count or the time limit; the calls made.
fn run_test(url: &str, u: &Value, started: Instant) -> usize {
    let agent: ureq::Agent = ureq::Agent::config_builder()
        .timeout_global(Some(Duration::from_secs(60)))
        .build()
        .into();
    let mut r = agent
        .post(format!("{url}/testcases/fsid_house/select"))
        .send_empty()
        .unwrap();
    let body: Value = r.body_mut().read_json().unwrap();
    let id = body["payload"]["testid"].as_str().unwrap().to_string();
    agent
        .put(format!("{url}/initialize/{id}"))
        .send_json(json!({"start_time": 864000, "warmup_period": 0}))
        .unwrap();
    let advance = format!("{url}/advance/{id}");
    let mut calls = 0;
    while calls < CALLS && started.elapsed() < LIMIT {
        let mut r = agent.post(&advance).send_json(u).unwrap();
        let _ = r.body_mut().read_to_string().unwrap();
        calls += 1;
    }
    agent.put(format!("{url}/stop/{id}")).send_empty().unwrap();
    calls
}
