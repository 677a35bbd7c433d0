//! One running test: its plant, clock, scenario and history, and what each
//! of BOPTEST's calls does to them, without HTTP. The plant runs in steps of
//! at most 60 s (the emulator's own), or in its own timestep where it has
//! one (an EnergyPlus model's); unactivated inputs follow the
//! baseline thermostat, decided at every such step on the true zone
//! temperatures; every step is kept, and the KPIs are integrated over them
//! by `fsid-loop`'s calculator (BOPTEST's definitions).

use std::collections::HashSet;
use std::sync::Arc;
use std::time::Instant;

use closed_loop::controller::Controller;
use closed_loop::kpi::KpiCalculator;
use closed_loop::plant::Plant;
use closed_loop::thermostat::Thermostat;
use serde_json::{json, Map, Value};

use crate::points;
use crate::price::Scenario;
use crate::testcase::TestCase;
use crate::uncertainty::{self, Uncertainty};

/// The plant's internal step, s (the emulator's, and at most BOPTEST's 30 s sampling doubled).
pub const SUBSTEP: f64 = 60.0;
/// The longest step or warm-up one call may ask for, s: a year.
pub const MAX_SPAN: f64 = 365.0 * 86_400.0;
/// The latest start a test may be initialized at, s: ten years. Past
/// some 1e16 s a minute's step no longer changes the time (an f64's
/// resolution there is more than 60 s), and the weather repeats yearly.
pub const MAX_START: f64 = 10.0 * MAX_SPAN;
/// K at 0 degC: BOPTEST's temperatures are in kelvin.
pub const KELVIN: f64 = 273.15;

/// Why a call failed: bad input (400, the test runs on) or the plant (500, the test ends).
#[derive(Debug, Clone, PartialEq)]
pub enum CallError {
    /// The call's arguments are wrong: 400, the test runs on.
    BadInput(String),
    /// The plant failed: 500, the test ends.
    Plant(String),
}

/// What an `advance` asks of one zone: its heat, W, an air temperature
/// setpoint, degC (a local on/off controller at the zone's full heat,
/// decided every internal step), or the baseline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Command {
    /// Not activated: the baseline thermostat.
    Baseline,
    /// Heat, W.
    Heat(f64),
    /// Air temperature setpoint, degC.
    Setpoint(f64),
}

/// What a call answers: a message (empty when all went well) and the payload.
pub struct Answer {
    /// Empty when all went well, else what went wrong.
    pub message: String,
    /// The answer's data (BOPTEST's `payload`).
    pub payload: Value,
}

impl Answer {
    /// A successful answer with `payload`.
    pub fn ok(payload: Value) -> Self {
        Answer {
            message: String::new(),
            payload,
        }
    }
}

/// A number as a message shows it: `1e308`, not its 309 digits.
pub fn shown(x: f64) -> String {
    if x.is_finite() && x.abs() >= 1e16 {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

fn bad<T>(message: String) -> Result<T, CallError> {
    Err(CallError::BadInput(message))
}

/// The history: one row per internal step, the point values at its end.
/// Each point's rows in one flat vector (`[step * zones + zone]`): a row is
/// kept at every internal step, 60 per one-hour call, and a vector per row
/// cost three allocations each.
struct History {
    zones: usize,
    time: Vec<f64>,
    /// Zone air temperatures, degC.
    temperature: Vec<f64>,
    /// Heat over the step that ends there, W.
    heat: Vec<f64>,
    /// What each zone was asked over that step.
    command: Vec<Command>,
}

impl History {
    fn new(t: f64, y: &[f64]) -> Self {
        let n = y.len();
        History {
            zones: n,
            time: vec![t],
            temperature: y.to_vec(),
            heat: vec![0.0; n],
            command: vec![Command::Baseline; n],
        }
    }

    fn push(&mut self, t: f64, temperature: &[f64], heat: &[f64], command: &[Command]) {
        self.time.push(t);
        self.temperature.extend_from_slice(temperature);
        self.heat.extend_from_slice(heat);
        self.command.extend_from_slice(command);
    }

    fn rows(&self, i: usize) -> std::ops::Range<usize> {
        i * self.zones..(i + 1) * self.zones
    }

    fn temperature(&self, i: usize) -> &[f64] {
        &self.temperature[self.rows(i)]
    }

    fn heat(&self, i: usize) -> &[f64] {
        &self.heat[self.rows(i)]
    }

    fn command(&self, i: usize) -> &[Command] {
        &self.command[self.rows(i)]
    }
}

/// Point `which` of one zone at one row: BOPTEST's full state has every
/// input beside the measurements, activated or not (a setpoint not
/// activated is the baseline's, the comfort schedule's lower bound).
#[derive(Clone, Copy)]
enum ZonePoint {
    Temperature,
    Heat,
    HeatActivate,
    Setpoint,
    SetpointActivate,
}

/// The KPIs' integrals over the history's first `rows` rows, at the price
/// scenario they were summed with. `GET /kpi` adds the rows since: a client
/// that asks at every step (BOPTEST-Gym's reward does) would otherwise
/// integrate the whole history again on each call.
struct KpiSums {
    scenario: Scenario,
    rows: usize,
    calculator: KpiCalculator,
}

impl KpiSums {
    /// The intervals of `h` not yet summed.
    fn add_rows(&mut self, h: &History) {
        for i in self.rows..h.time.len() {
            self.calculator.add(
                h.time[i - 1],
                h.temperature(i - 1),
                h.time[i],
                h.temperature(i),
                h.heat(i),
            );
        }
        self.rows = h.time.len();
    }
}

/// A running (or selected, not yet initialized) test.
pub struct Session {
    /// The test case it runs.
    pub case: Arc<TestCase>,
    /// Its zones' point names.
    pub points: Vec<points::ZonePoints>,
    /// Every input's name (`_u` and `_activate`), to tell an unknown one.
    inputs: HashSet<String>,
    plant: Option<Box<dyn Plant + Send>>,
    thermostat: Thermostat,
    /// The control step, s.
    pub step: f64,
    /// The price scenario the KPIs cost with.
    pub scenario: Scenario,
    /// The forecasts' uncertainty (BOPTEST's error models), none by default.
    pub uncertainty: Uncertainty,
    /// The time period chosen, if any (else a start given by `initialize`).
    pub time_period: Option<String>,
    /// Where the time period ends, s; `None`: no end.
    end: Option<f64>,
    history: Option<History>,
    /// The KPIs summed so far, kept between `GET /kpi` calls.
    kpi_sums: Option<KpiSums>,
    /// Sum of (wall time between advance calls) / step, and their count.
    time_ratio: (f64, usize),
    last_answer: Option<Instant>,
}

impl Session {
    /// A test of `case`, selected but not yet initialized.
    pub fn new(case: Arc<TestCase>) -> Self {
        let thermostat =
            Thermostat::new(case.comfort.clone(), case.zones.len(), case.baseline_power);
        let points = points::zone_points(&case);
        let inputs = points
            .iter()
            .flat_map(|p| {
                [
                    &p.input_u,
                    &p.input_activate,
                    &p.setpoint_u,
                    &p.setpoint_activate,
                ]
                .map(String::clone)
            })
            .collect();
        Session {
            step: case.step,
            points,
            inputs,
            thermostat,
            case,
            plant: None,
            scenario: Scenario::Constant,
            uncertainty: Uncertainty::default(),
            time_period: None,
            end: None,
            history: None,
            kpi_sums: None,
            time_ratio: (0.0, 0),
            last_answer: None,
        }
    }

    /// The plant's internal step, s: its own timestep, else [`SUBSTEP`].
    pub fn substep(&self) -> f64 {
        self.case.timestep.unwrap_or(SUBSTEP)
    }

    fn plant_error(e: impl std::fmt::Display) -> CallError {
        CallError::Plant(e.to_string())
    }

    /// Starts the plant at `start - warmup`, runs the baseline to `start`, forgets the history.
    pub fn initialize(&mut self, start: f64, warmup: f64) -> Result<Answer, CallError> {
        if !(start.is_finite() && (0.0..=MAX_START).contains(&start)) {
            return bad(format!(
                "start_time = {}: expected 0 to {MAX_START} s (ten years)",
                shown(start)
            ));
        }
        if !(warmup.is_finite() && (0.0..=MAX_SPAN).contains(&warmup)) {
            return bad(format!(
                "warmup_period = {warmup}: expected 0 to {MAX_SPAN} s"
            ));
        }
        if let Some(dt) = self.case.timestep {
            if !crate::testcase::whole(start, dt) {
                return bad(format!(
                    "start_time = {}: expected a whole number of the plant's timestep ({dt} s)",
                    shown(start)
                ));
            }
        }
        self.thermostat = Thermostat::new(
            self.case.comfort.clone(),
            self.case.zones.len(),
            self.case.baseline_power,
        );
        let mut plant = (self.case.plant)(start - warmup).map_err(CallError::Plant)?;
        // The plant may begin before `start - warmup` (at its own midnight):
        // its warm-up is then from there.
        let warmup = start - plant.time();
        if warmup.is_nan() || warmup < -1e-6 {
            return Err(CallError::Plant(format!(
                "the plant began at {} s, after start_time {} s",
                plant.time(),
                shown(start)
            )));
        }
        let warmup = warmup.max(0.0);
        let baseline = vec![Command::Baseline; self.case.zones.len()];
        let steps = (warmup / self.substep() - 1e-9).ceil().max(0.0) as usize;
        let dt = if steps > 0 {
            warmup / steps as f64
        } else {
            0.0
        };
        let mut heat = Vec::with_capacity(baseline.len());
        for _ in 0..steps {
            let y = plant.read().map_err(Self::plant_error)?;
            let t = plant.time();
            self.zone_heat(t, &y, &baseline, &mut heat);
            plant.advance(dt, &heat).map_err(Self::plant_error)?;
        }
        let y = plant.read().map_err(Self::plant_error)?;
        self.history = Some(History::new(plant.time(), &y));
        self.kpi_sums = None;
        self.plant = Some(plant);
        self.end = None;
        self.time_ratio = (0.0, 0);
        self.last_answer = Some(Instant::now());
        Ok(Answer::ok(self.now()))
    }

    /// Initializes at a time period of the test case, which then ends after its length.
    pub fn time_period(&mut self, name: &str) -> Result<Answer, CallError> {
        let Some(p) = self.case.time_periods.get(name).cloned() else {
            let known: Vec<&str> = self.case.time_periods.keys().map(String::as_str).collect();
            return bad(format!(
                "time_period `{name}`: expected one of {}",
                known.join(", ")
            ));
        };
        let answer = self.initialize(p.start, p.warmup)?;
        self.end = Some(p.start + p.length);
        self.time_period = Some(name.to_string());
        Ok(answer)
    }

    /// Heat per zone at `t` into `heat`: the activated inputs (heat, or full
    /// heat below a setpoint), the thermostat's for the rest.
    fn zone_heat(&mut self, t: f64, y: &[f64], u: &[Command], heat: &mut Vec<f64>) {
        zone_heat(&mut self.thermostat, self.case.heat_max, (t, y), u, heat);
    }

    fn running(&mut self) -> Result<(&mut Box<dyn Plant + Send>, &mut History), CallError> {
        match (self.plant.as_mut(), self.history.as_mut()) {
            (Some(p), Some(h)) => Ok((p, h)),
            _ => bad("the test is not initialized: PUT /initialize/{testid} with start_time and warmup_period (or PUT /scenario/{testid} with time_period) first".into()),
        }
    }

    /// Runs one step with `u` (`None`: the baseline) per zone; the measurements at its end.
    pub fn advance(&mut self, u: &[Command]) -> Result<Answer, CallError> {
        let step = self.step;
        let started = Instant::now();
        let (plant, _) = self.running()?;
        let t_start = plant.time();
        if let Some(end) = self.end {
            if t_start >= end - 1e-6 {
                return Ok(Answer {
                    message: "the end of the test case's time period was reached".into(),
                    payload: json!({}),
                });
            }
        }
        if let Some(last) = self.last_answer {
            self.time_ratio.0 += started.duration_since(last).as_secs_f64() / step;
            self.time_ratio.1 += 1;
        }
        let span = match self.end {
            Some(end) => step.min(end - t_start),
            None => step,
        };
        let n = (span / self.substep() - 1e-9).ceil().max(1.0) as usize;
        let dt = span / n as f64;
        let (heat_max, thermostat) = (self.case.heat_max, &mut self.thermostat);
        let (Some(plant), Some(history)) = (self.plant.as_mut(), self.history.as_mut()) else {
            unreachable!("running() checked both");
        };
        let mut y = history.temperature(history.time.len() - 1).to_vec();
        let mut heat = Vec::with_capacity(y.len());
        for _ in 0..n {
            zone_heat(thermostat, heat_max, (plant.time(), &y), u, &mut heat);
            plant.advance(dt, &heat).map_err(Self::plant_error)?;
            y = plant.read().map_err(Self::plant_error)?;
            if y.iter().any(|v| !v.is_finite()) {
                return Err(CallError::Plant(format!(
                    "the plant gave non-finite temperatures at t = {} s",
                    plant.time()
                )));
            }
            history.push(plant.time(), &y, &heat, u);
        }
        self.last_answer = Some(Instant::now());
        Ok(Answer::ok(self.now()))
    }

    /// The measurements and inputs at the end of the history.
    fn now(&self) -> Value {
        let h = self.history.as_ref().expect("called once initialized");
        let i = h.time.len() - 1;
        Value::Object(self.row(h, i))
    }

    fn row(&self, h: &History, i: usize) -> Map<String, Value> {
        let case = &self.case;
        let t = h.time[i];
        let w = case.weather.at(t);
        let mut m = Map::new();
        m.insert("time".into(), json!(t));
        for (z, p) in self.points.iter().enumerate() {
            for (name, which) in zone_points(p) {
                m.insert(name.clone(), self.zone_value(h, i, z, which));
            }
        }
        m.insert(points::DRY_BULB.into(), json!(w.dry_bulb + KELVIN));
        m.insert(points::GLOBAL_HORIZONTAL.into(), json!(w.ghi));
        m
    }

    /// Zone `z`'s point `which` at row `i`.
    fn zone_value(&self, h: &History, i: usize, z: usize, which: ZonePoint) -> Value {
        let command = h.command(i)[z];
        match which {
            ZonePoint::Temperature => json!(h.temperature(i)[z] + KELVIN),
            ZonePoint::Heat => json!(h.heat(i)[z]),
            ZonePoint::HeatActivate => json!(matches!(command, Command::Heat(_)) as u8),
            ZonePoint::Setpoint => match command {
                Command::Setpoint(s) => json!(s + KELVIN),
                _ => json!(self.case.comfort.at(h.time[i]).0 + KELVIN),
            },
            ZonePoint::SetpointActivate => {
                json!(matches!(command, Command::Setpoint(_)) as u8)
            }
        }
    }

    /// Whether `name` is one of the test's inputs (`_u` or `_activate`).
    pub fn is_input(&self, name: &str) -> bool {
        self.inputs.contains(name)
    }

    /// The time the test is at, s.
    pub fn time(&self) -> Option<f64> {
        self.history.as_ref().and_then(|h| h.time.last().copied())
    }

    /// BOPTEST's KPIs over the history since initialize: the sums kept from
    /// the last call, with the steps since added (summed anew when the price
    /// scenario changed).
    pub fn kpi(&mut self) -> Value {
        let Some(h) = &self.history else {
            return points::kpis(None, 0.0);
        };
        let sums = match self.kpi_sums.take() {
            Some(s) if s.scenario == self.scenario => s,
            _ => KpiSums {
                scenario: self.scenario,
                rows: 1,
                calculator: KpiCalculator::new(
                    self.case.comfort.clone(),
                    self.case.prices.price(self.scenario),
                    self.case.floor_area,
                    self.case.zones.clone(),
                    self.step,
                ),
            },
        };
        let sums = self.kpi_sums.insert(sums);
        sums.add_rows(h);
        let (sum, n) = self.time_ratio;
        let time_rat = if n > 0 { sum / n as f64 } else { 0.0 };
        points::kpis(Some(sums.calculator.finish(0)), time_rat)
    }

    /// The trajectories of `names` between `start` and `end`, s (both
    /// included), as BOPTEST answers them: each point's values and `time`.
    /// Built column by column from the history: a row of every point for
    /// each of a year's 525,600 minutes, made and dropped, cost gigabytes
    /// that the allocator kept after the test was stopped.
    pub fn results(&self, names: &[String], start: f64, end: f64) -> Result<Answer, CallError> {
        let Some(h) = &self.history else {
            return bad("the test is not initialized: there are no results yet".into());
        };
        let first = h.time.partition_point(|&t| t < start);
        let last = h.time.partition_point(|&t| t <= end).max(first);
        let mut payload = Map::new();
        for name in names {
            let Some(column) = self.column(h, name, first..last) else {
                return bad(format!(
                    "point_names: `{name}` is not a measurement or input of this test case (GET /measurements, GET /inputs)"
                ));
            };
            payload.insert(name.clone(), column);
        }
        if !names.is_empty() {
            payload.insert("time".into(), json!(&h.time[first..last]));
        }
        Ok(Answer::ok(Value::Object(payload)))
    }

    /// Point `name`'s values over the history's rows `rows`; `None` for a name that is no point.
    fn column(&self, h: &History, name: &str, rows: std::ops::Range<usize>) -> Option<Value> {
        let weather = &self.case.weather;
        let values: Vec<Value> = match name {
            "time" => return Some(json!(&h.time[rows])),
            points::DRY_BULB => rows
                .map(|i| json!(weather.at(h.time[i]).dry_bulb + KELVIN))
                .collect(),
            points::GLOBAL_HORIZONTAL => rows.map(|i| json!(weather.at(h.time[i]).ghi)).collect(),
            _ => {
                let (z, which) = self.points.iter().enumerate().find_map(|(z, p)| {
                    zone_points(p)
                        .into_iter()
                        .find(|(n, _)| n.as_str() == name)
                        .map(|(_, w)| (z, w))
                })?;
                rows.map(|i| self.zone_value(h, i, z, which)).collect()
            }
        };
        Some(Value::Array(values))
    }

    /// The boundary conditions from now to `horizon` every `interval`, s: weather, comfort bounds, prices.
    pub fn forecast(
        &self,
        names: &[String],
        horizon: f64,
        interval: f64,
    ) -> Result<Answer, CallError> {
        let Some(now) = self.time() else {
            return bad("the test is not initialized: PUT /initialize/{testid} first".into());
        };
        if !(horizon.is_finite() && (0.0..=MAX_SPAN).contains(&horizon)) {
            return bad(format!("horizon = {horizon}: expected 0 to {MAX_SPAN} s"));
        }
        if !(interval.is_finite() && interval > 0.0 && horizon / interval <= 1e5) {
            return bad(format!(
                "interval = {interval}: expected a positive number of seconds, at most 100000 per horizon"
            ));
        }
        let n = (horizon / interval + 1e-9).floor() as usize;
        let times: Vec<f64> = (0..=n).map(|k| now + k as f64 * interval).collect();
        let mut payload = Map::new();
        payload.insert("time".into(), json!(times));
        for name in names {
            if let Some(values) = self.uncertain(name, now, horizon, &times) {
                payload.insert(name.clone(), json!(values));
                continue;
            }
            let values: Option<Vec<f64>> = times
                .iter()
                .map(|&t| points::forecast_value(&self.case, name, t))
                .collect();
            let Some(values) = values else {
                return bad(format!(
                    "point_names: `{name}` is not a forecast point of this test case (GET /forecast_points)"
                ));
            };
            payload.insert(name.clone(), json!(values));
        }
        Ok(Answer::ok(Value::Object(payload)))
    }

    /// `TDryBul` (K) or `HGloHor` (W/m2) at `times` with BOPTEST's error
    /// models, drawn at the hours from the one `now` is in; `None` for a
    /// point without uncertainty.
    fn uncertain(&self, name: &str, now: f64, horizon: f64, times: &[f64]) -> Option<Vec<f64>> {
        let u = &self.uncertainty;
        let start = (now / 3600.0).floor() * 3600.0;
        let hours = (horizon / 3600.0).ceil() as usize + 2;
        let hour = (start / 3600.0) as i64;
        let truth = |f: &dyn Fn(f64) -> f64| -> Vec<f64> {
            (0..hours).map(|k| f(start + k as f64 * 3600.0)).collect()
        };
        let hourly = match name {
            "TDryBul" => {
                let model = uncertainty::temperature(u.temperature?);
                let t = truth(&|t| self.case.weather.at(t).dry_bulb + KELVIN);
                let e = model.errors(&mut uncertainty::rng(u.seed, hour, 0), hours);
                t.iter().zip(&e).map(|(t, e)| t - e).collect::<Vec<f64>>()
            }
            "HGloHor" => {
                let model = uncertainty::solar(u.solar?);
                let g = truth(&|t| self.case.weather.at(t).ghi);
                model.forecast(&mut uncertainty::rng(u.seed, hour, 1), &g)
            }
            _ => return None,
        };
        Some(
            times
                .iter()
                .map(|&t| uncertainty::hourly_at(start, &hourly, t))
                .collect(),
        )
    }
}

/// A zone's points with what each is.
fn zone_points(p: &points::ZonePoints) -> [(&String, ZonePoint); 6] {
    [
        (&p.temperature, ZonePoint::Temperature),
        (&p.heat, ZonePoint::Heat),
        (&p.input_u, ZonePoint::Heat),
        (&p.input_activate, ZonePoint::HeatActivate),
        (&p.setpoint_u, ZonePoint::Setpoint),
        (&p.setpoint_activate, ZonePoint::SetpointActivate),
    ]
}

/// Heat per zone at `(t, y)` into `heat`: the activated inputs (heat, or
/// full heat below a setpoint), the thermostat's for the rest. The
/// thermostat is asked at every step, activated or not, as it keeps its
/// on/off state.
fn zone_heat(
    thermostat: &mut Thermostat,
    heat_max: f64,
    (t, y): (f64, &[f64]),
    u: &[Command],
    heat: &mut Vec<f64>,
) {
    let baseline = thermostat
        .control(t, y)
        .expect("the thermostat does not fail");
    heat.clear();
    heat.extend(u.iter().zip(baseline).zip(y).map(|((u, b), &y)| match *u {
        Command::Baseline => b,
        Command::Heat(q) => q,
        Command::Setpoint(s) if y < s => heat_max,
        Command::Setpoint(_) => 0.0,
    }));
}
