//! The FMI 2.0 co-simulation functions over the emulator. Every entry point
//! catches panics (unwinding into C is undefined) and reports problems
//! through the importer's logger and the return status.

#![allow(non_snake_case, clippy::missing_safety_doc)]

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

unsafe fn instance<'a>(c: *mut c_void) -> Option<&'a mut Instance> {
    unsafe { (c as *mut Instance).as_mut() }
}

fn text(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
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

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    _c: *mut c_void,
    _on: c_int,
    _n: usize,
    _categories: *const *const c_char,
) -> Status {
    OK
}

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
        let callbacks = unsafe { functions.as_ref() };
        let logger = callbacks.and_then(|f| f.logger);
        let environment = callbacks.map_or(std::ptr::null_mut(), |f| f.environment);
        let name = CString::new(text(name)).unwrap_or_default();
        let say = |m: &str| {
            if let Some(l) = logger {
                let t = CString::new(m).unwrap_or_default();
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

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: *mut c_void) {
    if !c.is_null() {
        let _ = catch_unwind(|| drop(unsafe { Box::from_raw(c as *mut Instance) }));
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: *mut c_void,
    _tol_defined: c_int,
    _tol: c_double,
    start: c_double,
    _stop_defined: c_int,
    _stop: c_double,
) -> Status {
    guard(|| match unsafe { instance(c) } {
        Some(i) => {
            i.start = start;
            OK
        }
        None => ERROR,
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: *mut c_void) -> Status {
    guard(|| {
        if unsafe { instance(c) }.is_some() {
            OK
        } else {
            ERROR
        }
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: *mut c_void) -> Status {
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

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: *mut c_void) -> Status {
    guard(|| {
        if unsafe { instance(c) }.is_some() {
            OK
        } else {
            ERROR
        }
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: *mut c_void) -> Status {
    guard(|| match unsafe { instance(c) } {
        Some(i) => {
            i.emulator = None;
            i.heat.iter_mut().for_each(|h| *h = 0.0);
            OK
        }
        None => ERROR,
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    values: *mut c_double,
) -> Status {
    guard(|| {
        let Some(i) = (unsafe { instance(c) }) else {
            return ERROR;
        };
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

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    values: *const c_double,
) -> Status {
    guard(|| {
        let Some(i) = (unsafe { instance(c) }) else {
            return ERROR;
        };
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

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: *mut c_void,
    t: c_double,
    h: c_double,
    _no_prior: c_int,
) -> Status {
    guard(|| {
        let Some(i) = (unsafe { instance(c) }) else {
            return ERROR;
        };
        let heat = i.heat.clone();
        let Some(e) = i.emulator.as_mut() else {
            return i.fail("fmi2DoStep before initialization");
        };
        if (e.time - t).abs() > 1e-6 * t.abs().max(1.0) || !(h > 0.0) {
            let now = e.time;
            return i.fail(&format!(
                "fmi2DoStep from t = {t} by {h}: the FMU is at t = {now}"
            ));
        }
        match e.advance(h, &heat) {
            Ok(()) => OK,
            Err(err) => i.fail(&err.to_string()),
        }
    })
}

/// The rest of the interface: fsid's emulator has no such variables or capabilities.
macro_rules! unsupported {
    ($($name:ident($($arg:ident: $ty:ty),*);)*) => {$(
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: *mut c_void, $($arg: $ty),*) -> Status {
            $(let _ = $arg;)*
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
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: *mut c_void, _vr: *const c_uint, n: usize, _values: $ty) -> Status {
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
