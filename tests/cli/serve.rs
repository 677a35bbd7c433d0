//! `fsid serve` as BOPTEST's users meet it: started on a free loopback
//! port, driven by a Python client written as BOPTEST's examples are
//! (`scripts/boptest_client.py`, with `requests`), whose KPIs and
//! measurements must equal an in-process run of the same plant with the
//! same inputs (mpc's closed loop, not the server's code); by BOPTEST's
//! own two clients' calls in their order with every body checked against
//! BOPTEST's shapes (`scripts/boptest_reference_clients.py`); and by a
//! long test whose results and memory are checked (`scripts/boptest_results_memory.py`).

use crate::common;

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::Duration;

use boptest::price::Scenario;
use boptest::{Defaults, TestCase};
use mpc::comfort::ComfortSchedule;
use mpc::controller::{Controller, ControllerError};
use mpc::controllers::thermostat::Thermostat;
use mpc::kpi::KpiCalculator;
use mpc::plant::Plant;
use mpc::simulation::{Simulation, SimulationSettings};
use plants::emulator::EmulatorPlant;
use serde_json::Value;

/// `fsid serve` on a free port, killed when dropped.
struct Server {
    child: Child,
    url: String,
}

fn python_with_requests() {
    let check = Command::new("python3")
        .args(["-c", "import requests"])
        .output();
    assert!(
        check.is_ok_and(|o| o.status.success()),
        "this test needs Python 3 with `requests` (.ci/run installs it: pip install requests)"
    );
}

/// A script of scripts/ run with `args`, which must succeed; its stdout.
fn run_script(script: &str, args: &[&str]) -> String {
    python_with_requests();
    let out = Command::new("timeout")
        .arg("300")
        .arg("python3")
        .arg(root().join("scripts").join(script))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{script}: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

impl Server {
    fn start() -> Server {
        Self::start_with(&[], &[])
    }

    /// `fsid serve` with `args` beside `--bind` and `env` in its environment.
    fn start_with(args: &[&str], env: &[(&str, &Path)]) -> Server {
        let mut child = Command::new(env!("CARGO_BIN_EXE_fsid"))
            .args(["serve", "--bind", "127.0.0.1:0"])
            .args(args)
            .envs(env.iter().copied())
            .stdout(Stdio::piped())
            .spawn()
            .expect("fsid serve starts");
        let stdout = child.stdout.take().unwrap();
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            let mut line = String::new();
            let _ = BufReader::new(stdout).read_line(&mut line);
            let _ = tx.send(line);
        });
        let line = rx
            .recv_timeout(Duration::from_secs(60))
            .expect("fsid serve prints its address within a minute");
        let url = line
            .trim()
            .rsplit(' ')
            .next()
            .filter(|u| u.starts_with("http://"))
            .unwrap_or_else(|| panic!("no address in `{line}`"))
            .to_string();
        Server { child, url }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The client's inputs again, one row per step.
struct Replay {
    u: Vec<Vec<f64>>,
    k: usize,
}

impl Controller for Replay {
    fn control(&mut self, _t: f64, _measured: &[f64]) -> Result<Vec<f64>, ControllerError> {
        self.k += 1;
        Ok(self.u[self.k - 1].clone())
    }
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn house() -> TestCase {
    TestCase::house(&Defaults {
        building: emulator::Building::read(&root().join("datasets/house.toml")).unwrap(),
        weather: weather::Weather::read(&root().join("datasets/weather/Uccle.TMY")).unwrap(),
        kinds: vec![],
    })
}

fn settings(end: f64, step: f64) -> SimulationSettings {
    SimulationSettings {
        end,
        step,
        substep: 60.0,
        noise: 0.0,
        reading: step,
        seed: 1,
    }
}

/// The client's run in process: the baseline thermostat at every minute of
/// the warm-up, then the client's heat held over each step.
fn in_process(case: &TestCase, run: &Value) -> (mpc::kpi::Kpis, Vec<f64>) {
    let (start, warmup, step) = (
        run["start"].as_f64().unwrap(),
        run["warmup"].as_f64().unwrap(),
        run["step"].as_f64().unwrap(),
    );
    // The client's rows are in its own zone order (the JSON object's); the plant's is the house's.
    let sent: Vec<Vec<f64>> = serde_json::from_value(run["u"].clone()).unwrap();
    let order: Vec<String> = serde_json::from_value(run["zones"].clone()).unwrap();
    let column = |zone: &String| order.iter().position(|z| z == zone).unwrap();
    let u: Vec<Vec<f64>> = sent
        .iter()
        .map(|row| case.zones.iter().map(|z| row[column(z)]).collect())
        .collect();
    let n = case.zones.len();
    let building = emulator::Building::read(&root().join("datasets/house.toml")).unwrap();
    let plant = EmulatorPlant::new(building, case.weather.clone(), start - warmup, case.initial);
    let kpis = |price| {
        KpiCalculator::new(
            ComfortSchedule::default(),
            price,
            case.floor_area,
            case.zones.clone(),
            step,
        )
    };
    let thermostat = Thermostat::new(ComfortSchedule::default(), n, case.baseline_power);
    let mut warm = Simulation::new(
        plant,
        thermostat,
        settings(start, 60.0),
        kpis(mpc::price::Price::Constant(0.0)),
    );
    warm.run(&mut || {});
    let end = start + u.len() as f64 * step;
    let price = case
        .prices
        .price(Scenario::from_name(run["scenario"].as_str().unwrap()).unwrap());
    let mut sim = Simulation::new(
        warm.plant,
        Replay { u, k: 0 },
        settings(end, step),
        kpis(price),
    );
    let outcome = sim.run(&mut || {});
    assert_eq!(outcome.stop, mpc::simulation::Stop::Finished);
    (outcome.kpis, sim.plant.read().unwrap())
}

fn close(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= 1e-9 * b.abs().max(1.0),
        "{what}: served {a}, in process {b}"
    );
}

#[test]
fn a_boptest_client_runs_a_controller_and_the_kpis_agree_with_an_in_process_run() {
    python_with_requests();
    let server = Server::start();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run.json");
    let client = Command::new("python3")
        .arg(root().join("scripts/boptest_client.py"))
        .args([server.url.as_str(), "fsid_house"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        client.status.success(),
        "{}",
        String::from_utf8_lossy(&client.stderr)
    );
    let run: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();

    let case = house();
    let (kpis, y) = in_process(&case, &run);
    let served = &run["kpi"];
    close(
        served["tdis_tot"].as_f64().unwrap(),
        kpis.tdis_tot,
        "tdis_tot",
    );
    close(
        served["ener_tot"].as_f64().unwrap(),
        kpis.ener_tot,
        "ener_tot",
    );
    close(
        served["cost_tot"].as_f64().unwrap(),
        kpis.cost_tot,
        "cost_tot",
    );
    assert!(
        kpis.tdis_tot > 0.0 && kpis.ener_tot > 0.0,
        "{kpis:?}: a run that tests something"
    );
    let time_rat = served["time_rat"].as_f64().unwrap();
    assert!(
        time_rat > 0.0 && time_rat < 0.01,
        "time_rat {time_rat}: the client's own time per hour step"
    );
    for (z, zone) in case.zones.iter().enumerate() {
        let served = run["final"][format!("reaTZon_{zone}_y")].as_f64().unwrap();
        close(served, y[z] + 273.15, &format!("T_{zone}"));
    }
    // The results are every minute of the run, ending at the final measurement
    // (of the zone the client asked for: its first).
    let first = run["zones"][0].as_str().unwrap();
    let z = case.zones.iter().position(|z| z == first).unwrap();
    let trajectory = run["results"][format!("reaTZon_{first}_y")]
        .as_array()
        .unwrap();
    assert_eq!(trajectory.len(), 48 * 60 + 1);
    close(
        trajectory.last().unwrap().as_f64().unwrap(),
        y[z] + 273.15,
        "the results' last temperature",
    );
}

/// BOPTEST's example client (`examples/python/interface.py`) and
/// BOPTEST-Gym's environment, call for call, on `fsid_house`: 336 one-hour
/// steps of a time period and 192 quarter-hour steps of an agent, every
/// body in BOPTEST's shape.
#[test]
fn boptests_own_clients_run_unchanged() {
    let server = Server::start();
    let out = run_script(
        "boptest_reference_clients.py",
        &[server.url.as_str(), "fsid_house"],
    );
    assert!(out.contains("interface.py steps 336"), "{out}");
    assert!(out.contains("gym steps 192"), "{out}");
}

/// `PUT /results` answers the window asked, and `PUT /stop` gives a long
/// test's memory back (the script reads the server's resident memory).
#[test]
fn results_answer_their_window_and_a_stopped_test_gives_its_memory_back() {
    let server = Server::start();
    let pid = server.child.id().to_string();
    let out = run_script(
        "boptest_results_memory.py",
        &[server.url.as_str(), "fsid_house", pid.as_str()],
    );
    assert!(out.contains("after stop"), "{out}");
}

#[test]
fn a_bad_command_line_exits_2_and_a_bad_testcase_folder_1() {
    let dir = tempfile::tempdir().unwrap();
    let out = common::fsid(&["serve", "--bind", "localhost:five"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    let out = common::fsid(
        &["serve", "--bind", "127.0.0.1:0", "--testcases", "nowhere"],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--testcases nowhere: cannot read the folder"),
        "{err}"
    );
    std::fs::write(
        dir.path().join("bad.toml"),
        "name = \"x\"\nheat_max = -1\n[prices]\nconstant = 1\ndynamic = []\nhighly_dynamic = []\n",
    )
    .unwrap();
    let out = common::fsid(
        &["serve", "--bind", "127.0.0.1:0", "--testcases", "."],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.toml: heat_max = -1: expected a positive number"),
        "{err}"
    );
    // A test case without prices: the file, the test case and the key.
    std::fs::write(
        dir.path().join("bad.toml"),
        "name = \"cheap\"\nheat_max = 1000\n",
    )
    .unwrap();
    let out = common::fsid(
        &["serve", "--bind", "127.0.0.1:0", "--testcases", "."],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains(
            "bad.toml: test case `cheap`: missing key `prices`: expected a [prices] table"
        ),
        "{err}"
    );
    std::fs::write(
        dir.path().join("bad.toml"),
        "name = \"cheap\"\n[prices]\nconstant = 0.2\nhighly_dynamic = []\n",
    )
    .unwrap();
    let out = common::fsid(
        &["serve", "--bind", "127.0.0.1:0", "--testcases", "."],
        dir.path(),
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.toml: test case `cheap`: missing key `prices.dynamic`"),
        "{err}"
    );
}

/// fsid's MPC on a BOPTEST-API test case over HTTP (fsid's own server, so
/// that the truth is known): `deploy-mpc --plant boptest:URL/fsid_house`
/// closes the same loop as `deploy-mpc` on the emulator in process (noise
/// off, so that the plant map's zone order does not change the noise draws).
#[test]
fn deploy_mpc_on_a_boptest_plant_equals_the_emulator_in_process() {
    let server = Server::start();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::copy(
        common::january_model().join("model.json"),
        d.join("model.json"),
    )
    .unwrap();
    let zones = house().zones;
    let mut map = String::from("floor_area = 140.0\n[outputs]\n");
    for z in &zones {
        map += &format!("T_{z} = \"reaTZon_{z}_y\"\n");
    }
    map += "[inputs]\n";
    for z in &zones {
        map += &format!("Q_{z} = \"oveHeaZon_{z}_u\"\n");
    }
    std::fs::write(d.join("map.toml"), map).unwrap();
    let run = [
        "-q",
        "deploy-mpc",
        "model.json",
        "--start",
        "01-20",
        "--days",
        "1",
        "--noise",
        "0",
    ];
    let plant = format!("boptest:{}/fsid_house", server.url);
    let via = [
        &run[..],
        &[
            "--plant",
            &plant,
            "--plant-map",
            "map.toml",
            "--out",
            "via-boptest",
        ],
    ]
    .concat();
    common::succeed(&via, d);
    common::succeed(&[&run[..], &["--out", "in-process"]].concat(), d);
    let json = |p: &str| -> Value {
        serde_json::from_str(&std::fs::read_to_string(d.join(p)).unwrap()).unwrap()
    };
    let (a, b) = (json("via-boptest/kpis.json"), json("in-process/kpis.json"));
    let near = |x: f64, y: f64, what: &str| {
        assert!(
            (x - y).abs() <= 1e-6 * y.abs().max(1e-3),
            "{what}: over BOPTEST {x}, in process {y}"
        )
    };
    for key in ["tdis_tot", "ener_tot", "cost_tot"] {
        near(
            a["mpc"][key].as_f64().unwrap(),
            b["mpc"][key].as_f64().unwrap(),
            key,
        );
    }
    // BOPTEST's own KPIs, fetched at the end, are the in-process run's: the
    // test case warmed itself up under its baseline (the thermostat at the
    // same power as deploy-mpc's), and counts from the MPC's start. Its price
    // is the test case's constant 0.25 per kWh, fsid's default is 1.
    let own = &a["boptest"];
    assert!(own.is_object(), "kpis.json has a boptest block: {a}");
    assert!(b.get("boptest").is_none(), "the emulator has none");
    for key in ["tdis_tot", "ener_tot"] {
        near(
            own[key].as_f64().unwrap(),
            b["mpc"][key].as_f64().unwrap(),
            &format!("boptest.{key}"),
        );
    }
    near(
        own["cost_tot"].as_f64().unwrap(),
        0.25 * b["mpc"]["cost_tot"].as_f64().unwrap(),
        "boptest.cost_tot",
    );
    assert!(b["mpc"]["tdis_tot"].as_f64().unwrap() >= 0.0);
    assert!(b["mpc"]["ener_tot"].as_f64().unwrap() > 0.0, "{b}");
}

/// `--mpc-output setpoint` on a test case that takes air temperature
/// setpoints (the served house's `oveTSetZon_<zone>_u`): the MPC hands it
/// the temperatures it plans for the end of each step where it heats (the
/// bound where it lets a zone float), the zones follow them, fsid's KPIs
/// (counted on the heat the test case reports delivered) equal BOPTEST's
/// own, and a week costs what heat mode costs on the same test case: the
/// observer is told the heat the plant reports (told the planned heat, it
/// took the local controller's extra heat for warmer walls and the week
/// cost 47 % more heat with 350 K h of discomfort). Within 3 % of the heat:
/// the local on/off controller at full power reaches the planned
/// temperature early in the step and holds it (1.2 % more over this week);
/// and within 0.5 K h of the discomfort, which it holds at or below.
#[test]
fn deploy_mpc_hands_setpoints_to_a_test_case_that_takes_them() {
    let server = Server::start();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::copy(
        common::january_model().join("model.json"),
        d.join("model.json"),
    )
    .unwrap();
    let zones = house().zones;
    let table = |name: &str, point: &dyn Fn(&str) -> String, signal: &str| {
        let mut t = format!("[{name}]\n");
        for z in &zones {
            t += &format!("{signal}_{z} = \"{}\"\n", point(z));
        }
        t
    };
    let outputs = table("outputs", &|z| format!("reaTZon_{z}_y"), "T");
    let inputs = table("inputs", &|z| format!("oveTSetZon_{z}_u"), "Q");
    let heat = table("heat", &|z| format!("reaQHea_{z}_y"), "Q");
    std::fs::write(
        d.join("sp.toml"),
        format!("floor_area = 140.0\n{outputs}{inputs}{heat}"),
    )
    .unwrap();
    std::fs::write(
        d.join("no_heat.toml"),
        format!("floor_area = 140.0\n{outputs}{inputs}"),
    )
    .unwrap();
    let heat_inputs = table("inputs", &|z| format!("oveHeaZon_{z}_u"), "Q");
    std::fs::write(
        d.join("heat.toml"),
        format!("floor_area = 140.0\n{outputs}{heat_inputs}"),
    )
    .unwrap();
    let plant = format!("boptest:{}/fsid_house", server.url);
    let week = |map: &str, output: &str, out: &str| {
        common::fsid(
            &[
                "-q",
                "deploy-mpc",
                "model.json",
                "--start",
                "01-08",
                "--days",
                "7",
                "--plant",
                &plant,
                "--plant-map",
                map,
                "--mpc-output",
                output,
                "--out",
                out,
            ],
            d,
        )
    };
    let run = |map: &str, out: &str| week(map, "setpoint", out);
    let out = run("sp.toml", "sp");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let k: Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("sp/kpis.json")).unwrap()).unwrap();
    for key in ["tdis_tot", "ener_tot"] {
        let (fsid, own) = (
            k["mpc"][key].as_f64().unwrap(),
            k["boptest"][key].as_f64().unwrap(),
        );
        assert!(
            (fsid - own).abs() <= 1e-9 * own.abs().max(1e-3),
            "{key}: fsid {fsid}, BOPTEST {own}"
        );
    }
    assert!(k["mpc"]["ener_tot"].as_f64().unwrap() > 0.0);
    // The record names the setpoints Tset_ (degC) and keeps Q_ for the heat
    // the test case delivered (W): over every zone and step, BOPTEST's energy.
    let (header, rows) = common::csv(&d.join("sp/closed_loop.csv"));
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    let heat_columns: Vec<usize> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| h.starts_with("Q_"))
        .map(|(i, _)| i)
        .collect();
    assert_eq!(
        heat_columns.len(),
        header.iter().filter(|h| h.starts_with("Tset_")).count()
    );
    let step = rows[1][col("time")] - rows[0][col("time")];
    let joules: f64 = rows
        .iter()
        .map(|r| heat_columns.iter().map(|&i| r[i]).sum::<f64>() * step)
        .sum();
    let ener_tot = k["mpc"]["ener_tot"].as_f64().unwrap();
    let recorded = joules / 3.6e6 / 140.0;
    assert!(
        (recorded - ener_tot).abs() <= 1e-4 * ener_tot,
        "the Q_ columns give {recorded} kWh/m2, the KPI {ener_tot}"
    );
    // Each heated step's setpoint (above the bound) is where the zone ends
    // the step, within the on/off's swing.
    let (t, q, low) = (col("T_living"), col("Tset_living"), col("T_low"));
    let misses: Vec<f64> = rows
        .windows(2)
        .filter(|w| w[0][q] > w[0][low] + 1e-9)
        .map(|w| (w[1][t] - w[0][q]).abs())
        .collect();
    assert!(misses.len() > 24, "{} heated steps", misses.len());
    let mean = misses.iter().sum::<f64>() / misses.len() as f64;
    assert!(
        mean < 0.5,
        "the living room misses its setpoints by {mean} K on average"
    );
    assert!(rows.iter().all(|r| (5.0..=35.0).contains(&r[q])));
    // The same week in heat mode on the same test case.
    let out = week("heat.toml", "heat", "heat");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let h: Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("heat/kpis.json")).unwrap()).unwrap();
    let f = |v: &Value, key: &str| v["mpc"][key].as_f64().unwrap();
    let ratio = f(&k, "energy_kwh") / f(&h, "energy_kwh");
    assert!(
        (0.97..=1.03).contains(&ratio),
        "setpoints {} kWh, heat {} kWh",
        f(&k, "energy_kwh"),
        f(&h, "energy_kwh")
    );
    let (ks, kh) = (
        f(&k, "discomfort_kelvin_hours"),
        f(&h, "discomfort_kelvin_hours"),
    );
    assert!(ks <= kh + 0.5, "setpoints {ks} K h, heat {kh} K h");

    let out = run("no_heat.toml", "x");
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--mpc-output setpoint: the plant map needs a [heat] table"),
        "{err}"
    );
    let out = common::fsid(
        &[
            "deploy-mpc",
            "model.json",
            "--mpc-output",
            "setpoint",
            "--out",
            "y",
        ],
        d,
    );
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("only a BOPTEST plant"), "{err}");
}

/// The small office's hours as a comfort file (1 January a Sunday, as in
/// the model): weekdays 6-22 h 21-24 degC, else 15.6-30 degC.
const OFFICE_COMFORT: &str = "first_weekday = \"sunday\"\n[weekday]\nfrom = 6.0\nto = 22.0\nlow = 21.0\nhigh = 24.0\n[weekend]\nfrom = 6.0\nto = 6.0\nlow = 15.6\nhigh = 30.0\n[night]\nlow = 15.6\nhigh = 30.0\n";

/// [`OFFICE_COMFORT`]'s bounds at `t`, s of the year, written out again.
fn office_bounds(t: f64) -> (f64, f64) {
    let day = (t / 86_400.0).floor();
    let hour = (t - day * 86_400.0) / 3600.0;
    // Day 0 a Sunday: Saturday and Sunday are days 6 and 0 of each week.
    let weekend = matches!(day as i64 % 7, 0 | 6);
    if !weekend && (6.0..22.0).contains(&hour) {
        (21.0, 24.0)
    } else {
        (15.6, 30.0)
    }
}

/// The small office's test case: EnergyPlus's model on Chicago's TMY3,
/// fsid's plant map, heat up to 15 kW a zone.
fn office_testcase(d: &Path) -> [f64; 24] {
    office_testcase_of(d, &crate::energyplus::eplus::small_office(), "")
}

/// [`office_testcase`] of `model`, with `more` at the end of its file.
fn office_testcase_of(d: &Path, model: &Path, more: &str) -> [f64; 24] {
    use crate::energyplus::eplus;
    let dynamic: [f64; 24] =
        std::array::from_fn(|h| if (7..22).contains(&h) { 0.30 } else { 0.18 });
    let list = |p: &[f64]| {
        p.iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    std::fs::create_dir_all(d.join("cases")).unwrap();
    // Beside the folder: every *.toml in it is a test case.
    std::fs::write(d.join("office_comfort.toml"), OFFICE_COMFORT).unwrap();
    let map = root().join("datasets/energyplus/small_office.toml");
    let case = format!(
        "name = \"small_office\"\ndescription = \"EnergyPlus's small office, Chicago\"\n\
         weather = \"{epw}\"\ncomfort = \"../office_comfort.toml\"\nheat_max = 15000.0\n\
         baseline_power = 15000.0\nstep = 3600.0\n\
         [prices]\nconstant = 0.25\ndynamic = [{dynamic}]\nhighly_dynamic = [{dynamic}]\n\
         [plant]\nkind = \"energyplus\"\nmodel = \"{idf}\"\nmap = \"{map}\"\nruns = \"runs\"\n{more}",
        epw = eplus::chicago().display(),
        idf = model.display(),
        map = map.display(),
        dynamic = list(&dynamic),
    );
    std::fs::write(d.join("cases/office.toml"), case).unwrap();
    dynamic
}

/// `fsid serve` of EnergyPlus's small office as a BOPTEST test case, driven
/// by the BOPTEST-style client for two days of hour steps: every zone's
/// measured temperature and heat is what EnergyPlus reports of the same run
/// (its `eplusout.eso`), and the served KPIs are the sums of BOPTEST's
/// definitions over the `/results` trajectory, done here again.
#[test]
fn an_energyplus_model_served_as_a_boptest_test_case() {
    use crate::energyplus::eplus;
    python_with_requests();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let dynamic = office_testcase(d);
    let cases = d.join("cases");
    let server = Server::start_with(
        &["--testcases", cases.to_str().unwrap()],
        &[("FSID_ENERGYPLUS_LIB", &eplus::library())],
    );
    let out = d.join("run.json");
    let client = Command::new("timeout")
        .arg("120")
        .arg("python3")
        .arg(root().join("scripts/boptest_client.py"))
        .args([server.url.as_str(), "small_office"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        client.status.success(),
        "{}{}",
        String::from_utf8_lossy(&client.stdout),
        String::from_utf8_lossy(&client.stderr)
    );
    let run: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let zones: Vec<String> = serde_json::from_value(run["zones"].clone()).unwrap();
    assert_eq!(zones, ["core", "p1", "p2", "p3", "p4"]);
    let results = &run["results"];
    let series =
        |name: &str| -> Vec<f64> { serde_json::from_value(results[name].clone()).unwrap() };
    let time = series("time");
    // Two days of ten-minute zone timesteps, from the start on.
    assert_eq!(time.len(), 2 * 144 + 1);
    assert_eq!(time[0], 10.0 * 86_400.0);

    // The truth: EnergyPlus's own report of the run (stopped by the client:
    // its worker has ended). It begins at the warm-up's midnight, a day
    // (144 steps) before the start; a row holds the end of the step before.
    let eso = eplus::eso_timestep_series(&cases.join("runs/run-1"));
    let keys = [
        "CORE_ZN",
        "PERIMETER_ZN_1",
        "PERIMETER_ZN_2",
        "PERIMETER_ZN_3",
        "PERIMETER_ZN_4",
    ];
    for (zone, key) in zones.iter().zip(keys) {
        let t = series(&format!("reaTZon_{zone}_y"));
        let q = series(&format!("reaQHea_{zone}_y"));
        let reported_t = &eso[&format!("{key}:Zone Mean Air Temperature")];
        let reported_q = &eso[&format!("{key} FSID HEAT:Other Equipment Convective Heating Rate")];
        for i in 0..time.len() {
            let step = 143 + i;
            assert!(
                (t[i] - 273.15 - reported_t[step]).abs() < 1e-4,
                "{zone} at {} s: served {} K, EnergyPlus {} degC",
                time[i],
                t[i],
                reported_t[step]
            );
            if i > 0 {
                assert!(
                    (q[i] - reported_q[step]).abs() < 0.01,
                    "{zone} at {} s: served {} W, EnergyPlus {} W",
                    time[i],
                    q[i],
                    reported_q[step]
                );
            }
        }
    }

    // BOPTEST's KPIs over the trajectory (kpis/kpi_calculator.py's
    // definitions: trapezoid discomfort per zone, heat per m2, its cost at
    // the dynamic price of each step's first hour).
    let floor_area = 511.16;
    let (mut tdis, mut ener, mut cost) = (0.0, 0.0, 0.0);
    let deviation = |t: f64, y: f64| {
        let (low, high) = office_bounds(t);
        (low - y).max(0.0) + (y - high).max(0.0)
    };
    for zone in &zones {
        let t = series(&format!("reaTZon_{zone}_y"));
        let q = series(&format!("reaQHea_{zone}_y"));
        for i in 1..time.len() {
            let dt = time[i] - time[i - 1];
            let (a, b) = (t[i - 1] - 273.15, t[i] - 273.15);
            tdis += 0.5 * (deviation(time[i - 1], a) + deviation(time[i], b)) * dt / 3600.0;
            let kwh = q[i] * dt / 3.6e6;
            ener += kwh;
            let hour = ((time[i - 1] / 3600.0).floor() as usize) % 24;
            cost += dynamic[hour] * kwh;
        }
    }
    let served = &run["kpi"];
    let near = |key: &str, ours: f64| {
        let v = served[key].as_f64().unwrap();
        assert!(
            (v - ours).abs() <= 1e-9 * ours.abs().max(1e-6),
            "{key}: served {v}, from the results {ours}"
        );
    };
    near("tdis_tot", tdis / zones.len() as f64);
    near("ener_tot", ener / floor_area);
    near("cost_tot", cost / floor_area);
    assert!(
        tdis > 0.0 && ener > 0.0,
        "tdis {tdis}, ener {ener}: a run that tests something"
    );
}

/// A test case whose EnergyPlus `[plant]` is wrong: one line naming the
/// file, the test case and the key, exit 1.
#[test]
fn a_bad_energyplus_testcase_names_the_testcase_and_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    office_testcase(d);
    let case = std::fs::read_to_string(d.join("cases/office.toml")).unwrap();
    let fails = |text: &str, expected: &str| {
        std::fs::write(d.join("cases/office.toml"), text).unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_fsid"))
            .args(["serve", "--bind", "127.0.0.1:0", "--testcases", "cases"])
            .env("FSID_ENERGYPLUS_LIB", crate::energyplus::eplus::library())
            .current_dir(d)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(
            err.contains("office.toml: test case `small_office`: ") && err.contains(expected),
            "{err}"
        );
    };
    let without = |key: &str| {
        case.lines()
            .filter(|l| !l.starts_with(&format!("{key} =")))
            .collect::<Vec<_>>()
            .join("\n")
    };
    fails(&without("model"), "missing key `plant.model`");
    fails(&without("map"), "missing key `plant.map`");
    fails(
        &case.replace("kind = \"energyplus\"", "kind = \"trnsys\""),
        "plant.kind = \"trnsys\": expected kind = energyplus",
    );
    fails(
        &format!("{case}timestep = 60\n"),
        "unknown key `plant.timestep`",
    );
    fails(
        &case.replace("step = 3600.0", "step = 900.0"),
        "step = 900: expected a whole number of the plant's timestep (600 s)",
    );
    fails(&without("weather"), "expected `weather` to name the EPW");
    let typo = std::fs::read_to_string(root().join("datasets/energyplus/small_office.toml"))
        .unwrap()
        .replace("Q_p2 = \"Perimeter_ZN_2\"", "Q_p2 = \"Perimeter_ZN2\"");
    std::fs::write(d.join("typo.toml"), typo).unwrap();
    let map = root().join("datasets/energyplus/small_office.toml");
    fails(
        &case.replace(map.to_str().unwrap(), d.join("typo.toml").to_str().unwrap()),
        "inputs.Q_p2 = \"Perimeter_ZN2\"",
    );
}

/// BOPTEST's own two clients (`examples/python/interface.py` and
/// BOPTEST-Gym, replayed call for call, every body's shape checked) on the
/// small office, its zone timestep made 15 minutes (`Timestep,4;`) so that
/// Gym's 900 s step is a whole number of it: a two-week time period of hour
/// steps and 192 quarter-hour steps.
#[test]
fn boptests_own_clients_drive_an_energyplus_test_case() {
    use crate::energyplus::eplus;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let text = String::from_utf8_lossy(&std::fs::read(eplus::small_office()).unwrap())
        .replace("  Timestep,6;", "  Timestep,4;");
    assert!(
        text.contains("  Timestep,4;"),
        "the model's Timestep object"
    );
    std::fs::write(d.join("office15.idf"), text).unwrap();
    office_testcase_of(
        d,
        &d.join("office15.idf"),
        "[time_periods.peak_heat_day]\nstart = 1209600.0\nwarmup = 604800.0\n",
    );
    let cases = d.join("cases");
    let server = Server::start_with(
        &["--testcases", cases.to_str().unwrap()],
        &[("FSID_ENERGYPLUS_LIB", &eplus::library())],
    );
    let out = run_script(
        "boptest_reference_clients.py",
        &[server.url.as_str(), "small_office"],
    );
    assert!(out.contains("interface.py steps 336"), "{out}");
    assert!(out.contains("gym steps 192"), "{out}");
}
