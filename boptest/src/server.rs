//! The HTTP side: BOPTEST's routes over axum, every answer in BOPTEST's
//! envelope `{"status", "message", "payload"}` with the same HTTP status.
//! Each test is a [`Session`] behind its own lock; its plant runs on
//! tokio's blocking pool, so a long step holds no request of another test,
//! and a plant that fails or panics ends its own test (500), not the server.
//! A short `advance` (at most [`INLINE_SPAN`] of plant time) on a test no
//! other call holds runs where its request was read instead: handing it to
//! the pool and back cost two thread wake-ups a call, a tenth of the
//! server's CPU time under load.

use std::collections::{BTreeMap, HashMap};
use std::net::SocketAddr;
use std::panic::AssertUnwindSafe;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use axum::body::Bytes;
use axum::extract::{DefaultBodyLimit, Path, State};
use axum::http::{header, HeaderMap, StatusCode, Uri};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post, put};
use axum::Router;
use serde_json::{json, Value};
use tokio::net::TcpListener;

use crate::args::{as_number, Args};
use crate::points;
use crate::price::Scenario;
use crate::session::{Answer, CallError, Command, Session, KELVIN, MAX_SPAN};
use crate::testcase::TestCase;
use crate::uncertainty::Level;

/// The server's settings, with their defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct ServeSettings {
    /// Tests running at once, at most. Default 8.
    pub max_tests: usize,
    /// A test no call has touched for this long is stopped. Default 15 minutes.
    pub idle_timeout: Duration,
    /// The largest request body, bytes. Default 64 KiB.
    pub body_limit: usize,
}

impl Default for ServeSettings {
    fn default() -> Self {
        Self {
            max_tests: 8,
            idle_timeout: Duration::from_secs(15 * 60),
            body_limit: 64 * 1024,
        }
    }
}

struct Entry {
    session: Mutex<Session>,
    last_call: Mutex<Instant>,
}

struct Server {
    cases: BTreeMap<String, Arc<TestCase>>,
    tests: Mutex<HashMap<String, Arc<Entry>>>,
    settings: ServeSettings,
    counter: AtomicU64,
}

type Shared = Arc<Server>;

/// The longest `advance`, s of plant time, run on the runtime's own thread:
/// a day is 1,440 steps of the emulator, a few milliseconds.
pub const INLINE_SPAN: f64 = 86_400.0;

/// BOPTEST's envelope.
fn reply(status: StatusCode, message: impl Into<String>, payload: Value) -> Response {
    let body = json!({"status": status.as_u16(), "message": message.into(), "payload": payload});
    (status, axum::Json(body)).into_response()
}

fn bad_request(message: impl Into<String>) -> Response {
    reply(StatusCode::BAD_REQUEST, message, Value::Null)
}

fn unknown_test(id: &str) -> Response {
    bad_request(format!(
        "unknown testid `{id}`: expected one that POST /testcases/{{name}}/select gave and that is not stopped"
    ))
}

/// Runs the server on `listener` until the process ends.
pub async fn serve(
    listener: TcpListener,
    cases: Vec<TestCase>,
    settings: ServeSettings,
) -> std::io::Result<()> {
    let server = Arc::new(Server {
        cases: cases
            .into_iter()
            .map(|c| (c.name.clone(), Arc::new(c)))
            .collect(),
        tests: Mutex::new(HashMap::new()),
        settings,
        counter: AtomicU64::new(0),
    });
    tokio::spawn(stop_idle(server.clone()));
    axum::serve(listener, router(server)).await
}

fn router(server: Shared) -> Router {
    let limit = server.settings.body_limit;
    Router::new()
        .route("/version", get(version))
        .route("/testcases", get(testcases))
        .route("/testcases/{name}/select", post(select))
        .route("/stop/{id}", put(stop))
        .route("/status/{id}", get(status))
        .route("/name/{id}", get(name))
        .route("/inputs/{id}", get(inputs))
        .route("/measurements/{id}", get(measurements))
        .route("/forecast_points/{id}", get(forecast_points))
        .route("/initialize/{id}", put(initialize))
        .route("/step/{id}", get(get_step).put(put_step))
        .route("/scenario/{id}", get(get_scenario).put(put_scenario))
        .route("/advance/{id}", post(advance))
        .route("/forecast/{id}", put(forecast))
        .route("/kpi/{id}", get(kpi))
        .route("/results/{id}", put(results))
        .fallback(|uri: Uri| async move {
            reply(
                StatusCode::NOT_FOUND,
                format!("no route {}: see BOPTEST's API (GET /testcases, POST /testcases/{{name}}/select, ...)", uri.path()),
                Value::Null,
            )
        })
        .layer(DefaultBodyLimit::max(limit))
        .with_state(server)
}

/// Stops the tests that no call has touched for the idle timeout.
async fn stop_idle(server: Shared) {
    let timeout = server.settings.idle_timeout;
    let every = (timeout / 4).clamp(Duration::from_millis(50), Duration::from_secs(5));
    loop {
        tokio::time::sleep(every).await;
        let mut tests = server.tests.lock().expect("the test table");
        tests.retain(|id, e| {
            let idle = e
                .last_call
                .lock()
                .map(|t| t.elapsed() < timeout)
                .unwrap_or(false);
            if !idle {
                tracing::info!(id, "stopped after the idle timeout");
            }
            idle
        });
    }
}

fn entry(server: &Server, id: &str) -> Option<Arc<Entry>> {
    let e = server
        .tests
        .lock()
        .expect("the test table")
        .get(id)
        .cloned()?;
    *e.last_call.lock().expect("the call clock") = Instant::now();
    Some(e)
}

/// Runs `call` on test `id`'s session: its answer, or 400 (bad input, the
/// test runs on), or 500 (the plant failed or panicked: the test is
/// stopped). On the blocking pool, unless `quick` says the call is short
/// for this session and no other call holds it: then here.
async fn with_session<F>(
    server: Shared,
    id: String,
    quick: fn(&Session) -> bool,
    call: F,
) -> Response
where
    F: FnOnce(&mut Session) -> Result<Answer, CallError> + Send + 'static,
{
    let Some(e) = entry(&server, &id) else {
        return unknown_test(&id);
    };
    let mut call = Some(call);
    let here = match e.session.try_lock() {
        Ok(mut session) if quick(&session) => {
            let call = call.take().expect("not yet called");
            Some(
                std::panic::catch_unwind(AssertUnwindSafe(|| call(&mut session)))
                    .map_err(|p| format!("the plant panicked ({})", panic_text(&p))),
            )
        }
        _ => None,
    };
    let result = match (here, call) {
        (Some(r), _) => r,
        (None, Some(call)) => tokio::task::spawn_blocking(move || {
            let mut session = e
                .session
                .lock()
                .map_err(|_| CallError::Plant("an earlier call panicked".into()))?;
            call(&mut session)
        })
        .await
        .map_err(|join| format!("the plant panicked ({join})")),
        (None, None) => unreachable!("the call runs here or on the pool"),
    };
    let failure = match result {
        Ok(Ok(a)) => return reply(StatusCode::OK, a.message, a.payload),
        Ok(Err(CallError::BadInput(m))) => return bad_request(m),
        Ok(Err(CallError::Plant(m))) => m,
        Err(panicked) => panicked,
    };
    server.tests.lock().expect("the test table").remove(&id);
    tracing::warn!(id, failure, "a test ended");
    reply(
        StatusCode::INTERNAL_SERVER_ERROR,
        format!("{failure}: the test `{id}` is stopped; select the test case again"),
        Value::Null,
    )
}

/// A panic's message, when it is text.
fn panic_text(payload: &(dyn std::any::Any + Send)) -> &str {
    payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("no message")
}

/// Reads a test's session without the plant: routes that only look (`GET
/// /kpi` brings its running sums up to date on the way).
fn look(server: &Server, id: &str, f: impl FnOnce(&mut Session) -> Value) -> Response {
    let Some(e) = entry(server, id) else {
        return unknown_test(id);
    };
    let Ok(mut session) = e.session.lock() else {
        return reply(
            StatusCode::INTERNAL_SERVER_ERROR,
            "the test failed",
            Value::Null,
        );
    };
    reply(StatusCode::OK, "", f(&mut session))
}

fn args(uri: &Uri, headers: &HeaderMap, body: &Bytes) -> Result<Args, Response> {
    let content_type = headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok());
    Args::parse(uri.query(), content_type, body).map_err(bad_request)
}

async fn version() -> Response {
    reply(
        StatusCode::OK,
        "",
        json!({"version": concat!("fsid-", env!("CARGO_PKG_VERSION"))}),
    )
}

async fn testcases(State(s): State<Shared>) -> Response {
    let list: Vec<Value> = s
        .cases
        .values()
        .map(|c| json!({"testcaseid": c.name, "description": c.description}))
        .collect();
    reply(StatusCode::OK, "", json!(list))
}

fn new_id(server: &Server) -> String {
    let n = server.counter.fetch_add(1, Ordering::Relaxed);
    let nanos = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(0);
    format!("{:016x}-{n}", nanos.rotate_left(17) ^ 0x9e37_79b9_7f4a_7c15)
}

async fn select(State(s): State<Shared>, Path(name): Path<String>) -> Response {
    let Some(case) = s.cases.get(&name).cloned() else {
        let known: Vec<&str> = s.cases.keys().map(String::as_str).collect();
        return reply(
            StatusCode::NOT_FOUND,
            format!(
                "unknown test case `{name}`: expected one of {}",
                known.join(", ")
            ),
            Value::Null,
        );
    };
    let mut tests = s.tests.lock().expect("the test table");
    if tests.len() >= s.settings.max_tests {
        return reply(
            StatusCode::SERVICE_UNAVAILABLE,
            format!(
                "{} tests are running, the most this server takes (--max-tests): stop one (PUT /stop/{{testid}})",
                tests.len()
            ),
            Value::Null,
        );
    }
    let id = new_id(&s);
    tests.insert(
        id.clone(),
        Arc::new(Entry {
            session: Mutex::new(Session::new(case)),
            last_call: Mutex::new(Instant::now()),
        }),
    );
    reply(StatusCode::OK, "", json!({"testid": id}))
}

async fn stop(State(s): State<Shared>, Path(id): Path<String>) -> Response {
    match s.tests.lock().expect("the test table").remove(&id) {
        Some(_) => reply(StatusCode::OK, format!("test `{id}` stopped"), Value::Null),
        None => unknown_test(&id),
    }
}

async fn status(State(s): State<Shared>, Path(id): Path<String>) -> Response {
    look(&s, &id, |_| json!("Running"))
}

async fn name(State(s): State<Shared>, Path(id): Path<String>) -> Response {
    look(&s, &id, |x| json!({"name": x.case.name}))
}

async fn inputs(State(s): State<Shared>, Path(id): Path<String>) -> Response {
    look(&s, &id, |x| points::inputs(&x.case))
}

async fn measurements(State(s): State<Shared>, Path(id): Path<String>) -> Response {
    look(&s, &id, |x| points::measurements(&x.case))
}

async fn forecast_points(State(s): State<Shared>, Path(id): Path<String>) -> Response {
    look(&s, &id, |x| points::forecast_points(&x.case))
}

async fn kpi(State(s): State<Shared>, Path(id): Path<String>) -> Response {
    look(&s, &id, Session::kpi)
}

async fn get_step(State(s): State<Shared>, Path(id): Path<String>) -> Response {
    look(&s, &id, |x| json!(x.step))
}

async fn get_scenario(State(s): State<Shared>, Path(id): Path<String>) -> Response {
    look(&s, &id, |x| {
        json!({
            "electricity_price": x.scenario.name(),
            "time_period": x.time_period,
            "temperature_uncertainty": x.uncertainty.temperature.map(Level::name),
            "solar_uncertainty": x.uncertainty.solar.map(Level::name),
            "seed": x.uncertainty.seed,
        })
    })
}

/// The request: the test's id and the call's arguments, unparsed.
type Request = (Shared, String, Uri, HeaderMap, Bytes);

/// Parses the arguments, then runs `call` with them on the session (on the
/// blocking pool unless `quick`, see [`with_session`]).
async fn call_with<F>(
    (s, id, uri, headers, body): Request,
    quick: fn(&Session) -> bool,
    call: F,
) -> Response
where
    F: FnOnce(&mut Session, &Args) -> Result<Answer, CallError> + Send + 'static,
{
    let a = match args(&uri, &headers, &body) {
        Ok(a) => a,
        Err(r) => return r,
    };
    with_session(s, id, quick, move |session| call(session, &a)).await
}

/// Every call but a short `advance`: on the blocking pool.
fn long(_: &Session) -> bool {
    false
}

fn input(r: Result<f64, String>) -> Result<f64, CallError> {
    r.map_err(CallError::BadInput)
}

async fn initialize(
    State(s): State<Shared>,
    Path(id): Path<String>,
    uri: Uri,
    headers: HeaderMap,
    body: Bytes,
) -> Response {
    call_with((s, id, uri, headers, body), long, |session, a| {
        let start = input(a.number("start_time", "seconds of the year"))?;
        let warmup = input(a.number("warmup_period", "seconds"))?;
        session.time_period = None;
        session.initialize(start, warmup)
    })
    .await
}

async fn put_step(
    State(s): State<Shared>,
    Path(id): Path<String>,
    uri: Uri,
    headers: HeaderMap,
    body: Bytes,
) -> Response {
    call_with((s, id, uri, headers, body), long, |session, a| {
        let step = input(a.number("step", "a step in seconds"))?;
        if !(step > 0.0 && step <= MAX_SPAN) {
            return Err(CallError::BadInput(format!(
                "step = {step}: expected more than 0 and at most {MAX_SPAN} s"
            )));
        }
        session.step = step;
        Ok(Answer::ok(json!({"step": step})))
    })
    .await
}

async fn put_scenario(
    State(s): State<Shared>,
    Path(id): Path<String>,
    uri: Uri,
    headers: HeaderMap,
    body: Bytes,
) -> Response {
    call_with((s, id, uri, headers, body), long, scenario).await
}

fn scenario(session: &mut Session, a: &Args) -> Result<Answer, CallError> {
    let text = |k: &str| a.optional_string(k).map_err(CallError::BadInput);
    let level = |key: &str| -> Result<Option<Option<Level>>, CallError> {
        match text(key)? {
            None => Ok(None),
            Some(v) if v == "null" || v.is_empty() => Ok(Some(None)),
            Some(v) => Level::parse(&v).map(|l| Some(Some(l))).ok_or_else(|| {
                CallError::BadInput(format!("{key} = `{v}`: expected low, medium, high or null"))
            }),
        }
    };
    let temperature = level("temperature_uncertainty")?;
    let solar = level("solar_uncertainty")?;
    let seed = match a
        .optional_number("seed", "a seed")
        .map_err(CallError::BadInput)?
    {
        None => None,
        Some(s) if s.fract() == 0.0 && (0.0..=u64::MAX as f64).contains(&s) => Some(s as u64),
        Some(s) => {
            return Err(CallError::BadInput(format!(
                "seed = {s}: expected a whole number, 0 or above"
            )))
        }
    };
    let price = match text("electricity_price")? {
        None => None,
        Some(p) => Some(Scenario::from_name(&p).ok_or_else(|| {
            CallError::BadInput(format!(
                "electricity_price = `{p}`: expected constant, dynamic or highly_dynamic"
            ))
        })?),
    };
    let period = text("time_period")?;
    if let Some(p) = price {
        session.scenario = p;
    }
    if let Some(t) = temperature {
        session.uncertainty.temperature = t;
    }
    if let Some(s) = solar {
        session.uncertainty.solar = s;
    }
    if let Some(s) = seed {
        session.uncertainty.seed = s;
    }
    let mut payload = serde_json::Map::new();
    payload.insert("electricity_price".into(), json!(session.scenario.name()));
    if let Some(p) = period {
        let answer = session.time_period(&p)?;
        payload.insert("time_period".into(), answer.payload);
    }
    Ok(Answer::ok(Value::Object(payload)))
}

async fn advance(
    State(s): State<Shared>,
    Path(id): Path<String>,
    uri: Uri,
    headers: HeaderMap,
    body: Bytes,
) -> Response {
    let quick = |session: &Session| session.step <= INLINE_SPAN;
    call_with((s, id, uri, headers, body), quick, |session, a| {
        let u = overrides(session, a)?;
        session.advance(&u)
    })
    .await
}

/// What an advance call sets per zone (heat, a setpoint or the baseline),
/// checked against the inputs' limits; heat wins when both are activated.
fn overrides(session: &Session, a: &Args) -> Result<Vec<Command>, CallError> {
    if let Some(k) = a.0.keys().find(|k| !session.is_input(k)) {
        return Err(CallError::BadInput(format!(
            "unknown input `{k}`: expected the names of GET /inputs/{{testid}}"
        )));
    }
    let heat = (0.0, session.case.heat_max);
    session
        .points
        .iter()
        .map(|p| {
            let what = ("heat in W", "W");
            if let Some(q) = activated(a, &p.input_u, &p.input_activate, what, heat)? {
                return Ok(Command::Heat(q));
            }
            let what = ("a temperature in K", "K");
            let limits = points::SETPOINT_LIMITS;
            let setpoint = activated(a, &p.setpoint_u, &p.setpoint_activate, what, limits)?;
            Ok(setpoint.map_or(Command::Baseline, |k| Command::Setpoint(k - KELVIN)))
        })
        .collect()
}

/// The value of input `name_u` when `name_a` is 1, within `limits`; `None` when not activated.
fn activated(
    a: &Args,
    name_u: &str,
    name_a: &str,
    (what, unit): (&str, &str),
    (low, high): (f64, f64),
) -> Result<Option<f64>, CallError> {
    let bad = |m: String| Err(CallError::BadInput(m));
    let on = match a.0.get(name_a) {
        None | Some(Value::Null) => false,
        Some(v) => match as_number(v) {
            Some(x) if x == 0.0 || x == 1.0 => x == 1.0,
            _ => return bad(format!("`{name_a}` = {v}: expected 0 or 1")),
        },
    };
    if !on {
        return Ok(None);
    }
    let value = a.number(name_u, what).map_err(CallError::BadInput)?;
    if !(low..=high).contains(&value) {
        return bad(format!(
            "`{name_u}` = {value}: out of its limits, expected {low} to {high} {unit}"
        ));
    }
    Ok(Some(value))
}

async fn forecast(
    State(s): State<Shared>,
    Path(id): Path<String>,
    uri: Uri,
    headers: HeaderMap,
    body: Bytes,
) -> Response {
    call_with((s, id, uri, headers, body), long, |session, a| {
        let names = a.names("point_names").map_err(CallError::BadInput)?;
        let horizon = input(a.number("horizon", "seconds"))?;
        let interval = input(a.number("interval", "seconds"))?;
        session.forecast(&names, horizon, interval)
    })
    .await
}

async fn results(
    State(s): State<Shared>,
    Path(id): Path<String>,
    uri: Uri,
    headers: HeaderMap,
    body: Bytes,
) -> Response {
    call_with((s, id, uri, headers, body), long, |session, a| {
        let names = a.names("point_names").map_err(CallError::BadInput)?;
        let start = input(a.number("start_time", "seconds"))?;
        let end = input(a.number("final_time", "seconds"))?;
        session.results(&names, start, end)
    })
    .await
}

/// Binds `bind` and serves until the process ends; prints the address it serves on first.
pub fn run(bind: SocketAddr, cases: Vec<TestCase>, settings: ServeSettings) -> std::io::Result<()> {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_io()
        .enable_time()
        .build()?;
    runtime.block_on(async move {
        let listener = TcpListener::bind(bind).await?;
        println!("serving BOPTEST's API on http://{}", listener.local_addr()?);
        serve(listener, cases, settings).await
    })
}
