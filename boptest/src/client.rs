//! The other way round: a test case behind BOPTEST's API (BOPTEST's own
//! containers or `fsid serve`) as a `fsid-loop` plant. `T_<zone>` outputs are
//! measurement points (K, read as degC), `Q_<zone>` inputs are input points
//! `..._u` (W), always activated; the plant's time is the test's. The test
//! is selected and initialized (warmed up under the test case's own
//! baseline, as BOPTEST does) when the plant is made, and stopped when it is
//! dropped; its KPIs are BOPTEST's, from initialize on.

use std::time::Duration;

use closed_loop::plant::{Plant, PlantError};
use serde_json::{json, Map, Value};

use crate::session::KELVIN;

/// The longest a call may take, s: a long step of a Modelica test case is slow.
const TIMEOUT: Duration = Duration::from_secs(600);

/// A BOPTEST test case over HTTP as a `fsid-loop` plant: `select`, `initialize`, then `advance` with the plant map's points.
pub struct BoptestPlant {
    agent: ureq::Agent,
    url: String,
    testid: String,
    outputs: Vec<String>,
    inputs: Vec<String>,
    /// The measurement point of each output, the input point of each input.
    output_points: Vec<String>,
    input_points: Vec<String>,
    step: f64,
    time: f64,
    last: Vec<f64>,
    /// Setpoint mode: the inputs are air temperatures (degC, sent in K),
    /// and these measurement points give the heat each delivered, W.
    heat_points: Option<Vec<String>>,
    delivered: Option<Vec<f64>>,
}

fn error(what: &str, e: impl std::fmt::Display) -> PlantError {
    PlantError(format!("BOPTEST {what}: {e}"))
}

impl BoptestPlant {
    /// Selects `testcase` at `url` (such as `http://127.0.0.1:5000`) and
    /// initializes it at `start` after `warmup` s under its own baseline
    /// (BOPTEST's KPIs then count from `start`), s. `outputs` and `inputs`
    /// are (fsid name, BOPTEST point) pairs.
    pub fn new(
        url: &str,
        testcase: &str,
        outputs: Vec<(String, String)>,
        inputs: Vec<(String, String)>,
        start: f64,
        warmup: f64,
    ) -> Result<Self, PlantError> {
        let agent: ureq::Agent = ureq::Agent::config_builder()
            .http_status_as_error(false)
            .timeout_global(Some(TIMEOUT))
            .build()
            .into();
        let url = url.trim_end_matches('/').to_string();
        let mut plant = BoptestPlant {
            testid: String::new(),
            outputs: outputs.iter().map(|(n, _)| n.clone()).collect(),
            output_points: outputs.into_iter().map(|(_, p)| p).collect(),
            inputs: inputs.iter().map(|(n, _)| n.clone()).collect(),
            input_points: inputs.into_iter().map(|(_, p)| p).collect(),
            agent,
            url,
            step: f64::NAN,
            time: start,
            last: Vec::new(),
            heat_points: None,
            delivered: None,
        };
        // The web layer's answer: `{"testid": ...}`, not in the worker's envelope.
        let (status, selected) =
            plant.send("POST", &format!("/testcases/{testcase}/select"), None)?;
        plant.testid = match (status, selected["testid"].as_str()) {
            (200, Some(id)) => id.to_string(),
            _ => {
                let path = format!("/testcases/{testcase}/select");
                return Err(error(&path, answer_text(status, &selected)));
            }
        };
        let y = plant.call(
            "PUT",
            &format!("/initialize/{}", plant.testid),
            Some(json!({"start_time": start, "warmup_period": warmup})),
        )?;
        plant.take(&y)?;
        Ok(plant)
    }

    /// Setpoint mode (`--mpc-output setpoint`): the input points are
    /// temperature setpoints, and `heat` names, for each input, the
    /// measurement of the heat it delivers.
    pub fn with_setpoints(
        mut self,
        heat: &std::collections::BTreeMap<String, String>,
    ) -> Result<Self, PlantError> {
        let points = self
            .inputs
            .iter()
            .map(|q| {
                heat.get(q).cloned().ok_or_else(|| {
                    error(
                        "plant map",
                        format!("setpoints need [heat] {q} = \"<the heat measurement point>\""),
                    )
                })
            })
            .collect::<Result<_, _>>()?;
        self.heat_points = Some(points);
        Ok(self)
    }

    /// One call: its HTTP status and body, as JSON where it is JSON and as
    /// a JSON string where it is text (the web layer's bare answers).
    fn send(
        &self,
        method: &str,
        path: &str,
        body: Option<Value>,
    ) -> Result<(u16, Value), PlantError> {
        let url = format!("{}{path}", self.url);
        let response = match (method, body) {
            ("GET", _) => self.agent.get(&url).call(),
            ("POST", None) => self.agent.post(&url).send_empty(),
            ("POST", Some(b)) => self.agent.post(&url).send_json(b),
            ("PUT", None) => self.agent.put(&url).send_empty(),
            ("PUT", Some(b)) => self.agent.put(&url).send_json(b),
            _ => unreachable!("the methods BOPTEST uses"),
        };
        let mut response = response.map_err(|e| error(path, e))?;
        let status = response.status().as_u16();
        let text = response
            .body_mut()
            .read_to_string()
            .map_err(|e| error(path, e))?;
        let body = serde_json::from_str(&text).unwrap_or(Value::String(text));
        Ok((status, body))
    }

    /// One of the worker's calls: the payload of its envelope, or what the
    /// server said as the error.
    fn call(&self, method: &str, path: &str, body: Option<Value>) -> Result<Value, PlantError> {
        let (status, body) = self.send(method, path, body)?;
        match (status, body.get("payload")) {
            (200, Some(payload)) if body["status"] == 200 => Ok(payload.clone()),
            _ => Err(error(path, answer_text(status, &body))),
        }
    }
    /// The outputs and the time from a measurement payload (and in setpoint mode the heat delivered).
    fn take(&mut self, y: &Value) -> Result<(), PlantError> {
        if y.as_object().is_some_and(|o| o.is_empty()) {
            return Err(error(
                "advance",
                "no measurements: the test case's time period has ended",
            ));
        }
        if let Some(points) = &self.heat_points {
            let heat = points
                .iter()
                .map(|p| {
                    y[p].as_f64()
                        .ok_or_else(|| error("measurements", format!("no point `{p}`")))
                })
                .collect::<Result<_, _>>()?;
            self.delivered = Some(heat);
        }
        self.time = y["time"]
            .as_f64()
            .ok_or_else(|| error("measurements", format!("no time in {y}")))?;
        self.last = self
            .output_points
            .iter()
            .map(|p| {
                y[p].as_f64()
                    .map(|k| k - KELVIN)
                    .ok_or_else(|| error("measurements", format!("no point `{p}`")))
            })
            .collect::<Result<_, _>>()?;
        Ok(())
    }
}

/// What a failed answer says: the envelope's message, express-validator's
/// first error, or the text, with the HTTP status.
fn answer_text(status: u16, body: &Value) -> String {
    let said = match body {
        Value::String(text) => text.clone(),
        _ => body["message"]
            .as_str()
            .or_else(|| body["errors"][0]["msg"].as_str())
            .map_or_else(|| body.to_string(), str::to_string),
    };
    format!("HTTP {status}: {said}")
}

impl Plant for BoptestPlant {
    fn outputs(&self) -> &[String] {
        &self.outputs
    }

    fn inputs(&self) -> &[String] {
        &self.inputs
    }

    fn time(&self) -> f64 {
        self.time
    }

    fn read(&mut self) -> Result<Vec<f64>, PlantError> {
        Ok(self.last.clone())
    }

    fn advance(&mut self, interval: f64, inputs: &[f64]) -> Result<(), PlantError> {
        if interval != self.step {
            let path = format!("/step/{}", self.testid);
            self.call("PUT", &path, Some(json!({"step": interval})))?;
            self.step = interval;
        }
        let mut u = Map::new();
        let offset = if self.heat_points.is_some() {
            KELVIN
        } else {
            0.0
        };
        for (point, value) in self.input_points.iter().zip(inputs) {
            let base = point.strip_suffix("_u").unwrap_or(point);
            u.insert(point.clone(), json!(value + offset));
            u.insert(format!("{base}_activate"), json!(1));
        }
        let path = format!("/advance/{}", self.testid);
        let (status, body) = self.send("POST", &path, Some(Value::Object(u)))?;
        let y = match (status, body.get("payload")) {
            (200, Some(y)) if body["status"] == 200 => y,
            _ => return Err(error(&path, answer_text(status, &body))),
        };
        // BOPTEST holds a value past its input's limits to the limit and
        // says so in the message: the loop would then run on inputs it did
        // not choose.
        if let Some(warning) = body["message"].as_str().filter(|m| m.contains("WARNING")) {
            return Err(error(
                &path,
                format!("the test case held an input to its limits: {warning}"),
            ));
        }
        self.take(y)
    }

    fn delivered(&self) -> Option<Vec<f64>> {
        self.delivered.clone()
    }

    fn takes_setpoints(&self) -> bool {
        self.heat_points.is_some()
    }

    /// The test's KPIs as BOPTEST computes them, since initialize.
    fn own_kpis(&self) -> Result<Option<Value>, PlantError> {
        self.call("GET", &format!("/kpi/{}", self.testid), None)
            .map(Some)
    }
}

impl Drop for BoptestPlant {
    fn drop(&mut self) {
        if !self.testid.is_empty() {
            let _ = self.send("PUT", &format!("/stop/{}", self.testid), None);
        }
    }
}
