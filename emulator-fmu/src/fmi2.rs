//! The FMI 2.0 co-simulation functions over the emulator. Every entry point
//! catches panics (unwinding into C is undefined) and reports problems
//! through the importer's logger and the return status.
//!
//! # Safety
//!
//! The importer's side of the contract, for every `unsafe` function here
//! (FMI 2.0, section 2.1): a component is one that `fmi2Instantiate`
//! returned and `fmi2FreeInstance` has not freed, used from one thread at a
//! time; a value-reference array and its values array hold `n` elements
//! each; strings are NUL-terminated or null. A null component is answered
//! with fmi2Error.

#![allow(non_snake_case)]

use std::ffi::{c_char, c_double, c_int, c_uint, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use emulator::{Building, Emulator};
use weather::Weather;

use crate::{GUID, OUTPUT_BASE, T_START, WEATHER_STEM};

type Status = c_int;
const OK: Status = 0;
const ERROR: Status = 3;
const FATAL: Status = 4;

type Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, Status, *const c_char, *const c_char, ...);

/// FMI 2.0's `fmi2CallbackFunctions`, as the importer passes them to `fmi2Instantiate`.
#[repr(C)]
pub struct CallbackFunctions {
    logger: Option<Logger>,
    allocate_memory: *const c_void,
    free_memory: *const c_void,
    step_finished: *const c_void,
    environment: *mut c_void,
}

struct Instance {
    name: CString,
    logger: Option<Logger>,
    environment: *mut c_void,
    building: Building,
    weather: Weather,
    start: f64,
    t_start: f64,
    heat: Vec<f64>,
    emulator: Option<Emulator>,
}

impl Instance {
    fn log(&self, status: Status, message: &str) {
        if let Some(logger) = self.logger {
            let text = CString::new(message.replace('\0', " ")).unwrap_or_default();
            // The message goes in as "%s" so that a '%' in it is not a format.
            // SAFETY: the importer's logger, called with its own environment,
            // NUL-terminated strings that live through the call, and one
            // string argument for the one "%s".
            unsafe {
                logger(
                    self.environment,
                    self.name.as_ptr(),
                    status,
                    c"fsid".as_ptr(),
                    c"%s".as_ptr(),
                    text.as_ptr(),
                )
            };
        }
    }

    fn fail(&self, message: &str) -> Status {
        self.log(ERROR, message);
        ERROR
    }
}

fn guard(f: impl FnOnce() -> Status) -> Status {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(FATAL)
}

/// The instance behind a component.
///
/// # Safety
///
/// `c` is null or a live component (see the module's safety contract), not
/// borrowed elsewhere while the reference lives.
unsafe fn instance<'a>(c: *mut c_void) -> Option<&'a mut Instance> {
    // SAFETY: the caller's contract: null, or a Box<Instance> we leaked in
    // fmi2Instantiate and have not freed, used by one thread at a time.
    unsafe { (c as *mut Instance).as_mut() }
}

fn text(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: not null (checked); the importer passes NUL-terminated strings.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// `file:///path` or `file:/path` to a path (percent escapes of spaces decoded).
fn resource_folder(uri: &str) -> PathBuf {
    let p = uri
        .strip_prefix("file://")
        .or_else(|| uri.strip_prefix("file:"))
        .unwrap_or(uri);
    PathBuf::from(p.replace("%20", " "))
}

fn load(folder: &Path) -> Result<(Building, Weather), String> {
    let building = Building::read(&folder.join("house.toml")).map_err(|e| e.to_string())?;
    let weather_file = std::fs::read_dir(folder)
        .map_err(|e| format!("{}: cannot list the resources ({e})", folder.display()))?
        .flatten()
        .map(|e| e.path())
        .find(|p| p.file_stem().is_some_and(|s| s == WEATHER_STEM))
        .ok_or_else(|| format!("{}: no weather file in the resources", folder.display()))?;
    let weather = Weather::read(&weather_file).map_err(|e| e.to_string())?;
    Ok((building, weather))
}

/// FMI 2.0: the platform the FMU's types are for (`default`).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// FMI 2.0: the standard's version the FMU implements (`2.0`).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// # Safety
///
/// The module's contract: a live component (or null), arrays of `n`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    _c: *mut c_void,
    _on: c_int,
    _n: usize,
    _categories: *const *const c_char,
) -> Status {
    OK
}

/// # Safety
///
/// The module's contract: a live component (or null), arrays of `n`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    name: *const c_char,
    kind: c_int,
    guid: *const c_char,
    resources: *const c_char,
    functions: *const CallbackFunctions,
    _visible: c_int,
    _logging_on: c_int,
) -> *mut c_void {
    let made = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: null or the importer's callback struct, alive during the call.
        let callbacks = unsafe { functions.as_ref() };
        let logger = callbacks.and_then(|f| f.logger);
        let environment = callbacks.map_or(std::ptr::null_mut(), |f| f.environment);
        let name = CString::new(text(name)).unwrap_or_default();
        let say = |m: &str| {
            if let Some(l) = logger {
                let t = CString::new(m).unwrap_or_default();
                // SAFETY: as in `Instance::log`: the importer's logger, its
                // environment, NUL-terminated strings, one "%s" argument.
                unsafe {
                    l(
                        environment,
                        name.as_ptr(),
                        ERROR,
                        c"fsid".as_ptr(),
                        c"%s".as_ptr(),
                        t.as_ptr(),
                    )
                };
            }
        };
        if kind != 1 {
            say("fsid's emulator FMU is for co-simulation only");
            return std::ptr::null_mut();
        }
        if text(guid) != GUID {
            say(&format!("GUID {} is not this FMU's {GUID}", text(guid)));
            return std::ptr::null_mut();
        }
        let (building, weather) = match load(&resource_folder(&text(resources))) {
            Ok(x) => x,
            Err(e) => {
                say(&e);
                return std::ptr::null_mut();
            }
        };
        let heat = vec![0.0; building.zones.len()];
        let i = Instance {
            name,
            logger,
            environment,
            building,
            weather,
            start: 0.0,
            t_start: 293.15,
            heat,
            emulator: None,
        };
        Box::into_raw(Box::new(i)) as *mut c_void
    }));
    made.unwrap_or(std::ptr::null_mut())
}

/// # Safety
///
/// The module's contract: a live component (or null), arrays of `n`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: *mut c_void) {
    if !c.is_null() {
        // SAFETY: a live component is the Box<Instance> leaked in
        // fmi2Instantiate; freed once here, never used after (the contract).
        let _ = catch_unwind(|| drop(unsafe { Box::from_raw(c as *mut Instance) }));
    }
}

/// # Safety
///
/// The module's contract: a live component (or null), arrays of `n`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: *mut c_void,
    _tol_defined: c_int,
    _tol: c_double,
    start: c_double,
    _stop_defined: c_int,
    _stop: c_double,
) -> Status {
    // SAFETY: `c` is null or live (the module's contract).
    guard(|| match unsafe { instance(c) } {
        Some(i) => {
            i.start = start;
            OK
        }
        None => ERROR,
    })
}

/// # Safety
///
/// The module's contract: a live component (or null), arrays of `n`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: *mut c_void) -> Status {
    guard(|| {
        // SAFETY: `c` is null or live (the module's contract).
        if unsafe { instance(c) }.is_some() {
            OK
        } else {
            ERROR
        }
    })
}

/// # Safety
///
/// The module's contract: a live component (or null), arrays of `n`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: *mut c_void) -> Status {
    // SAFETY: `c` is null or live (the module's contract).
    guard(|| match unsafe { instance(c) } {
        Some(i) => {
            i.emulator = Some(Emulator::new(
                i.building.clone(),
                i.weather.clone(),
                i.start,
                i.t_start - 273.15,
            ));
            OK
        }
        None => ERROR,
    })
}

/// # Safety
///
/// The module's contract: a live component (or null), arrays of `n`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: *mut c_void) -> Status {
    guard(|| {
        // SAFETY: `c` is null or live (the module's contract).
        if unsafe { instance(c) }.is_some() {
            OK
        } else {
            ERROR
        }
    })
}

/// # Safety
///
/// The module's contract: a live component (or null), arrays of `n`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: *mut c_void) -> Status {
    // SAFETY: `c` is null or live (the module's contract).
    guard(|| match unsafe { instance(c) } {
        Some(i) => {
            i.emulator = None;
            i.heat.iter_mut().for_each(|h| *h = 0.0);
            OK
        }
        None => ERROR,
    })
}

/// # Safety
///
/// The module's contract: a live component (or null), arrays of `n`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    values: *mut c_double,
) -> Status {
    guard(|| {
        // SAFETY: `c` is null or live (the module's contract).
        let Some(i) = (unsafe { instance(c) }) else {
            return ERROR;
        };
        // SAFETY: the contract: `vr` and `values` hold `n` elements each.
        let (refs, out) = unsafe {
            (
                std::slice::from_raw_parts(vr, n),
                std::slice::from_raw_parts_mut(values, n),
            )
        };
        let zones = i.building.zones.len();
        let temps: Vec<f64> = match &i.emulator {
            Some(e) => e.zone_temperatures().iter().map(|t| t + 273.15).collect(),
            None => vec![i.t_start; zones],
        };
        for (r, v) in refs.iter().zip(out.iter_mut()) {
            let r = *r as usize;
            *v = if r < zones {
                i.heat[r]
            } else if (OUTPUT_BASE as usize..OUTPUT_BASE as usize + zones).contains(&r) {
                temps[r - OUTPUT_BASE as usize]
            } else if r == T_START as usize {
                i.t_start
            } else {
                return i.fail(&format!("no Real variable has value reference {r}"));
            };
        }
        OK
    })
}

/// # Safety
///
/// The module's contract: a live component (or null), arrays of `n`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    values: *const c_double,
) -> Status {
    guard(|| {
        // SAFETY: `c` is null or live (the module's contract).
        let Some(i) = (unsafe { instance(c) }) else {
            return ERROR;
        };
        // SAFETY: the contract: `vr` and `values` hold `n` elements each.
        let (refs, vals) = unsafe {
            (
                std::slice::from_raw_parts(vr, n),
                std::slice::from_raw_parts(values, n),
            )
        };
        for (r, v) in refs.iter().zip(vals) {
            let r = *r as usize;
            if r < i.heat.len() {
                i.heat[r] = *v;
            } else if r == T_START as usize && i.emulator.is_none() {
                i.t_start = *v;
            } else {
                return i.fail(&format!("value reference {r} cannot be set now"));
            }
        }
        OK
    })
}

/// # Safety
///
/// The module's contract: a live component (or null), arrays of `n`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: *mut c_void,
    t: c_double,
    h: c_double,
    _no_prior: c_int,
) -> Status {
    guard(|| {
        // SAFETY: `c` is null or live (the module's contract).
        let Some(i) = (unsafe { instance(c) }) else {
            return ERROR;
        };
        let heat = i.heat.clone();
        let Some(e) = i.emulator.as_mut() else {
            return i.fail("fmi2DoStep before initialization");
        };
        if (e.time - t).abs() > 1e-6 * t.abs().max(1.0) || h.is_nan() || h <= 0.0 {
            let now = e.time;
            return i.fail(&format!(
                "fmi2DoStep from t = {t} by {h}: the FMU is at t = {now}"
            ));
        }
        // The importer's communication point, not the emulator's sum of
        // steps: time stays t0 + n h however many steps are taken.
        e.time = t;
        match e.advance(h, &heat) {
            Ok(()) => {
                e.time = t + h;
                OK
            }
            Err(err) => i.fail(&err.to_string()),
        }
    })
}

/// The rest of the interface: fsid's emulator has no such variables or capabilities.
macro_rules! unsupported {
    ($($name:ident($($arg:ident: $ty:ty),*);)*) => {$(
        /// # Safety
        ///
        /// The module's contract: a live component (or null), arrays of `n`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: *mut c_void, $($arg: $ty),*) -> Status {
            $(let _ = $arg;)*
            // SAFETY: `c` is null or live (the module's contract).
            guard(|| match unsafe { instance(c) } {
                Some(i) => i.fail(concat!(stringify!($name), " is not supported by fsid's emulator FMU")),
                None => ERROR,
            })
        }
    )*};
}

macro_rules! empty_access {
    ($($name:ident($ty:ty);)*) => {$(
        /// No variables of this type: only an empty request succeeds.
        /// # Safety
        ///
        /// The module's contract: a live component (or null), arrays of `n`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: *mut c_void, _vr: *const c_uint, n: usize, _values: $ty) -> Status {
            // SAFETY: `c` is null or live (the module's contract).
            guard(|| match unsafe { instance(c) } {
                Some(_) if n == 0 => OK,
                Some(i) => i.fail(concat!(stringify!($name), ": the FMU has no such variables")),
                None => ERROR,
            })
        }
    )*};
}

empty_access! {
    fmi2GetInteger(*mut c_int);
    fmi2SetInteger(*const c_int);
    fmi2GetBoolean(*mut c_int);
    fmi2SetBoolean(*const c_int);
    fmi2GetString(*mut *const c_char);
    fmi2SetString(*const *const c_char);
}

unsupported! {
    fmi2GetFMUstate(state: *mut *mut c_void);
    fmi2SetFMUstate(state: *mut c_void);
    fmi2FreeFMUstate(state: *mut *mut c_void);
    fmi2SerializedFMUstateSize(state: *mut c_void, size: *mut usize);
    fmi2SerializeFMUstate(state: *mut c_void, bytes: *mut c_char, size: usize);
    fmi2DeSerializeFMUstate(bytes: *const c_char, size: usize, state: *mut *mut c_void);
    fmi2GetDirectionalDerivative(u: *const c_uint, nu: usize, z: *const c_uint, nz: usize, du: *const c_double, dz: *mut c_double);
    fmi2SetRealInputDerivatives(vr: *const c_uint, n: usize, order: *const c_int, values: *const c_double);
    fmi2GetRealOutputDerivatives(vr: *const c_uint, n: usize, order: *const c_int, values: *mut c_double);
    fmi2CancelStep();
    fmi2GetStatus(kind: c_int, value: *mut c_int);
    fmi2GetRealStatus(kind: c_int, value: *mut c_double);
    fmi2GetIntegerStatus(kind: c_int, value: *mut c_int);
    fmi2GetBooleanStatus(kind: c_int, value: *mut c_int);
    fmi2GetStringStatus(kind: c_int, value: *mut *const c_char);
}
