//! One EnergyPlus run on its own thread, met at every zone timestep.
//!
//! EnergyPlus drives time: it calls back at the start of each zone timestep
//! (fsid's inputs go into the actuators there, before the heat balance reads
//! them), at the end of each system timestep (the heat the HVAC delivered is
//! summed) and at the end of each zone timestep (the outputs are read). The
//! callbacks find their run in a thread-local context (they get only
//! EnergyPlus's state) and talk to fsid through an [`Exchange`]: fsid sends
//! one step's inputs, EnergyPlus answers with that step's outputs; two
//! channels to a thread of fsid ([`Session`]), or the worker's pipes
//! straight from the callback (`crate::worker`), one message each way a
//! zone timestep. Warm-up days
//! run under the model's own controls; the state at their end is the state
//! at the first step.

use std::cell::RefCell;
use std::ffi::{CStr, CString};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::library::{Api, State};

/// An output variable of EnergyPlus, by name and key.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Variable {
    /// EnergyPlus's name, `Zone Mean Air Temperature`.
    pub name: String,
    /// Its key, a zone or component, `Core_ZN`.
    pub key: String,
    /// What it is to fsid, for messages (`T_core in the plant map`).
    pub role: String,
}

/// An EnergyPlus actuator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Actuator {
    /// The component type, `OtherEquipment`.
    pub component: String,
    /// The control type, `Power Level`.
    pub control: String,
    /// The component's name, `CORE_ZN FSID HEAT`.
    pub key: String,
    /// What it is to fsid, for messages.
    pub role: String,
}

/// What a run exchanges, and where it runs.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Setup {
    /// `libenergyplusapi`.
    pub library: PathBuf,
    /// The working copy of the model.
    pub model: PathBuf,
    /// The weather file, given to EnergyPlus as `-w`.
    pub weather: PathBuf,
    /// EnergyPlus's output folder (`-d`).
    pub folder: PathBuf,
    /// Read at the end of each zone timestep.
    pub outputs: Vec<Variable>,
    /// Energies (J) summed over each zone timestep's system timesteps,
    /// answered as the step's mean rate, W.
    pub delivered: Vec<Variable>,
    /// Set from fsid's inputs at the start of each zone timestep.
    pub actuators: Vec<Actuator>,
    /// Held at a value from the first step on.
    pub held: Vec<(Actuator, f64)>,
    /// Meters read at the end of each zone timestep (J over the step).
    pub meters: Vec<String>,
}

/// What a run tells fsid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Event {
    /// Warm-up is over: the outputs at the first step's start.
    Started {
        /// The outputs, in the setup's order.
        outputs: Vec<f64>,
        /// The zone timestep, s.
        timestep: f64,
        /// EnergyPlus's day of the year of the first step (1 = 1 January).
        day_of_year: i32,
        /// EnergyPlus's weekday of the first step (1 = Sunday .. 7 = Saturday).
        day_of_week: i32,
    },
    /// One zone timestep done.
    Step {
        /// The outputs at its end.
        outputs: Vec<f64>,
        /// The mean of each delivered energy's rate over it, W.
        delivered: Vec<f64>,
        /// Each meter over it, J.
        meters: Vec<f64>,
        /// EnergyPlus's own time on it, s: from the inputs to the outputs,
        /// and from the last step's outputs to asking for these inputs,
        /// less fsid's time in the callbacks.
        seconds: f64,
        /// fsid's own time in EnergyPlus's callbacks over it, s: the data
        /// exchange API calls (the answer's encoding and sending aside).
        callbacks: f64,
        /// CPU time of the run's thread over it, s: EnergyPlus's own
        /// (between the callbacks) and fsid's in the callbacks (the API
        /// calls, waiting for the inputs and sending the answer: the
        /// exchange's share on this side, load or not).
        cpu: Cpu,
    },
    /// The run is over before fsid was: why, in one line.
    Ended(String),
}

/// CPU time, s, split between EnergyPlus and fsid's callbacks.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Cpu {
    /// EnergyPlus's own, between the callbacks.
    pub energyplus: f64,
    /// fsid's, in the callbacks.
    pub callbacks: f64,
}

/// The environment variable that asks for the CPU times of the exchange
/// (`1`): each reading of a thread's CPU clock is a system call, some
/// 0.6 us, eight of them a zone timestep, so they are off by default.
pub const CPU_TIMING_VAR: &str = "FSID_ENERGYPLUS_CPU_TIMING";

/// Whether [`CPU_TIMING_VAR`] asks for the CPU times.
pub fn cpu_timing() -> bool {
    static ON: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *ON.get_or_init(|| std::env::var_os(CPU_TIMING_VAR).is_some_and(|v| v == "1"))
}

/// This thread's CPU time, s (CLOCK_THREAD_CPUTIME_ID): what it ran,
/// whatever the machine's load made it wait; 0 unless [`cpu_timing`].
pub fn thread_cpu() -> f64 {
    if !cpu_timing() {
        return 0.0;
    }
    #[repr(C)]
    struct Timespec {
        seconds: i64,
        nanoseconds: i64,
    }
    unsafe extern "C" {
        fn clock_gettime(clock: i32, t: *mut Timespec) -> i32;
    }
    const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
    let mut t = Timespec {
        seconds: 0,
        nanoseconds: 0,
    };
    // SAFETY: clock_gettime writes one timespec into `t`, which lives here.
    if unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut t) } != 0 {
        return 0.0;
    }
    t.seconds as f64 + 1e-9 * t.nanoseconds as f64
}

/// The handles of a run, resolved once EnergyPlus's data are ready.
struct Handles {
    outputs: Vec<i32>,
    delivered: Vec<i32>,
    actuators: Vec<i32>,
    held: Vec<(i32, f64)>,
    meters: Vec<i32>,
}

/// A run's side of the exchange, where its callbacks find it.
struct Context {
    api: std::sync::Arc<Api>,
    setup: Setup,
    handles: Option<Handles>,
    link: Box<dyn Exchange>,
    /// The outputs at the end of the last warm-up step.
    warm: Vec<f64>,
    started: bool,
    /// fsid is gone or a name is unknown: every later callback returns at once.
    stopped: bool,
    delivered_j: Vec<f64>,
    stepping: Option<Instant>,
    /// When the last step's outputs went out, and EnergyPlus's time from
    /// then to asking for the next inputs (its own, counted with that step).
    answered: Option<Instant>,
    between: f64,
    /// fsid's time in the callbacks since the step's inputs came, s.
    callbacks: f64,
    /// CPU time since the last step's answer, and the thread's CPU clock
    /// when the last callback returned.
    cpu: Cpu,
    cpu_mark: f64,
    timestep: f64,
}

/// The run's end of the exchange with fsid, as the callbacks use it.
pub trait Exchange {
    /// Tells fsid `event`; false when fsid is gone.
    fn send(&mut self, event: &Event) -> bool;
    /// The next zone timestep's inputs; `None` when fsid is gone (the run stops).
    fn inputs(&mut self) -> Option<Vec<f64>>;
}

/// The channels to a [`Session`] on another thread of the same process.
struct Channels {
    events: Sender<Event>,
    inputs: Receiver<Vec<f64>>,
}

impl Exchange for Channels {
    fn send(&mut self, event: &Event) -> bool {
        self.events.send(event.clone()).is_ok()
    }

    fn inputs(&mut self) -> Option<Vec<f64>> {
        self.inputs.recv().ok()
    }
}

thread_local! {
    static RUN: RefCell<Option<Context>> = const { RefCell::new(None) };
}

/// A run in progress: fsid's side of the exchange.
pub struct Session {
    inputs: Option<Sender<Vec<f64>>>,
    events: Receiver<Event>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Session {
    /// Starts `setup`'s run on `api` and waits for the end of its warm-up.
    pub fn start(api: std::sync::Arc<Api>, setup: Setup) -> Result<(Self, Event), String> {
        let (input_tx, input_rx) = channel();
        let (event_tx, event_rx) = channel();
        let thread = std::thread::Builder::new()
            .name("energyplus".into())
            .spawn(move || {
                let link = Channels {
                    events: event_tx,
                    inputs: input_rx,
                };
                run(api, setup, Box::new(link))
            })
            .map_err(|e| format!("cannot start EnergyPlus's thread ({e})"))?;
        let mut session = Self {
            inputs: Some(input_tx),
            events: event_rx,
            thread: Some(thread),
        };
        match session.next()? {
            started @ Event::Started { .. } => Ok((session, started)),
            other => Err(format!("EnergyPlus answered {other:?} before starting")),
        }
    }

    fn next(&mut self) -> Result<Event, String> {
        match self.events.recv() {
            Ok(Event::Ended(why)) => Err(why),
            Ok(e) => Ok(e),
            Err(_) => Err("EnergyPlus's thread ended without a word".into()),
        }
    }

    /// One zone timestep with `inputs` in the actuators.
    pub fn step(&mut self, inputs: Vec<f64>) -> Result<Event, String> {
        let sent = self.inputs.as_ref().map(|tx| tx.send(inputs));
        if !matches!(sent, Some(Ok(()))) {
            // The run ended: its event says why.
            return self.next().and(Err("EnergyPlus's run ended".into()));
        }
        self.next()
    }
}

impl Drop for Session {
    /// Closing the inputs stops EnergyPlus at its next callback.
    fn drop(&mut self) {
        drop(self.inputs.take());
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn cstring(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).expect("no NUL left")
}

/// EnergyPlus from start to end on this thread, met through `link`; its
/// end told as an event.
pub fn run(api: std::sync::Arc<Api>, setup: Setup, link: Box<dyn Exchange>) {
    // SAFETY: stateNew takes nothing and returns a fresh state, freed below.
    let state = unsafe { (api.state_new)() };
    let folder = setup.folder.clone();
    let args: Vec<CString> = [
        "energyplus".to_string(),
        "-d".into(),
        setup.folder.display().to_string(),
        "-w".into(),
        setup.weather.display().to_string(),
        setup.model.display().to_string(),
    ]
    .iter()
    .map(|a| cstring(a))
    .collect();
    let argv: Vec<*const std::ffi::c_char> = args.iter().map(|a| a.as_ptr()).collect();
    // SAFETY: the state is live; the callbacks are `extern "C" fn(State)`
    // as the API declares; the names are NUL-terminated and outlive the calls.
    unsafe {
        (api.console_output)(state, 0);
        (api.begin_zone_step)(state, begin_zone_step);
        (api.end_system_step)(state, end_system_step);
        (api.end_zone_step)(state, end_zone_step);
        for v in setup.outputs.iter().chain(&setup.delivered) {
            let (name, key) = (cstring(&v.name), cstring(&v.key));
            (api.request_variable)(state, name.as_ptr(), key.as_ptr());
        }
    }
    let n_delivered = setup.delivered.len();
    RUN.with(|r| {
        *r.borrow_mut() = Some(Context {
            api: api.clone(),
            setup,
            handles: None,
            link,
            warm: vec![],
            started: false,
            stopped: false,
            delivered_j: vec![0.0; n_delivered],
            stepping: None,
            answered: None,
            between: 0.0,
            callbacks: 0.0,
            cpu: Cpu::default(),
            cpu_mark: 0.0,
            timestep: 0.0,
        })
    });
    // SAFETY: argv holds argc pointers to NUL-terminated strings that live
    // to the end of the call; the state is live.
    let rc = unsafe { (api.energyplus)(state, argv.len() as i32, argv.as_ptr()) };
    let context = RUN.with(|r| r.borrow_mut().take());
    // SAFETY: the run is over; nothing uses the state after this.
    unsafe { (api.state_delete)(state) };
    let Some(mut context) = context else { return };
    if !context.stopped {
        let why = match first_error(&folder) {
            Some(e) => e,
            None if rc != 0 => format!(
                "EnergyPlus failed (status {rc}; see {})",
                folder.join("eplusout.err").display()
            ),
            None => "EnergyPlus's run period ended (31 December) before fsid's run did".into(),
        };
        context.link.send(&Event::Ended(why));
    }
}

/// EnergyPlus's first severe error (else its fatal) from `folder/eplusout.err`, one line with the file.
pub fn first_error(folder: &Path) -> Option<String> {
    let file = folder.join("eplusout.err");
    let text = std::fs::read_to_string(&file).ok()?;
    let pick = |tag: &str| {
        text.lines()
            .find_map(|l| l.trim_start().strip_prefix(tag))
            .map(|m| m.trim().to_string())
    };
    let message = pick("** Severe  **").or_else(|| pick("**  Fatal  **"))?;
    Some(format!("EnergyPlus: {message} ({})", file.display()))
}

/// Runs `f` on the thread's context, if it has a live one.
/// The thread's CPU time is EnergyPlus's between callbacks and fsid's in
/// them (once the run has started).
fn with_context(f: impl FnOnce(&mut Context, State), state: State) {
    RUN.with(|r| {
        if let Ok(mut c) = r.try_borrow_mut() {
            if let Some(c) = c.as_mut().filter(|c| !c.stopped) {
                let entered = thread_cpu();
                if c.started {
                    c.cpu.energyplus += entered - c.cpu_mark;
                }
                f(c, state);
                let left = thread_cpu();
                if c.started {
                    c.cpu.callbacks += left - entered;
                }
                c.cpu_mark = left;
            }
        }
    });
}

impl Context {
    /// Whether the API's data are ready (handles resolved) and this is the weather-file run.
    fn ready(&mut self, state: State) -> bool {
        // SAFETY: `state` is the live state EnergyPlus called back with.
        if unsafe { (self.api.data_ready)(state) } == 0 {
            return false;
        }
        if self.handles.is_none() {
            match self.resolve(state) {
                Ok(h) => self.handles = Some(h),
                Err(why) => {
                    self.stop(state);
                    self.link.send(&Event::Ended(why));
                    return false;
                }
            }
        }
        // 3: a weather-file run period (not sizing).
        // SAFETY: as above.
        unsafe { (self.api.kind_of_sim)(state) == 3 }
    }

    fn warming_up(&self, state: State) -> bool {
        // SAFETY: `state` is the live state EnergyPlus called back with.
        unsafe { (self.api.warmup)(state) != 0 }
    }

    fn stop(&mut self, state: State) {
        self.stopped = true;
        // SAFETY: as above; stopSimulation only sets a flag EnergyPlus reads.
        unsafe { (self.api.stop)(state) };
    }

    fn resolve(&self, state: State) -> Result<Handles, String> {
        let api = &self.api;
        let mut unknown = Vec::new();
        let mut variable = |v: &Variable| {
            let (name, key) = (cstring(&v.name), cstring(&v.key));
            // SAFETY: live state, NUL-terminated names alive for the call.
            let h = unsafe { (api.variable_handle)(state, name.as_ptr(), key.as_ptr()) };
            if h < 0 {
                unknown.push(Unknown::Variable(v.clone()));
            }
            h
        };
        let outputs = self.setup.outputs.iter().map(&mut variable).collect();
        let delivered = self.setup.delivered.iter().map(&mut variable).collect();
        let mut actuator = |a: &Actuator| {
            let (c, t, k) = (cstring(&a.component), cstring(&a.control), cstring(&a.key));
            // SAFETY: as above.
            let h = unsafe { (api.actuator_handle)(state, c.as_ptr(), t.as_ptr(), k.as_ptr()) };
            if h < 0 {
                unknown.push(Unknown::Actuator(a.clone()));
            }
            h
        };
        let actuators = self.setup.actuators.iter().map(&mut actuator).collect();
        let held = self
            .setup
            .held
            .iter()
            .map(|(a, v)| (actuator(a), *v))
            .collect();
        let meters = self
            .setup
            .meters
            .iter()
            .map(|m| {
                let name = cstring(m);
                // SAFETY: as above.
                let h = unsafe { (api.meter_handle)(state, name.as_ptr()) };
                if h < 0 {
                    unknown.push(Unknown::Meter(m.clone()));
                }
                h
            })
            .collect();
        if let Some(u) = unknown.first() {
            // SAFETY: as above; the list is a NUL-terminated string EnergyPlus allocated.
            let list = unsafe {
                let p = (api.list_all)(state);
                if p.is_null() {
                    String::new()
                } else {
                    CStr::from_ptr(p).to_string_lossy().into_owned()
                }
            };
            return Err(u.message(&list));
        }
        Ok(Handles {
            outputs,
            delivered,
            actuators,
            held,
            meters,
        })
    }

    fn read(&self, state: State, handles: &[i32]) -> Vec<f64> {
        handles
            .iter()
            // SAFETY: live state, handles EnergyPlus gave for it.
            .map(|&h| unsafe { (self.api.variable_value)(state, h) })
            .collect()
    }
}

/// A name EnergyPlus does not know.
enum Unknown {
    Variable(Variable),
    Actuator(Actuator),
    Meter(String),
}

impl Unknown {
    /// One line: what, for what, and EnergyPlus's closest names from `list`
    /// (its `listAllAPIDataCSV`).
    fn message(&self, list: &str) -> String {
        let (what, kind, wanted, role) = match self {
            Unknown::Variable(v) => (
                format!("output variable `{}` of `{}`", v.name, v.key),
                "OutputVariable",
                format!("{}:{}", v.name, v.key),
                v.role.as_str(),
            ),
            Unknown::Actuator(a) => (
                format!(
                    "actuator `{}` / `{}` of `{}`",
                    a.component, a.control, a.key
                ),
                "Actuator",
                format!("{}:{}:{}", a.component, a.control, a.key),
                a.role.as_str(),
            ),
            Unknown::Meter(m) => (format!("meter `{m}`"), "OutputMeter", m.clone(), "a meter"),
        };
        let close = close_matches(list, kind, &wanted);
        let hint = if close.is_empty() {
            String::new()
        } else {
            format!("; closest: {}", close.join(", "))
        };
        format!("EnergyPlus has no {what} ({role}){hint}")
    }
}

/// The three entries of `kind` in EnergyPlus's list closest to `wanted`, as `A:B[:C]`.
fn close_matches(list: &str, kind: &str, wanted: &str) -> Vec<String> {
    let mut scored: Vec<(f64, String)> = list
        .lines()
        .filter_map(|l| {
            let mut f = l.split(',');
            (f.next()? == kind).then(|| {
                let parts: Vec<&str> = f.collect();
                // The last field is the unit.
                let n = match kind {
                    "Actuator" => 3,
                    "OutputVariable" => 2,
                    _ => 1,
                };
                parts.iter().take(n).copied().collect::<Vec<_>>().join(":")
            })
        })
        .map(|c| {
            let d = strsim::normalized_levenshtein(&c.to_lowercase(), &wanted.to_lowercase());
            (d, c)
        })
        .collect();
    scored.sort_by(|a, b| b.0.total_cmp(&a.0));
    scored.dedup_by(|a, b| a.1 == b.1);
    scored.into_iter().take(3).map(|(_, c)| c).collect()
}

extern "C" fn begin_zone_step(state: State) {
    with_context(
        |c, state| {
            if !c.ready(state) || c.warming_up(state) {
                return;
            }
            if !c.started {
                c.started = true;
                // SAFETY: live state.
                let (timestep, doy, dow) = unsafe {
                    (
                        (c.api.zone_time_step)(state) * 3600.0,
                        (c.api.day_of_year)(state),
                        (c.api.day_of_week)(state),
                    )
                };
                c.timestep = timestep;
                let started = Event::Started {
                    outputs: std::mem::take(&mut c.warm),
                    timestep,
                    day_of_year: doy,
                    day_of_week: dow,
                };
                if !c.link.send(&started) {
                    return c.stop(state);
                }
            }
            c.between = c.answered.take().map_or(0.0, |t| t.elapsed().as_secs_f64());
            let Some(inputs) = c.link.inputs() else {
                return c.stop(state);
            };
            let came = Instant::now();
            c.stepping = Some(came);
            c.callbacks = 0.0;
            let Some(h) = &c.handles else { return };
            for (&a, v) in h.actuators.iter().zip(&inputs) {
                // SAFETY: live state, an actuator handle EnergyPlus gave for it.
                unsafe { (c.api.set_actuator)(state, a, *v) };
            }
            for &(a, v) in &h.held {
                // SAFETY: as above.
                unsafe { (c.api.set_actuator)(state, a, v) };
            }
            c.delivered_j.iter_mut().for_each(|d| *d = 0.0);
            c.callbacks += came.elapsed().as_secs_f64();
        },
        state,
    )
}

extern "C" fn end_system_step(state: State) {
    with_context(
        |c, state| {
            if c.stepping.is_none() || !c.ready(state) {
                return;
            }
            let entered = Instant::now();
            let Some(h) = &c.handles else { return };
            let values = c.read(state, &h.delivered);
            for (d, v) in c.delivered_j.iter_mut().zip(values) {
                *d += v;
            }
            c.callbacks += entered.elapsed().as_secs_f64();
        },
        state,
    )
}

extern "C" fn end_zone_step(state: State) {
    with_context(
        |c, state| {
            if !c.ready(state) {
                return;
            }
            let entered = Instant::now();
            let Some(h) = &c.handles else { return };
            let outputs = c.read(state, &h.outputs);
            if c.warming_up(state) || !c.started {
                c.warm = outputs;
                return;
            }
            let Some(since) = c.stepping.take() else {
                return;
            };
            let meters = h
                .meters
                .iter()
                // SAFETY: live state, meter handles EnergyPlus gave for it.
                .map(|&m| unsafe { (c.api.meter_value)(state, m) })
                .collect();
            // The answer's encoding and sending is neither EnergyPlus's
            // time nor the callbacks': it is the round trip's.
            let callbacks = c.callbacks + entered.elapsed().as_secs_f64();
            let step = Event::Step {
                outputs,
                delivered: c.delivered_j.iter().map(|j| j / c.timestep).collect(),
                meters,
                seconds: since.elapsed().as_secs_f64() + c.between - callbacks,
                callbacks,
                // This callback's own CPU time, the answer's sending in it,
                // counts with the next step's.
                cpu: std::mem::take(&mut c.cpu),
            };
            if !c.link.send(&step) {
                c.stop(state);
            }
            c.answered = Some(Instant::now());
        },
        state,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn close_matches_come_from_the_list_of_their_kind() {
        let list =
            "**ACTUATORS**\nActuator,Zone Temperature Control,Heating Setpoint,CORE_ZN,[C]\n\
                    OutputVariable,Zone Mean Air Temperature,CORE_ZN,C\n\
                    OutputVariable,Zone Mean Air Temperature,PERIMETER_ZN_1,C\n\
                    OutputVariable,Zone Air System Sensible Heating Rate,CORE_ZN,W\n";
        let c = close_matches(list, "OutputVariable", "Zone Mean Air Temperature:Core_Zn");
        assert_eq!(c[0], "Zone Mean Air Temperature:CORE_ZN");
        assert_eq!(c.len(), 3);
        let a = close_matches(
            list,
            "Actuator",
            "Zone Temperature Control:Heating Setpoint:X",
        );
        assert_eq!(a, vec!["Zone Temperature Control:Heating Setpoint:CORE_ZN"]);
    }
}
