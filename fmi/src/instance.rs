//! One instance of either interface: load the binary, instantiate, set up,
//! initialize, get and set values, terminate and free. Every call's status
//! is checked; the FMU's log lines travel with an error. The interfaces'
//! own calls live in `cosim.rs` and `model_exchange.rs`.

use std::collections::HashSet;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::sync::Mutex;

use libloading::Library;

use crate::ffi::{self, CallbackFunctions, Component, Status};
use crate::{FmiError, Fmu};

/// The log of one instance, where the C shim's callback writes.
type Log = Mutex<Vec<String>>;

/// Called by `logger.c` with the formatted message.
#[unsafe(no_mangle)]
extern "C" fn fsid_fmi_log(
    env: *mut c_void,
    instance: *const c_char,
    status: Status,
    category: *const c_char,
    message: *const c_char,
) {
    if env.is_null() {
        return;
    }
    let text = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            // SAFETY: the FMU passes NUL-terminated strings (or null,
            // handled above), and logger.c formatted the message into one.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    // SAFETY: `env` is the componentEnvironment we gave fmi2Instantiate:
    // the address of the instance's boxed Log, which lives (and does not
    // move) until after fmi2FreeInstance, the FMU's last chance to log.
    let log = unsafe { &*(env as *const Log) };
    let line = format!(
        "[{} {} {}] {}",
        text(instance),
        ffi::status_name(status),
        text(category),
        text(message)
    );
    if let Ok(mut l) = log.lock() {
        l.push(line);
    }
}

/// FMUs marked `canBeInstantiatedOnlyOncePerProcess` that have an instance now.
static ONCE_PER_PROCESS: Mutex<Option<HashSet<String>>> = Mutex::new(None);

struct Functions {
    free_instance: ffi::FreeInstance,
    setup_experiment: ffi::SetupExperiment,
    enter_initialization_mode: ffi::ComponentCall,
    exit_initialization_mode: ffi::ComponentCall,
    terminate: ffi::ComponentCall,
    get_real: ffi::RealCall,
    set_real: ffi::SetRealCall,
    get_integer: ffi::IntCall,
    set_integer: ffi::SetIntCall,
    get_boolean: ffi::IntCall,
    set_boolean: ffi::SetIntCall,
}

/// Which interface to instantiate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// The FMU's equations, integrated by fsid.
    ModelExchange,
    /// The FMU integrates itself.
    CoSimulation,
}

pub(crate) struct Instance {
    functions: Functions,
    pub(crate) component: Component,
    pub(crate) library: Library,
    log: Box<Log>,
    _callbacks: Box<CallbackFunctions>,
    /// Set once the FMU said fmi2Fatal: nothing may be called after it, not even free.
    fatal: bool,
    initialized: bool,
    once_key: Option<String>,
}

/// A function of the binary; `T` must be its FMI 2.0 signature (`ffi`).
pub(crate) fn symbol<T: Copy>(lib: &Library, file: &str, name: &str) -> Result<T, FmiError> {
    // SAFETY: every caller names an fmi2 function with its type from
    // fmi2FunctionTypes.h (`ffi`); the pointer is used only while `lib`
    // is loaded (the Instance holds both, the library dropped last).
    unsafe { lib.get::<T>(name.as_bytes()) }
        .map(|s| *s)
        .map_err(|_| FmiError::Symbol {
            file: file.into(),
            symbol: name.into(),
        })
}

impl Instance {
    /// Loads the binary and instantiates the FMU's interface of that kind.
    pub(crate) fn new(fmu: &Fmu, kind: Kind, instance_name: &str) -> Result<Self, FmiError> {
        let (interface, other) = match kind {
            Kind::CoSimulation => (&fmu.description.co_simulation, "model exchange"),
            Kind::ModelExchange => (&fmu.description.model_exchange, "co-simulation"),
        };
        let cs = interface.as_ref().ok_or_else(|| FmiError::File {
            file: fmu.path.display().to_string(),
            message: format!("the FMU has no {} interface ({other} only)", kind.name()),
        })?;
        let so = fmu.binary(&cs.model_identifier)?;
        let file = so.display().to_string();
        let once_key = cs
            .can_be_instantiated_only_once_per_process
            .then(|| cs.model_identifier.clone());
        if let Some(key) = &once_key {
            let mut set = ONCE_PER_PROCESS.lock().unwrap_or_else(|e| e.into_inner());
            if !set.get_or_insert_with(HashSet::new).insert(key.clone()) {
                return Err(FmiError::Usage(format!(
                    "{}: the FMU {key} can be instantiated only once per process, and an instance exists",
                    fmu.path.display()
                )));
            }
        }
        let release = |key: &Option<String>| {
            if let Some(k) = key {
                if let Some(set) = ONCE_PER_PROCESS
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .as_mut()
                {
                    set.remove(k);
                }
            }
        };
        let made = Self::load(fmu, kind, &so, &file, instance_name, once_key.clone());
        if made.is_err() {
            release(&once_key);
        }
        made
    }

    fn load(
        fmu: &Fmu,
        kind: Kind,
        so: &std::path::Path,
        file: &str,
        instance_name: &str,
        once_key: Option<String>,
    ) -> Result<Self, FmiError> {
        // SAFETY: loading runs the binary's initializers; an FMU's binary is
        // code the user chose to run (a crash in it is what worker
        // isolation is for), and nothing else of ours is touched.
        let library = unsafe { Library::new(so) }.map_err(|e| {
            // libloading's Display says only "dlopen failed"; the cause is its source.
            let why = std::error::Error::source(&e).map_or(e.to_string(), |s| s.to_string());
            FmiError::File {
                file: file.into(),
                message: format!("cannot load the binary ({why})"),
            }
        })?;
        let functions = Functions {
            free_instance: symbol(&library, file, "fmi2FreeInstance")?,
            setup_experiment: symbol(&library, file, "fmi2SetupExperiment")?,
            enter_initialization_mode: symbol(&library, file, "fmi2EnterInitializationMode")?,
            exit_initialization_mode: symbol(&library, file, "fmi2ExitInitializationMode")?,
            terminate: symbol(&library, file, "fmi2Terminate")?,
            get_real: symbol(&library, file, "fmi2GetReal")?,
            set_real: symbol(&library, file, "fmi2SetReal")?,
            get_integer: symbol(&library, file, "fmi2GetInteger")?,
            set_integer: symbol(&library, file, "fmi2SetInteger")?,
            get_boolean: symbol(&library, file, "fmi2GetBoolean")?,
            set_boolean: symbol(&library, file, "fmi2SetBoolean")?,
        };
        let instantiate: ffi::Instantiate = symbol(&library, file, "fmi2Instantiate")?;
        let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
        let callbacks = Box::new(CallbackFunctions {
            logger: ffi::fsid_fmi_logger as ffi::Logger,
            allocate_memory: ffi::calloc,
            free_memory: ffi::free,
            step_finished: None,
            component_environment: &*log as *const Log as *mut c_void,
        });
        let c = |s: &str| {
            CString::new(s).map_err(|_| FmiError::Usage(format!("`{s}` holds a NUL byte")))
        };
        let (name, guid, resources) = (
            c(instance_name)?,
            c(&fmu.description.guid)?,
            c(&fmu.resource_uri()?)?,
        );
        // SAFETY: the strings are NUL-terminated CStrings and the callbacks
        // a boxed struct, all living as long as the instance (the callbacks
        // and log in it; the FMU copies the strings).
        let component = unsafe {
            instantiate(
                name.as_ptr(),
                match kind {
                    Kind::ModelExchange => ffi::MODEL_EXCHANGE,
                    Kind::CoSimulation => ffi::CO_SIMULATION,
                },
                guid.as_ptr(),
                resources.as_ptr(),
                &*callbacks,
                0,
                1,
            )
        };
        if component.is_null() {
            let lines = log.lock().map(|l| l.join("; ")).unwrap_or_default();
            return Err(FmiError::Call {
                function: "fmi2Instantiate",
                status: "no instance",
                log: format_log(&lines),
            });
        }
        Ok(Self {
            functions,
            component,
            library,
            log,
            _callbacks: callbacks,
            fatal: false,
            initialized: false,
            once_key,
        })
    }

    pub(crate) fn check(&mut self, function: &'static str, status: Status) -> Result<(), FmiError> {
        if status == ffi::OK || status == ffi::WARNING {
            return Ok(());
        }
        if status == ffi::FATAL {
            self.fatal = true;
        }
        let lines = self
            .log
            .lock()
            .map(|mut l| std::mem::take(&mut *l).join("; "))
            .unwrap_or_default();
        Err(FmiError::Call {
            function,
            status: ffi::status_name(status),
            log: format_log(&lines),
        })
    }

    pub(crate) fn alive(&self) -> Result<(), FmiError> {
        if self.fatal {
            return Err(FmiError::Usage(
                "the FMU reported fmi2Fatal earlier: it cannot be called again".into(),
            ));
        }
        Ok(())
    }

    /// The FMU's log lines since the last call to this.
    pub fn take_log(&self) -> Vec<String> {
        self.log
            .lock()
            .map(|mut l| std::mem::take(&mut *l))
            .unwrap_or_default()
    }

    /// Setup and initialization mode; start values may be set before, inputs between this and [`Self::exit_initialization`].
    pub fn enter_initialization(
        &mut self,
        start: f64,
        stop: Option<f64>,
        tolerance: Option<f64>,
    ) -> Result<(), FmiError> {
        self.alive()?;
        // SAFETY: the component is live (`alive`: not freed, no fmi2Fatal); plain values.
        let s = unsafe {
            (self.functions.setup_experiment)(
                self.component,
                tolerance.is_some() as c_int,
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some() as c_int,
                stop.unwrap_or(0.0),
            )
        };
        self.check("fmi2SetupExperiment", s)?;
        // SAFETY: as for fmi2SetupExperiment.
        let s = unsafe { (self.functions.enter_initialization_mode)(self.component) };
        self.check("fmi2EnterInitializationMode", s)
    }

    pub fn exit_initialization(&mut self) -> Result<(), FmiError> {
        self.alive()?;
        // SAFETY: the component is live (`alive`).
        let s = unsafe { (self.functions.exit_initialization_mode)(self.component) };
        self.check("fmi2ExitInitializationMode", s)?;
        self.initialized = true;
        Ok(())
    }

    pub fn get_real(&mut self, refs: &[u32], values: &mut [f64]) -> Result<(), FmiError> {
        self.alive()?;
        same_length(refs.len(), values.len())?;
        // SAFETY: the component is live (`alive`); both pointers cover
        // `refs.len()` elements, the values' length checked equal.
        let s = unsafe {
            (self.functions.get_real)(
                self.component,
                refs.as_ptr(),
                refs.len(),
                values.as_mut_ptr(),
            )
        };
        self.check("fmi2GetReal", s)
    }

    pub fn set_real(&mut self, refs: &[u32], values: &[f64]) -> Result<(), FmiError> {
        self.alive()?;
        same_length(refs.len(), values.len())?;
        // SAFETY: the component is live (`alive`); both pointers cover
        // `refs.len()` elements, the values' length checked equal.
        let s = unsafe {
            (self.functions.set_real)(self.component, refs.as_ptr(), refs.len(), values.as_ptr())
        };
        self.check("fmi2SetReal", s)
    }

    pub fn get_integer(&mut self, refs: &[u32], values: &mut [i32]) -> Result<(), FmiError> {
        self.alive()?;
        same_length(refs.len(), values.len())?;
        // SAFETY: the component is live (`alive`); both pointers cover
        // `refs.len()` elements, the values' length checked equal.
        let s = unsafe {
            (self.functions.get_integer)(
                self.component,
                refs.as_ptr(),
                refs.len(),
                values.as_mut_ptr(),
            )
        };
        self.check("fmi2GetInteger", s)
    }

    pub fn set_integer(&mut self, refs: &[u32], values: &[i32]) -> Result<(), FmiError> {
        self.alive()?;
        same_length(refs.len(), values.len())?;
        // SAFETY: the component is live (`alive`); both pointers cover
        // `refs.len()` elements, the values' length checked equal.
        let s = unsafe {
            (self.functions.set_integer)(self.component, refs.as_ptr(), refs.len(), values.as_ptr())
        };
        self.check("fmi2SetInteger", s)
    }

    /// Booleans as FMI passes them: 0 or 1.
    pub fn get_boolean(&mut self, refs: &[u32], values: &mut [i32]) -> Result<(), FmiError> {
        self.alive()?;
        same_length(refs.len(), values.len())?;
        // SAFETY: the component is live (`alive`); both pointers cover
        // `refs.len()` elements, the values' length checked equal.
        let s = unsafe {
            (self.functions.get_boolean)(
                self.component,
                refs.as_ptr(),
                refs.len(),
                values.as_mut_ptr(),
            )
        };
        self.check("fmi2GetBoolean", s)
    }

    pub fn set_boolean(&mut self, refs: &[u32], values: &[i32]) -> Result<(), FmiError> {
        self.alive()?;
        same_length(refs.len(), values.len())?;
        // SAFETY: the component is live (`alive`); both pointers cover
        // `refs.len()` elements, the values' length checked equal.
        let s = unsafe {
            (self.functions.set_boolean)(self.component, refs.as_ptr(), refs.len(), values.as_ptr())
        };
        self.check("fmi2SetBoolean", s)
    }
}

fn same_length(a: usize, b: usize) -> Result<(), FmiError> {
    if a == b {
        Ok(())
    } else {
        Err(FmiError::Usage(format!(
            "{a} value references for {b} values"
        )))
    }
}

fn format_log(lines: &str) -> String {
    if lines.is_empty() {
        String::new()
    } else {
        format!(" (the FMU's log: {lines})")
    }
}

impl Kind {
    /// The interface's name, as modelDescription.xml writes it.
    pub fn name(self) -> &'static str {
        match self {
            Kind::ModelExchange => "model exchange",
            Kind::CoSimulation => "co-simulation",
        }
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        if !self.fatal {
            // SAFETY: the component is live (not freed before: this is the
            // only free; no fmi2Fatal: checked), and is not used after.
            unsafe {
                if self.initialized {
                    (self.functions.terminate)(self.component);
                }
                (self.functions.free_instance)(self.component);
            }
        }
        if let Some(k) = &self.once_key {
            if let Some(set) = ONCE_PER_PROCESS
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .as_mut()
            {
                set.remove(k);
            }
        }
    }
}
