//! The HTTP side: BOPTEST's routes over axum, answered as BOPTEST's web
//! layer (`service/web/server`) and its worker answer them. The worker's
//! calls (name, inputs, measurements, forecast points, step, initialize,
//! scenario, advance, forecast, kpi, results, version) answer in its
//! envelope `{"status", "message", "payload"}` with the same HTTP status;
//! the web layer's own do not: `select` answers `{"testid": ...}`,
//! `GET /testcases` a bare list of `{"testcaseid": ...}`, `PUT /stop` a
//! bare 200 (`OK`), `GET /status` a JSON string, an unknown `testid` 400
//! with express-validator's `{"errors": [...]}`, and what Express itself
//! answers (no such route, no such test case, a wrong method, a body over
//! the limit) is plain text.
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
use axum::extract::{DefaultBodyLimit, Path, Request as HttpRequest, State};
use axum::http::{header, HeaderMap, Method, StatusCode, Uri};
use axum::middleware::{self, Next};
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

/// The longest idle timeout, s: thirty days.
pub const MAX_IDLE_TIMEOUT: f64 = 30.0 * 86_400.0;

/// A setting out of its range, named by its field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ServeSettingsError {
    /// `max_tests` is 0.
    #[error("max_tests = 0: expected at least 1")]
    NoTests,
    /// `idle_timeout` is not a positive number of seconds within its range.
    #[error(
        "idle_timeout = {0} s: expected more than 0 and at most {MAX_IDLE_TIMEOUT} s (30 days)"
    )]
    IdleTimeout(f64),
    /// `body_limit` is 0.
    #[error("body_limit = 0: expected at least 1 byte")]
    NoBody,
}

impl ServeSettings {
    /// Sets the idle timeout from seconds, refusing what is not a positive
    /// number within [`MAX_IDLE_TIMEOUT`] (a Duration of 1e308 s panics).
    pub fn idle_timeout_secs(mut self, secs: f64) -> Result<Self, ServeSettingsError> {
        if !(secs > 0.0 && secs <= MAX_IDLE_TIMEOUT) {
            return Err(ServeSettingsError::IdleTimeout(secs));
        }
        self.idle_timeout = Duration::from_secs_f64(secs);
        Ok(self)
    }

    /// Sets the most tests running at once.
    pub fn max_tests(mut self, n: usize) -> Self {
        self.max_tests = n;
        self
    }

    /// That every setting is within its range, or the first that is not.
    pub fn validate(&self) -> Result<(), ServeSettingsError> {
        if self.max_tests == 0 {
            return Err(ServeSettingsError::NoTests);
        }
        let idle = self.idle_timeout.as_secs_f64();
        if !(idle > 0.0 && idle <= MAX_IDLE_TIMEOUT) {
            return Err(ServeSettingsError::IdleTimeout(idle));
        }
        if self.body_limit == 0 {
            return Err(ServeSettingsError::NoBody);
        }
        Ok(())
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

/// BOPTEST's worker's envelope.
fn reply(status: StatusCode, message: impl Into<String>, payload: Value) -> Response {
    let body = json!({"status": status.as_u16(), "message": message.into(), "payload": payload});
    (status, axum::Json(body)).into_response()
}

fn bad_request(message: impl Into<String>) -> Response {
    reply(StatusCode::BAD_REQUEST, message, Value::Null)
}

/// What BOPTEST's web layer answers for a `testid` that is no running
/// test: its validator's 400, express-validator's list of errors.
fn unknown_test(id: &str) -> Response {
    let error = json!({
        "type": "field",
        "value": id,
        "msg": format!("Invalid testid: {id}"),
        "path": "testid",
        "location": "params",
    });
    (
        StatusCode::BAD_REQUEST,
        axum::Json(json!({ "errors": [error] })),
    )
        .into_response()
}

/// A plain-text answer, as Express gives where no handler of BOPTEST's answers.
fn text(status: StatusCode, message: impl Into<String>) -> Response {
    (
        status,
        [(header::CONTENT_TYPE, "text/plain; charset=utf-8")],
        message.into(),
    )
        .into_response()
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
        .route("/testcases/{name}/{select}", post(select))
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
        .fallback(|method: Method, uri: Uri| async move {
            text(
                StatusCode::NOT_FOUND,
                format!("Cannot {method} {}: not one of BOPTEST's routes (GET /testcases, POST /testcases/{{testcase}}/select, ...)", uri.path()),
            )
        })
        .layer(middleware::from_fn(with_limit(limit)))
        .layer(DefaultBodyLimit::max(limit))
        .with_state(server)
}

/// The middleware that words axum's bare 405 and 413 answers: plain text
/// (as Express's own answers are) saying which methods the route takes or
/// how large a body may be.
fn with_limit(
    limit: usize,
) -> impl Fn(
    HttpRequest,
    Next,
) -> std::pin::Pin<Box<dyn std::future::Future<Output = Response> + Send>>
       + Clone
       + Send
       + Sync
       + 'static {
    move |request: HttpRequest, next: Next| {
        Box::pin(async move {
            let (method, path) = (request.method().clone(), request.uri().path().to_string());
            let response = next.run(request).await;
            match response.status() {
                StatusCode::METHOD_NOT_ALLOWED => {
                    let allow = response
                        .headers()
                        .get(header::ALLOW)
                        .and_then(|v| v.to_str().ok())
                        .unwrap_or("")
                        .to_string();
                    // axum leaves `Allow` empty where the route's methods
                    // are not known to it: say so rather than list nothing.
                    let takes = if allow.is_empty() {
                        format!("this route does not take {method}")
                    } else {
                        format!("this route takes {allow}")
                    };
                    let mut r = text(
                        StatusCode::METHOD_NOT_ALLOWED,
                        format!("Method Not Allowed: {method} {path}: {takes}"),
                    );
                    match header::HeaderValue::from_str(&allow) {
                        Ok(v) if !allow.is_empty() => {
                            r.headers_mut().insert(header::ALLOW, v);
                        }
                        _ => {
                            r.headers_mut().remove(header::ALLOW);
                        }
                    }
                    r
                }
                StatusCode::PAYLOAD_TOO_LARGE => text(
                    StatusCode::PAYLOAD_TOO_LARGE,
                    format!("request entity too large: {method} {path} sent a body over the server's limit of {limit} bytes"),
                ),
                _ => response,
            }
        })
    }
}

/// Stops the tests that no call has touched for the idle timeout.
async fn stop_idle(server: Shared) {
    let timeout = server.settings.idle_timeout;
    let every = (timeout / 4).clamp(Duration::from_millis(50), Duration::from_secs(5));
    loop {
        tokio::time::sleep(every).await;
        let stopped = {
            let mut tests = server.tests.lock().expect("the test table");
            let mut stopped = Vec::new();
            tests.retain(|id, e| {
                let busy = e
                    .last_call
                    .lock()
                    .map(|t| t.elapsed() < timeout)
                    .unwrap_or(false);
                if !busy {
                    tracing::info!(id, "stopped after the idle timeout");
                    stopped.push(e.clone());
                }
                busy
            });
            stopped
        };
        if !stopped.is_empty() {
            // Outside the table's lock and on the pool: a plant in a
            // worker process (EnergyPlus) waits for it to end.
            let _ = tokio::task::spawn_blocking(move || drop(stopped)).await;
            release_memory();
        }
    }
}

/// Hands the memory of stopped tests back to the system: glibc's
/// allocator otherwise keeps the freed history of a long test (a year of
/// minutes is hundreds of MB) for the process's next allocations.
fn release_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only returns free memory of the allocator's arenas to the system.
    unsafe {
        libc::malloc_trim(0);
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
    (id, ok): (String, &'static str),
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
        Ok(Ok(a)) if a.message.is_empty() => return reply(StatusCode::OK, ok, a.payload),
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
fn look(
    server: &Server,
    (id, ok): (&str, &str),
    f: impl FnOnce(&mut Session) -> Value,
) -> Response {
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
    reply(StatusCode::OK, ok, f(&mut session))
}

fn args(uri: &Uri, headers: &HeaderMap, body: &Bytes) -> Result<Args, Response> {
    let content_type = headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok());
    Args::parse(uri.query(), content_type, body).map_err(bad_request)
}

async fn version() -> Response {
    let version = concat!("fsid-", env!("CARGO_PKG_VERSION"));
    reply(
        StatusCode::OK,
        "Queried the version number successfully.",
        json!({"version": version, "service-version": version}),
    )
}

/// `GET /testcases`: the web layer's bare list, one `{"testcaseid"}` per test case.
async fn testcases(State(s): State<Shared>) -> Response {
    let list: Vec<Value> = s
        .cases
        .values()
        .map(|c| json!({"testcaseid": c.name}))
        .collect();
    axum::Json(list).into_response()
}

fn new_id(server: &Server) -> String {
    let n = server.counter.fetch_add(1, Ordering::Relaxed);
    let nanos = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(0);
    format!("{:016x}-{n}", nanos.rotate_left(17) ^ 0x9e37_79b9_7f4a_7c15)
}

/// `POST /testcases/{name}/select`, and the web layer's other spellings of
/// it (`select-async`, which answers before the test runs: here the test
/// runs at once, so both answer the same): `{"testid": ...}` unwrapped.
async fn select(
    State(s): State<Shared>,
    Path((name, select)): Path<(String, String)>,
    uri: Uri,
) -> Response {
    if !select.starts_with("select") {
        return text(
            StatusCode::NOT_FOUND,
            format!(
                "Cannot POST {}: not one of BOPTEST's routes (POST /testcases/{{testcase}}/select)",
                uri.path()
            ),
        );
    }
    let Some(case) = s.cases.get(&name).cloned() else {
        let known: Vec<&str> = s.cases.keys().map(String::as_str).collect();
        return text(
            StatusCode::NOT_FOUND,
            format!(
                "Not Found: no test case `{name}` (GET /testcases lists them: {})",
                known.join(", ")
            ),
        );
    };
    let mut tests = s.tests.lock().expect("the test table");
    if tests.len() >= s.settings.max_tests {
        return text(
            StatusCode::SERVICE_UNAVAILABLE,
            format!(
                "{} tests are running, the most this server takes (--max-tests): stop one (PUT /stop/{{testid}})",
                tests.len()
            ),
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
    axum::Json(json!({ "testid": id })).into_response()
}

/// `PUT /stop/{testid}`: the web layer's bare 200.
async fn stop(State(s): State<Shared>, Path(id): Path<String>) -> Response {
    let removed = s.tests.lock().expect("the test table").remove(&id);
    match removed {
        Some(entry) => {
            // A plant in a worker process (EnergyPlus) ends it and waits for
            // its last output: on the pool, answered when it is done.
            let _ = tokio::task::spawn_blocking(move || drop(entry)).await;
            release_memory();
            text(StatusCode::OK, "OK")
        }
        None => unknown_test(&id),
    }
}

/// `GET /status/{testid}`: the web layer's JSON string.
async fn status(State(s): State<Shared>, Path(id): Path<String>) -> Response {
    match entry(&s, &id) {
        Some(_) => axum::Json(json!("Running")).into_response(),
        None => unknown_test(&id),
    }
}

async fn name(State(s): State<Shared>, Path(id): Path<String>) -> Response {
    let ok = "Queried the name of the test case successfully.";
    look(&s, (&id, ok), |x| json!({"name": x.case.name}))
}

async fn inputs(State(s): State<Shared>, Path(id): Path<String>) -> Response {
    let ok = "Queried the inputs successfully.";
    look(&s, (&id, ok), |x| points::inputs(&x.case))
}

async fn measurements(State(s): State<Shared>, Path(id): Path<String>) -> Response {
    let ok = "Queried the measurements successfully.";
    look(&s, (&id, ok), |x| points::measurements(&x.case))
}

async fn forecast_points(State(s): State<Shared>, Path(id): Path<String>) -> Response {
    let ok = "Queried the forecast points and their meta-data successfully.";
    look(&s, (&id, ok), |x| points::forecast_points(&x.case))
}

async fn kpi(State(s): State<Shared>, Path(id): Path<String>) -> Response {
    look(&s, (&id, "Queried KPIs successfully."), Session::kpi)
}

async fn get_step(State(s): State<Shared>, Path(id): Path<String>) -> Response {
    let ok = "Queried the control step successfully.";
    look(&s, (&id, ok), |x| json!(x.step))
}

async fn get_scenario(State(s): State<Shared>, Path(id): Path<String>) -> Response {
    let ok = "Queried current test case for scenario successfully.";
    look(&s, (&id, ok), |x| {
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

/// What a call answers in its message when all went well.
type Ok = &'static str;

/// Parses the arguments, then runs `call` with them on the session (on the
/// blocking pool unless `quick`, see [`with_session`]).
async fn call_with<F>(
    (s, id, uri, headers, body): Request,
    (ok, quick): (Ok, fn(&Session) -> bool),
    call: F,
) -> Response
where
    F: FnOnce(&mut Session, &Args) -> Result<Answer, CallError> + Send + 'static,
{
    if entry(&s, &id).is_none() {
        return unknown_test(&id);
    }
    let a = match args(&uri, &headers, &body) {
        Ok(a) => a,
        Err(r) => return r,
    };
    with_session(s, (id, ok), quick, move |session| call(session, &a)).await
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
    let ok = "Test simulation initialized successfully.";
    call_with((s, id, uri, headers, body), (ok, long), |session, a| {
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
    let ok = "Control step set successfully.";
    call_with((s, id, uri, headers, body), (ok, long), |session, a| {
        let step = input(a.number("step", "a step in seconds"))?;
        if !(step > 0.0 && step <= MAX_SPAN) {
            return Err(CallError::BadInput(format!(
                "step = {step}: expected more than 0 and at most {MAX_SPAN} s"
            )));
        }
        if let Some(dt) = session.case.timestep {
            if !crate::testcase::whole(step, dt) {
                return Err(CallError::BadInput(format!(
                    "step = {step}: expected a whole number of the plant's timestep ({dt} s)"
                )));
            }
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
    let ok = "Test case scenario was set successfully.";
    call_with((s, id, uri, headers, body), (ok, long), scenario).await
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
    // BOPTEST's answer: each key the value set by this call, null where it set none.
    let mut payload = json!({
        "electricity_price": price.map(Scenario::name),
        "time_period": null,
        "temperature_uncertainty": temperature.flatten().map(Level::name),
        "solar_uncertainty": solar.flatten().map(Level::name),
        "seed": seed,
    });
    if let Some(p) = period {
        let answer = session.time_period(&p)?;
        payload["time_period"] = answer.payload;
    }
    Ok(Answer::ok(payload))
}

async fn advance(
    State(s): State<Shared>,
    Path(id): Path<String>,
    uri: Uri,
    headers: HeaderMap,
    body: Bytes,
) -> Response {
    // A plant with its own timestep (EnergyPlus) takes milliseconds a step: on the pool.
    let quick = |session: &Session| session.case.timestep.is_none() && session.step <= INLINE_SPAN;
    let ok = "Advanced simulation successfully.";
    call_with((s, id, uri, headers, body), (ok, quick), |session, a| {
        let (u, warnings) = overrides(session, a)?;
        let mut answer = session.advance(&u)?;
        if !warnings.is_empty() && answer.message.is_empty() {
            answer.message = warnings.join(" ");
        }
        Ok(answer)
    })
    .await
}

/// What an advance call sets per zone (heat, a setpoint or the baseline);
/// heat wins when both are activated. A value past its input's limits is
/// held to the limit with a warning, as BOPTEST does; one that is no
/// number is refused.
fn overrides(session: &Session, a: &Args) -> Result<(Vec<Command>, Vec<String>), CallError> {
    if let Some(k) = a.0.keys().find(|k| !session.is_input(k)) {
        return Err(CallError::BadInput(format!(
            "Unexpected input variable: {k}: expected the names of GET /inputs/{{testid}}"
        )));
    }
    let heat = (0.0, session.case.heat_max);
    let mut warnings = Vec::new();
    let commands = session
        .points
        .iter()
        .map(|p| {
            let what = ("heat in W", "W");
            if let Some(q) = activated(
                a,
                (&p.input_u[..], &p.input_activate[..]),
                what,
                heat,
                &mut warnings,
            )? {
                return Ok(Command::Heat(q));
            }
            let what = ("a temperature in K", "K");
            let limits = points::SETPOINT_LIMITS;
            let names = (p.setpoint_u.as_str(), p.setpoint_activate.as_str());
            let setpoint = activated(a, names, what, limits, &mut warnings)?;
            Ok(setpoint.map_or(Command::Baseline, |k| Command::Setpoint(k - KELVIN)))
        })
        .collect::<Result<_, CallError>>()?;
    Ok((commands, warnings))
}

/// Whether an `_activate` input is on: 0 or 1 as a number, a boolean or
/// text (`True`/`true`/`False`/`false` too, as BOPTEST takes them).
fn switched_on(name_a: &str, v: &Value) -> Result<bool, CallError> {
    let word = v.as_str().map(str::trim);
    match (as_number(v), word) {
        (Some(x), _) if x == 0.0 || x == 1.0 => Ok(x == 1.0),
        (_, Some("True" | "true")) => Ok(true),
        (_, Some("False" | "false")) => Ok(false),
        _ => Err(CallError::BadInput(format!(
            "`{name_a}` = {v}: expected 0 or 1 (or true, false)"
        ))),
    }
}

/// The value of input `name_u` when `name_a` is 1, held within `limits`
/// (a warning in `warnings` when it was not); `None` when not activated.
fn activated(
    a: &Args,
    (name_u, name_a): (&str, &str),
    (what, unit): (&str, &str),
    (low, high): (f64, f64),
    warnings: &mut Vec<String>,
) -> Result<Option<f64>, CallError> {
    let on = match a.0.get(name_a) {
        None | Some(Value::Null) => false,
        Some(v) => switched_on(name_a, v)?,
    };
    if !on {
        return Ok(None);
    }
    let value = a.number(name_u, what).map_err(CallError::BadInput)?;
    let held = value.clamp(low, high);
    if held != value {
        let side = if value > high {
            "above maximum"
        } else {
            "below minimum"
        };
        warnings.push(format!(
            "WARNING: value of {value} for {name_u} is {side} of {held} {unit}. Using {held}."
        ));
    }
    Ok(Some(held))
}

async fn forecast(
    State(s): State<Shared>,
    Path(id): Path<String>,
    uri: Uri,
    headers: HeaderMap,
    body: Bytes,
) -> Response {
    let ok = "Queried the forecast data successfully.";
    call_with((s, id, uri, headers, body), (ok, long), |session, a| {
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
    let ok = "Queried results data successfully.";
    call_with((s, id, uri, headers, body), (ok, long), |session, a| {
        let names = a.names("point_names").map_err(CallError::BadInput)?;
        let start = input(a.time("start_time"))?;
        let end = input(a.time("final_time"))?;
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
