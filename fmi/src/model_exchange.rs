//! The model-exchange interface: the FMU gives derivatives and event
//! indicators, fsid integrates ([`crate::integrator`]). Each communication
//! step runs the FMI 2.0 protocol (spec. section 3.2.3): continuous-time
//! mode between events; event mode and the `fmi2NewDiscreteStates`
//! iteration at time events (`nextEventTime`), state events (an indicator
//! changed sign) and step events (`fmi2CompletedIntegratorStep` asked).
//! Inputs (section 3.2.1): a value set at a communication point that differs
//! from the one the FMU has is a discontinuous change, so an event (event
//! mode, the inputs set, the `fmi2NewDiscreteStates` iteration, new nominal
//! values if the FMU says so, the integrator restarted); an FMU whose
//! relations switch only at events sees it only so. Inputs given a rate
//! ([`Simulator::set_real_input_derivatives`]) are continuous: set at every
//! evaluation inside the step, without events.

use std::collections::{HashMap, HashSet};
use std::sync::Arc;

use crate::ffi::{self, EventInfo};
use crate::instance::{symbol, Instance, Kind};
use crate::integrator::{IntegratorError, Ode, Settings, Statistics, Stop, TrBdf2};
use crate::jacobian::Sparsity;
use crate::{FmiError, Fmu, Simulator, VariableType};

struct Functions {
    enter_event_mode: ffi::ComponentCall,
    new_discrete_states: ffi::NewDiscreteStates,
    enter_continuous_time_mode: ffi::ComponentCall,
    completed_integrator_step: ffi::CompletedIntegratorStep,
    set_time: ffi::SetTime,
    set_continuous_states: ffi::SetVector,
    get_derivatives: ffi::GetVector,
    get_event_indicators: ffi::GetVector,
    get_continuous_states: ffi::GetVector,
    get_nominals: ffi::GetVector,
}

/// How many events of each kind the FMU has had.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct EventCounts {
    /// Time events (the FMU's `nextEventTime`).
    pub time: usize,
    /// State events (an event indicator crossing zero).
    pub state: usize,
    /// Step events (`enterEventMode` after a completed integrator step).
    pub step: usize,
    /// Discontinuous input changes at communication points.
    pub input: usize,
}

/// An input's place: value references are numbered per type.
type InputKey = (VariableType, u32);

/// Real inputs that change linearly over the current step, from `t0`.
#[derive(Debug, Default)]
struct Ramp {
    t0: f64,
    refs: Vec<u32>,
    start: Vec<f64>,
    rates: Vec<f64>,
}

impl Ramp {
    fn at(&self, t: f64) -> Vec<f64> {
        self.start
            .iter()
            .zip(&self.rates)
            .map(|(v, r)| v + r * (t - self.t0))
            .collect()
    }

    fn remove(&mut self, r: u32) {
        if let Some(i) = self.refs.iter().position(|x| *x == r) {
            self.refs.swap_remove(i);
            self.start.swap_remove(i);
            self.rates.swap_remove(i);
        }
    }
}

/// An FMU instantiated for model exchange, integrated by fsid's TR-BDF2 with the FMI event protocol.
pub struct ModelExchange {
    instance: Instance,
    functions: Functions,
    states: usize,
    indicators: usize,
    rtol: f64,
    /// From the ModelStructure's dependencies, when it lists them all.
    sparsity: Option<Arc<Sparsity>>,
    integrator: Option<TrBdf2>,
    next_time_event: Option<f64>,
    time: f64,
    /// How many events of each kind it has had.
    pub events: EventCounts,
    /// The FMU's inputs, and the value each has now (its start value until set).
    inputs: HashMap<InputKey, f64>,
    is_input: HashSet<InputKey>,
    ramp: Ramp,
    initialized: bool,
    /// In event mode since an input changed; the iteration runs at the next get or step.
    input_event: bool,
}

/// The FMU seen as an ODE by the integrator.
struct System<'a> {
    instance: &'a mut Instance,
    functions: &'a Functions,
    ramp: &'a Ramp,
}

impl System<'_> {
    fn call(&mut self, function: &'static str, status: ffi::Status) -> Result<(), FmiError> {
        self.instance.check(function, status)
    }

    /// Time, states, and the ramping inputs at that time.
    fn set(&mut self, t: f64, x: &[f64]) -> Result<(), FmiError> {
        let c = self.instance.component;
        // SAFETY: `c` is the live component of `instance` (freed only in
        // its Drop, which cannot run while it is borrowed here).
        let s = unsafe { (self.functions.set_time)(c, t) };
        self.call("fmi2SetTime", s)?;
        // SAFETY: as above; the pointer and length are those of the slice `x`.
        let s = unsafe { (self.functions.set_continuous_states)(c, x.as_ptr(), x.len()) };
        self.call("fmi2SetContinuousStates", s)?;
        if self.ramp.refs.is_empty() {
            return Ok(());
        }
        self.instance.set_real(&self.ramp.refs, &self.ramp.at(t))
    }

    fn get(
        &mut self,
        function: &'static str,
        f: ffi::GetVector,
        out: &mut [f64],
    ) -> Result<(), FmiError> {
        // SAFETY: the component is live (see `set`); `f` writes at most
        // `out.len()` values into `out`.
        let s = unsafe { f(self.instance.component, out.as_mut_ptr(), out.len()) };
        self.call(function, s)
    }
}

impl Ode for System<'_> {
    type Error = FmiError;

    fn derivatives(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), FmiError> {
        self.set(t, x)?;
        self.get("fmi2GetDerivatives", self.functions.get_derivatives, dx)
    }

    fn indicators(&mut self, t: f64, x: &[f64], z: &mut [f64]) -> Result<(), FmiError> {
        if z.is_empty() {
            return Ok(());
        }
        self.set(t, x)?;
        self.get(
            "fmi2GetEventIndicators",
            self.functions.get_event_indicators,
            z,
        )
    }
}

impl ModelExchange {
    /// Loads the binary and instantiates the FMU's model-exchange interface.
    pub fn new(fmu: &Fmu, instance_name: &str) -> Result<Self, FmiError> {
        let instance = Instance::new(fmu, Kind::ModelExchange, instance_name)?;
        let file = fmu.path.display().to_string();
        let lib = &instance.library;
        let functions = Functions {
            enter_event_mode: symbol(lib, &file, "fmi2EnterEventMode")?,
            new_discrete_states: symbol(lib, &file, "fmi2NewDiscreteStates")?,
            enter_continuous_time_mode: symbol(lib, &file, "fmi2EnterContinuousTimeMode")?,
            completed_integrator_step: symbol(lib, &file, "fmi2CompletedIntegratorStep")?,
            set_time: symbol(lib, &file, "fmi2SetTime")?,
            set_continuous_states: symbol(lib, &file, "fmi2SetContinuousStates")?,
            get_derivatives: symbol(lib, &file, "fmi2GetDerivatives")?,
            get_event_indicators: symbol(lib, &file, "fmi2GetEventIndicators")?,
            get_continuous_states: symbol(lib, &file, "fmi2GetContinuousStates")?,
            get_nominals: symbol(lib, &file, "fmi2GetNominalsOfContinuousStates")?,
        };
        let inputs: HashMap<InputKey, f64> = fmu
            .description
            .variables
            .iter()
            .filter(|v| v.causality == "input")
            .map(|v| {
                // Enumerations are set as integers.
                let kind = match v.kind {
                    VariableType::Enumeration => VariableType::Integer,
                    k => k,
                };
                ((kind, v.value_reference), start_value(v.start.as_deref()))
            })
            .collect();
        Ok(Self {
            instance,
            functions,
            is_input: inputs.keys().copied().collect(),
            inputs,
            ramp: Ramp::default(),
            initialized: false,
            input_event: false,
            states: fmu.description.number_of_states,
            indicators: fmu.description.number_of_event_indicators,
            rtol: 1e-6,
            sparsity: fmu
                .description
                .state_dependencies
                .as_ref()
                .map(|rows| Arc::new(Sparsity::from_rows(rows))),
            integrator: None,
            next_time_event: None,
            time: 0.0,
            events: EventCounts::default(),
        })
    }

    /// The integrator's work so far.
    pub fn statistics(&self) -> Statistics {
        self.integrator
            .as_ref()
            .map(|i| i.statistics)
            .unwrap_or_default()
    }

    fn system(&mut self) -> (System<'_>, &mut Option<TrBdf2>) {
        (
            System {
                instance: &mut self.instance,
                functions: &self.functions,
                ramp: &self.ramp,
            },
            &mut self.integrator,
        )
    }

    fn states(&mut self) -> Result<Vec<f64>, FmiError> {
        let mut x = vec![0.0; self.states];
        let get = self.functions.get_continuous_states;
        self.system()
            .0
            .get("fmi2GetContinuousStates", get, &mut x)?;
        Ok(x)
    }

    /// The tolerances from the states' nominal values.
    fn settings(&mut self) -> Result<Settings, FmiError> {
        let mut nominals = vec![1.0; self.states];
        let get = self.functions.get_nominals;
        self.system()
            .0
            .get("fmi2GetNominalsOfContinuousStates", get, &mut nominals)?;
        Ok(Settings {
            sparsity: self.sparsity.clone(),
            ..Settings::new(self.rtol, &nominals)
        })
    }

    /// Event mode until the FMU has no new discrete states, then back to
    /// continuous time with the integrator restarted from the FMU's states.
    fn event_iteration(&mut self, enter: bool) -> Result<(), FmiError> {
        let c = self.instance.component;
        if enter {
            self.enter_event_mode()?;
        }
        let mut info = EventInfo {
            new_discrete_states_needed: 1,
            ..EventInfo::default()
        };
        let mut rounds = 0;
        while info.new_discrete_states_needed != 0 {
            // SAFETY: `c` is the live component (the instance is ours and not
            // dropped); `info` is a valid fmi2EventInfo the FMU fills.
            let s = unsafe { (self.functions.new_discrete_states)(c, &mut info) };
            self.instance.check("fmi2NewDiscreteStates", s)?;
            if info.terminate_simulation != 0 {
                return Err(FmiError::Usage(format!(
                    "the FMU ended the simulation at t = {} s (terminateSimulation){}",
                    self.time,
                    log_suffix(&self.instance.take_log())
                )));
            }
            rounds += 1;
            if rounds > 1000 {
                return Err(FmiError::Usage(format!(
                    "the FMU's event iteration at t = {} s did not settle in 1000 rounds",
                    self.time
                )));
            }
        }
        // SAFETY: as for fmi2NewDiscreteStates above.
        let s = unsafe { (self.functions.enter_continuous_time_mode)(c) };
        self.instance.check("fmi2EnterContinuousTimeMode", s)?;
        self.next_time_event = (info.next_event_time_defined != 0).then_some(info.next_event_time);
        let x = self.states()?;
        let (t, indicators) = (self.time, self.indicators);
        if self.integrator.is_none() {
            let settings = self.settings()?;
            let (mut system, integrator) = self.system();
            let started = TrBdf2::new(&mut system, settings, t, &x, indicators)
                .map_err(|e| integration_error(e, t))?;
            *integrator = Some(started);
            return Ok(());
        }
        // The nominal values (the absolute tolerances) change only when the FMU says so.
        let settings = if info.nominals_of_continuous_states_changed != 0 {
            Some(self.settings()?)
        } else {
            None
        };
        let (mut system, integrator) = self.system();
        let i = integrator.as_mut().expect("an integrator: checked above");
        if let Some(s) = settings {
            i.set_tolerances(s);
        }
        i.restart(&mut system, t, &x)
            .map_err(|e| integration_error(e, t))
    }

    /// After an accepted step: the FMU's state at its end, and whether it wants a step event.
    fn completed_step(&mut self, t: f64, x: &[f64]) -> Result<bool, FmiError> {
        let (mut system, _) = self.system();
        system.set(t, x)?;
        let (mut enter, mut terminate) = (0, 0);
        // SAFETY: the component is live; the two flags are valid ints the FMU writes.
        let s = unsafe {
            (self.functions.completed_integrator_step)(
                self.instance.component,
                1,
                &mut enter,
                &mut terminate,
            )
        };
        self.instance.check("fmi2CompletedIntegratorStep", s)?;
        if terminate != 0 {
            return Err(FmiError::Usage(format!(
                "the FMU ended the simulation at t = {t} s (terminateSimulation)"
            )));
        }
        Ok(enter != 0)
    }

    fn enter_event_mode(&mut self) -> Result<(), FmiError> {
        // SAFETY: the component is live (the instance is ours and not dropped).
        let s = unsafe { (self.functions.enter_event_mode)(self.instance.component) };
        self.instance.check("fmi2EnterEventMode", s)
    }

    /// Notes the inputs among `refs`; after initialization, one whose value
    /// changes puts the FMU in event mode before it is set.
    fn note_inputs(
        &mut self,
        kind: VariableType,
        refs: &[u32],
        values: impl Iterator<Item = f64>,
    ) -> Result<(), FmiError> {
        let mut changed = false;
        for (r, v) in refs.iter().zip(values) {
            let key = (kind, *r);
            if !self.is_input.contains(&key) {
                continue;
            }
            if kind == VariableType::Real {
                self.ramp.remove(*r);
            }
            let before = self.inputs.insert(key, v);
            changed |= before.is_none_or(|b| differs(b, v));
        }
        if changed && self.initialized && !self.input_event {
            self.instance.alive()?;
            self.enter_event_mode()?;
            self.input_event = true;
        }
        Ok(())
    }

    /// The event iteration of an input change, if one is pending.
    fn settle(&mut self) -> Result<(), FmiError> {
        if std::mem::take(&mut self.input_event) {
            self.events.input += 1;
            self.event_iteration(false)?;
        }
        Ok(())
    }

    /// The ramps end with the step: their inputs hold the values reached.
    fn end_ramp(&mut self, t: f64) -> Result<(), FmiError> {
        if self.ramp.refs.is_empty() {
            return Ok(());
        }
        let ramp = std::mem::take(&mut self.ramp);
        let values = ramp.at(t);
        for (r, v) in ramp.refs.iter().zip(&values) {
            self.inputs.insert((VariableType::Real, *r), *v);
        }
        self.instance.set_real(&ramp.refs, &values)
    }
}

/// An input's start value as a number (booleans as 0 or 1); NaN where it
/// has none, so that the first value set differs.
fn start_value(start: Option<&str>) -> f64 {
    match start.map(str::trim) {
        Some("true") => 1.0,
        Some("false") => 0.0,
        Some(v) => v.parse().unwrap_or(f64::NAN),
        None => f64::NAN,
    }
}

/// Whether an input's new value is a change: more than rounding apart.
fn differs(before: f64, after: f64) -> bool {
    let gap = (before - after).abs();
    gap.is_nan() || gap > 1e-12 * before.abs().max(after.abs()).max(1.0)
}

impl Simulator for ModelExchange {
    fn time(&self) -> f64 {
        self.time
    }

    fn enter_initialization(
        &mut self,
        start: f64,
        stop: Option<f64>,
        tolerance: Option<f64>,
    ) -> Result<(), FmiError> {
        self.instance.enter_initialization(start, stop, tolerance)?;
        self.rtol = tolerance.unwrap_or(1e-6);
        self.time = start;
        Ok(())
    }

    /// Leaves initialization into event mode, as the standard has it, and
    /// settles the first event iteration.
    fn exit_initialization(&mut self) -> Result<(), FmiError> {
        self.instance.exit_initialization()?;
        self.event_iteration(false)?;
        self.initialized = true;
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), FmiError> {
        self.instance.alive()?;
        if self.integrator.is_none() {
            return Err(FmiError::Usage("do_step before exit_initialization".into()));
        }
        if (t - self.time).abs() > 1e-9 * t.abs().max(1.0) {
            return Err(FmiError::Usage(format!(
                "a step from t = {t} s, but the FMU is at t = {} s",
                self.time
            )));
        }
        self.settle()?;
        let t_end = t + h;
        self.ramp.t0 = self.time;
        let (mut system, integrator) = self.system();
        let integrator = integrator.as_mut().expect("an integrator: checked above");
        // Inputs set without an event (equal values, or ramps) may still
        // have moved the derivatives.
        integrator
            .resume(&mut system)
            .map_err(|e| integration_error(e, t))?;
        loop {
            // A time event in this step, the end included (the standard has
            // nextEventTime in the future; one that is not is ignored).
            let due = self
                .next_time_event
                .filter(|te| *te <= t_end && *te > self.time);
            let target = due.unwrap_or(t_end);
            let (mut system, integrator) = self.system();
            let integrator = integrator
                .as_mut()
                .expect("an integrator after initialization");
            let stop = integrator
                .step(&mut system, target)
                .map_err(|e| integration_error(e, integrator.t))?;
            let (t, x) = (integrator.t, integrator.x.as_slice().to_vec());
            self.time = t;
            let step_event = self.completed_step(t, &x)?;
            let time_event = stop == Stop::Reached && due.is_some();
            let state_event = matches!(stop, Stop::StateEvent { .. });
            self.events.time += time_event as usize;
            self.events.state += state_event as usize;
            self.events.step += step_event as usize;
            if time_event || state_event || step_event {
                self.event_iteration(true)?;
            }
            if stop == Stop::Reached && target == t_end {
                self.time = t_end;
                return self.end_ramp(t_end);
            }
        }
    }

    fn set_real_input_derivatives(&mut self, refs: &[u32], rates: &[f64]) -> Result<(), FmiError> {
        if refs.len() != rates.len() {
            return Err(FmiError::Usage(format!(
                "{} value references for {} rates",
                refs.len(),
                rates.len()
            )));
        }
        for (r, rate) in refs.iter().zip(rates) {
            let key = (VariableType::Real, *r);
            let Some(&value) = self.inputs.get(&key) else {
                return Err(FmiError::Usage(format!(
                    "value reference {r} is not a Real input: it cannot be given a rate"
                )));
            };
            self.ramp.remove(*r);
            if *rate != 0.0 {
                self.ramp.refs.push(*r);
                self.ramp.start.push(value);
                self.ramp.rates.push(*rate);
            }
        }
        self.ramp.t0 = self.time;
        Ok(())
    }

    fn get_real(&mut self, refs: &[u32], values: &mut [f64]) -> Result<(), FmiError> {
        self.settle()?;
        self.instance.get_real(refs, values)
    }
    fn set_real(&mut self, refs: &[u32], values: &[f64]) -> Result<(), FmiError> {
        self.note_inputs(VariableType::Real, refs, values.iter().copied())?;
        self.instance.set_real(refs, values)
    }
    fn get_integer(&mut self, refs: &[u32], values: &mut [i32]) -> Result<(), FmiError> {
        self.settle()?;
        self.instance.get_integer(refs, values)
    }
    fn set_integer(&mut self, refs: &[u32], values: &[i32]) -> Result<(), FmiError> {
        let kind = VariableType::Integer;
        self.note_inputs(kind, refs, values.iter().map(|v| f64::from(*v)))?;
        self.instance.set_integer(refs, values)
    }
    fn get_boolean(&mut self, refs: &[u32], values: &mut [i32]) -> Result<(), FmiError> {
        self.settle()?;
        self.instance.get_boolean(refs, values)
    }
    fn set_boolean(&mut self, refs: &[u32], values: &[i32]) -> Result<(), FmiError> {
        let kind = VariableType::Boolean;
        self.note_inputs(kind, refs, values.iter().map(|v| f64::from(*v)))?;
        self.instance.set_boolean(refs, values)
    }
    fn take_log(&mut self) -> Vec<String> {
        self.instance.take_log()
    }
}

fn integration_error(e: IntegratorError<FmiError>, t: f64) -> FmiError {
    match e {
        IntegratorError::System(e) => e,
        IntegratorError::StepTooSmall { h, .. } => FmiError::Usage(format!(
            "the integration stalled at t = {t} s (step {h:e} s): the model is not smooth there or diverges"
        )),
    }
}

fn log_suffix(lines: &[String]) -> String {
    if lines.is_empty() {
        String::new()
    } else {
        format!(" (the FMU's log: {})", lines.join("; "))
    }
}
