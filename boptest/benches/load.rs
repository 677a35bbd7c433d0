//! Load on loopback: 8 concurrent tests of the built-in house, each
//! advanced one hour per call (every zone activated), through the whole
//! HTTP path (ureq clients, axum server, the plant on the blocking pool).
//! Bounded: 250 calls per test or 60 s, whichever comes first.
//!
//! Measured twice. First with the server in its own process, as BOPTEST's
//! clients (Python, Julia) run beside it: the bench starts itself again as
//! the server (`boptest::run`, what `fsid serve` runs), or the `fsid`
//! binary that `FSID_SERVE` names (`fsid serve --bind 127.0.0.1:0`), and
//! reports the calls per second by wall, the server process's CPU time per
//! call (from `/proc/PID/stat`: the target's "per core" is calls per
//! server CPU-second) and the clients' CPU apart. Then with the server in
//! this process, as before (clients and server in one CPU figure).
//! Run: `cargo bench -p fsid-boptest --bench load`.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use boptest::{Defaults, ServeSettings, TestCase};
use serde_json::{json, Value};

const TESTS: usize = 8;
const CALLS: usize = 250;
const LIMIT: Duration = Duration::from_secs(60);
/// Set in the environment of the bench started again as the server.
const SERVER_ROLE: &str = "FSID_LOAD_SERVER";

fn main() {
    let case = house();
    if std::env::var_os(SERVER_ROLE).is_some() {
        serve(case);
        return;
    }
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!("load average before: {}", load.trim());
    let zones = case.zones.clone();
    out_of_process(&zones);
    in_process(case, &zones);
}

fn house() -> TestCase {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    TestCase::house(&Defaults {
        building: emulator::Building::read(&root.join("datasets/house.toml")).unwrap(),
        weather: weather::Weather::read(&root.join("datasets/weather/Uccle.TMY")).unwrap(),
        kinds: vec![],
    })
}

/// The server role: `fsid serve`'s server on a free loopback port (it prints its address).
fn serve(case: TestCase) {
    let settings = ServeSettings {
        max_tests: TESTS,
        ..ServeSettings::default()
    };
    let bind = "127.0.0.1:0".parse().unwrap();
    boptest::run(bind, vec![case], settings).unwrap();
}

/// The server as its own process: this bench again, or `$FSID_SERVE serve`.
fn spawn_server() -> (Child, String) {
    let mut command = match std::env::var_os("FSID_SERVE") {
        Some(fsid) => {
            let mut c = Command::new(fsid);
            c.args(["serve", "--bind", "127.0.0.1:0", "--max-tests", "8"]);
            c
        }
        None => {
            let mut c = Command::new(std::env::current_exe().unwrap());
            c.env(SERVER_ROLE, "1");
            c
        }
    };
    let mut child = command
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("the server starts");
    let stdout = child.stdout.take().unwrap();
    let url = BufReader::new(stdout)
        .lines()
        .map_while(Result::ok)
        .find_map(|l| l.find("http://").map(|i| l[i..].trim().to_string()))
        .expect("the server prints the address it serves on");
    (child, url)
}

fn out_of_process(zones: &[String]) {
    let (mut child, url) = spawn_server();
    let (server0, clients0) = (process_cpu(child.id()), own_cpu());
    let (calls, seconds) = run_load(&url, zones);
    let (server, clients) = (process_cpu(child.id()) - server0, own_cpu() - clients0);
    child.kill().ok();
    child.wait().ok();
    let n = calls as f64;
    println!(
        "server in its own process: {TESTS} tests, {calls} one-hour advance calls in {seconds:.2} s: \
         {:.0} calls/s by wall; server CPU {server:.2} s ({:.0} us a call, {:.0} calls per server CPU-second); \
         clients CPU {clients:.2} s ({:.0} us a call)",
        n / seconds,
        server / n * 1e6,
        n / server,
        clients / n * 1e6,
    );
}

fn in_process(case: TestCase, zones: &[String]) {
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
    let cpu0 = own_cpu();
    let (calls, seconds) = run_load(&url, zones);
    let cpu = own_cpu() - cpu0;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let rate = calls as f64 / seconds;
    println!(
        "server in this process: {TESTS} tests, {calls} one-hour advance calls in {seconds:.2} s: \
         {rate:.0} calls/s, {:.0} per core by wall ({cores} cores); CPU {cpu:.2} s, clients included \
         ({:.0} calls per CPU-second)",
        rate / cores as f64,
        calls as f64 / cpu,
    );
}

/// The eight tests at once against `url`: the advance calls made and the wall seconds.
fn run_load(url: &str, zones: &[String]) -> (usize, f64) {
    let mut u = serde_json::Map::new();
    for z in zones {
        u.insert(format!("oveHeaZon_{z}_u"), json!(800.0));
        u.insert(format!("oveHeaZon_{z}_activate"), json!(1));
    }
    let u = Value::Object(u);
    let started = Instant::now();
    let workers: Vec<_> = (0..TESTS)
        .map(|_| {
            let (url, u) = (url.to_string(), u.clone());
            std::thread::spawn(move || run_test(&url, &u, started))
        })
        .collect();
    let done: Vec<(usize, String)> = workers.into_iter().map(|w| w.join().unwrap()).collect();
    let seconds = started.elapsed().as_secs_f64();
    // The same tests, so the same answers: one is printed, to compare builds by.
    println!("  the last test's end: {}", done[TESTS - 1].1);
    (done.iter().map(|d| d.0).sum(), seconds)
}

/// One test: select, initialize, advance until the count or the time
/// limit; the calls made, and the last answer's time, zone temperatures
/// and KPIs.
fn run_test(url: &str, u: &Value, started: Instant) -> (usize, String) {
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
    let (mut calls, mut last) = (0, String::new());
    while calls < CALLS && started.elapsed() < LIMIT {
        let mut r = agent.post(&advance).send_json(u).unwrap();
        last = r.body_mut().read_to_string().unwrap();
        calls += 1;
    }
    let kpi: Value = agent
        .get(format!("{url}/kpi/{id}"))
        .call()
        .unwrap()
        .body_mut()
        .read_json()
        .unwrap();
    agent.put(format!("{url}/stop/{id}")).send_empty().unwrap();
    (calls, end_of_test(&last, &kpi["payload"]))
}

/// The time, the sum of the zone temperatures (K) and the KPIs of a test's end.
fn end_of_test(last: &str, kpi: &Value) -> String {
    let answer: Value = serde_json::from_str(last).unwrap();
    let y = answer["payload"].as_object().unwrap();
    let sum: f64 = y
        .iter()
        .filter(|(k, _)| k.starts_with("reaTZon_"))
        .map(|(_, v)| v.as_f64().unwrap())
        .sum();
    format!(
        "t = {} s, the zone temperatures' sum {sum:.9} K, tdis_tot {}, ener_tot {}, cost_tot {}",
        y["time"], kpi["tdis_tot"], kpi["ener_tot"], kpi["cost_tot"]
    )
}

/// User plus system seconds of process `pid` so far, all its threads (`/proc/PID/stat`).
fn process_cpu(pid: u32) -> f64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).expect("/proc/PID/stat");
    // The fields after the command's closing parenthesis: state first, utime the 12th, stime the 13th.
    let rest = &stat[stat.rfind(')').expect("a command in parentheses") + 1..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = fields[11].parse::<f64>().unwrap() + fields[12].parse::<f64>().unwrap();
    // SAFETY: sysconf only reads a configuration value.
    let per_second = unsafe { libc::sysconf(libc::_SC_CLK_TCK) } as f64;
    ticks / per_second
}

/// User plus system seconds of this process so far (getrusage).
fn own_cpu() -> f64 {
    // SAFETY: getrusage fills the struct it is given; zeroed is a valid rusage.
    let mut r: libc::rusage = unsafe { std::mem::zeroed() };
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut r) };
    let s = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    s(r.ru_utime) + s(r.ru_stime)
}
