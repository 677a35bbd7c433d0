//! fsid's BOPTEST plant against a stand-in of BOPTEST's own service, not
//! fsid's server: a loopback HTTP server that answers as BOPTEST's web
//! layer and worker do (ibpsa/project1-boptest, service/web/server's
//! boptestRoutes.js and the worker's testcase.py): `select` answers
//! `{"testid"}` unwrapped, `PUT /stop` a bare 200 `OK`, the worker's calls
//! the `{status, message, payload}` envelope, and a value past an input's
//! limit is held there with a `WARNING` message. Its plant is one room of
//! known physics, C dT/dt = (Ta - T)/R + Q, solved exactly over each step,
//! so what the plant reads is checked against that solution.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::{Arc, Mutex};

use boptest::client::BoptestPlant;
use closed_loop::plant::Plant;
use serde_json::{json, Value};

const R: f64 = 0.01; // K/W
const C: f64 = 2.0e6; // J/K
const TA: f64 = 5.0; // degC, the outdoor air
const T0: f64 = 15.0; // degC at initialize
const Q_MAX: f64 = 3000.0; // W, the input's maximum
const KELVIN: f64 = 273.15;

/// The room after `h` s at `q` W from `t`, degC: the exact solution.
fn room(t: f64, q: f64, h: f64) -> f64 {
    let steady = TA + R * q;
    steady + (t - steady) * (-h / (R * C)).exp()
}

/// What the stand-in holds: its one test and the calls it was made.
#[derive(Default)]
struct Service {
    calls: Vec<String>,
    testid: Option<String>,
    step: f64,
    time: f64,
    t: f64,
}

impl Service {
    /// One request's answer: (status, content type, body).
    fn answer(&mut self, method: &str, path: &str, body: &str) -> (u16, &'static str, String) {
        self.calls.push(format!("{method} {path}"));
        let args: Value = serde_json::from_str(body).unwrap_or(json!({}));
        let parts: Vec<&str> = path.trim_start_matches('/').split('/').collect();
        let envelope = |status: u16, message: &str, payload: Value| {
            let body = json!({"status": status, "message": message, "payload": payload});
            (status, "application/json", body.to_string())
        };
        match (method, parts.as_slice()) {
            ("POST", ["testcases", "room", "select"]) => {
                let id = "0b6c2e9a-uuid".to_string();
                self.testid = Some(id.clone());
                (200, "application/json", json!({ "testid": id }).to_string())
            }
            ("POST", ["testcases", _, "select"]) => (404, "text/plain", "Not Found".into()),
            (_, [_, id]) if Some(*id) != self.testid.as_deref() => {
                let e = json!({"errors": [{"type": "field", "value": id,
                    "msg": format!("Invalid testid: {id}"), "path": "testid", "location": "params"}]});
                (400, "application/json", e.to_string())
            }
            ("PUT", ["stop", _]) => {
                self.testid = None;
                (200, "text/plain", "OK".into())
            }
            ("PUT", ["initialize", _]) => {
                self.time = args["start_time"].as_f64().unwrap();
                self.t = T0;
                envelope(
                    200,
                    "Test simulation initialized successfully.",
                    self.state(0.0, 0),
                )
            }
            ("PUT", ["step", _]) => {
                self.step = args["step"].as_f64().unwrap();
                envelope(
                    200,
                    "Control step set successfully.",
                    json!({"step": self.step}),
                )
            }
            ("POST", ["advance", _]) => {
                let on = args["oveHea_activate"].as_f64() == Some(1.0);
                let asked = args["oveHea_u"].as_f64().unwrap_or(0.0);
                let q = if on { asked.clamp(0.0, Q_MAX) } else { 0.0 };
                let message = if on && asked > Q_MAX {
                    format!("WARNING: value of {asked} for oveHea_u is above maximum of {Q_MAX}.  Using {Q_MAX}. ;")
                } else {
                    "Advanced simulation successfully.".to_string()
                };
                self.t = room(self.t, q, self.step);
                self.time += self.step;
                envelope(200, &message, self.state(q, on as u8))
            }
            ("GET", ["kpi", _]) => {
                envelope(200, "Queried KPIs successfully.", json!({"tdis_tot": 1.5}))
            }
            _ => (404, "text/html", format!("Cannot {method} {path}")),
        }
    }

    /// The full state: measurements and inputs, in kelvin where temperatures.
    fn state(&self, q: f64, activate: u8) -> Value {
        json!({"time": self.time, "reaTRoo_y": self.t + KELVIN, "reaQHea_y": q,
               "oveHea_u": q, "oveHea_activate": activate})
    }
}

fn handle(mut stream: TcpStream, service: &Mutex<Service>) {
    let mut reader = BufReader::new(stream.try_clone().unwrap());
    let mut line = String::new();
    reader.read_line(&mut line).unwrap();
    let mut words = line.split_whitespace();
    let (method, path) = (
        words.next().unwrap().to_string(),
        words.next().unwrap().to_string(),
    );
    let mut length = 0;
    loop {
        let mut header = String::new();
        reader.read_line(&mut header).unwrap();
        if header.trim().is_empty() {
            break;
        }
        if let Some((k, v)) = header.split_once(':') {
            if k.eq_ignore_ascii_case("content-length") {
                length = v.trim().parse().unwrap();
            }
        }
    }
    let mut body = vec![0; length];
    reader.read_exact(&mut body).unwrap();
    let (status, kind, text) =
        service
            .lock()
            .unwrap()
            .answer(&method, &path, &String::from_utf8_lossy(&body));
    let reply = format!(
        "HTTP/1.1 {status} X\r\nContent-Type: {kind}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{text}",
        text.len()
    );
    stream.write_all(reply.as_bytes()).unwrap();
}

/// The stand-in on a free loopback port: its URL and what it holds.
fn stand_in() -> (String, Arc<Mutex<Service>>) {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("http://{}", listener.local_addr().unwrap());
    let service = Arc::new(Mutex::new(Service::default()));
    let shared = service.clone();
    std::thread::spawn(move || {
        for stream in listener.incoming().flatten() {
            handle(stream, &shared);
        }
    });
    (url, service)
}

fn pairs(name: &str, point: &str) -> Vec<(String, String)> {
    vec![(name.to_string(), point.to_string())]
}

#[test]
fn the_plant_speaks_boptests_shapes_and_reads_the_room_it_drives() {
    let (url, service) = stand_in();
    let start = 86_400.0;
    let mut plant = BoptestPlant::new(
        &url,
        "room",
        pairs("T_room", "reaTRoo_y"),
        pairs("Q_room", "oveHea_u"),
        start,
        3600.0,
    )
    .unwrap();
    assert_eq!(plant.time(), start);
    assert!((plant.read().unwrap()[0] - T0).abs() < 1e-9);
    let mut t = T0;
    for (k, q) in [2000.0, 500.0, 0.0, 2900.0].into_iter().enumerate() {
        plant.advance(900.0, &[q]).unwrap();
        t = room(t, q, 900.0);
        let read = plant.read().unwrap()[0];
        assert!(
            (read - t).abs() < 1e-9,
            "step {k}: read {read}, the room is at {t}"
        );
        assert_eq!(plant.time(), start + 900.0 * (k + 1) as f64);
    }
    let kpis = plant.own_kpis().unwrap().unwrap();
    assert_eq!(kpis["tdis_tot"], 1.5);
    // Past the input's maximum: BOPTEST holds it there and says so; the plant refuses to go on as if not.
    let e = plant.advance(900.0, &[4000.0]).unwrap_err().to_string();
    assert!(
        e.contains("held an input to its limits: WARNING: value of 4000 for oveHea_u"),
        "{e}"
    );
    drop(plant);
    let calls = service.lock().unwrap().calls.clone();
    let id = "0b6c2e9a-uuid";
    let mut expected = vec![
        "POST /testcases/room/select".to_string(),
        format!("PUT /initialize/{id}"),
        format!("PUT /step/{id}"),
    ];
    expected.extend((0..4).map(|_| format!("POST /advance/{id}")));
    expected.push(format!("GET /kpi/{id}"));
    expected.push(format!("POST /advance/{id}"));
    expected.push(format!("PUT /stop/{id}"));
    assert_eq!(calls, expected);
    assert!(service.lock().unwrap().testid.is_none(), "stopped");
}

#[test]
fn the_services_refusals_reach_the_caller_in_its_own_words() {
    let (url, service) = stand_in();
    let e = BoptestPlant::new(&url, "nope", vec![], vec![], 0.0, 0.0)
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("/testcases/nope/select: HTTP 404: Not Found"),
        "{e}"
    );
    let mut plant = BoptestPlant::new(
        &url,
        "room",
        pairs("T_room", "reaTRoo_y"),
        pairs("Q_room", "oveHea_u"),
        0.0,
        0.0,
    )
    .unwrap();
    // The test is stopped behind the plant's back (an idle timeout): express-validator's 400.
    service.lock().unwrap().testid = None;
    let e = plant.advance(60.0, &[0.0]).unwrap_err().to_string();
    assert!(e.contains("HTTP 400: Invalid testid: 0b6c2e9a-uuid"), "{e}");
    // A measurement the plant map names but the test case lacks.
    service.lock().unwrap().testid = Some("0b6c2e9a-uuid".into());
    drop(plant);
    let e = BoptestPlant::new(&url, "room", pairs("T_room", "reaTZon_y"), vec![], 0.0, 0.0)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("no point `reaTZon_y`"), "{e}");
}
