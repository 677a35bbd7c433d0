//! The C side of FMI 2.0 (fmi2FunctionTypes.h), as far as the importer uses it.

use std::ffi::{c_char, c_double, c_int, c_uint, c_void};

pub type Component = *mut c_void;
pub type Status = c_int;
pub const OK: Status = 0;
pub const WARNING: Status = 1;
pub const FATAL: Status = 4;

pub fn status_name(s: Status) -> &'static str {
    [
        "fmi2OK",
        "fmi2Warning",
        "fmi2Discard",
        "fmi2Error",
        "fmi2Fatal",
        "fmi2Pending",
    ]
    .get(s as usize)
    .copied()
    .unwrap_or("an unknown status")
}

pub const MODEL_EXCHANGE: c_int = 0;
pub const CO_SIMULATION: c_int = 1;

pub type Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, Status, *const c_char, *const c_char, ...);

#[repr(C)]
pub struct CallbackFunctions {
    pub logger: Logger,
    pub allocate_memory: unsafe extern "C" fn(usize, usize) -> *mut c_void,
    pub free_memory: unsafe extern "C" fn(*mut c_void),
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    pub component_environment: *mut c_void,
}

unsafe extern "C" {
    /// The variadic logger of `logger.c`.
    pub fn fsid_fmi_logger(
        env: *mut c_void,
        instance: *const c_char,
        status: Status,
        category: *const c_char,
        message: *const c_char,
        ...
    );
    pub fn calloc(n: usize, size: usize) -> *mut c_void;
    pub fn free(p: *mut c_void);
}

pub type Instantiate = unsafe extern "C" fn(
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const CallbackFunctions,
    c_int,
    c_int,
) -> Component;
pub type FreeInstance = unsafe extern "C" fn(Component);
pub type SetupExperiment =
    unsafe extern "C" fn(Component, c_int, c_double, c_double, c_int, c_double) -> Status;
pub type ComponentCall = unsafe extern "C" fn(Component) -> Status;
pub type DoStep = unsafe extern "C" fn(Component, c_double, c_double, c_int) -> Status;
pub type RealCall = unsafe extern "C" fn(Component, *const c_uint, usize, *mut c_double) -> Status;
pub type SetRealCall =
    unsafe extern "C" fn(Component, *const c_uint, usize, *const c_double) -> Status;
pub type IntCall = unsafe extern "C" fn(Component, *const c_uint, usize, *mut c_int) -> Status;
pub type SetIntCall = unsafe extern "C" fn(Component, *const c_uint, usize, *const c_int) -> Status;

/// fmi2EventInfo.
#[repr(C)]
#[derive(Debug, Default, Clone, Copy)]
pub struct EventInfo {
    pub new_discrete_states_needed: c_int,
    pub terminate_simulation: c_int,
    pub nominals_of_continuous_states_changed: c_int,
    pub values_of_continuous_states_changed: c_int,
    pub next_event_time_defined: c_int,
    pub next_event_time: c_double,
}

pub type NewDiscreteStates = unsafe extern "C" fn(Component, *mut EventInfo) -> Status;
pub type CompletedIntegratorStep =
    unsafe extern "C" fn(Component, c_int, *mut c_int, *mut c_int) -> Status;
pub type SetTime = unsafe extern "C" fn(Component, c_double) -> Status;
pub type SetVector = unsafe extern "C" fn(Component, *const c_double, usize) -> Status;
pub type GetVector = unsafe extern "C" fn(Component, *mut c_double, usize) -> Status;
