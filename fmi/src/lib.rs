//! `fmi`: a thin FMI 2.0 importer. [`Fmu::open`] unzips an FMU into a
//! temporary folder and reads its `modelDescription.xml`; [`CoSimulation`]
//! and [`ModelExchange`] load `binaries/linux64/<modelIdentifier>.so` and
//! drive its `fmi2` functions, freeing the instance on every path (their
//! `Drop`); model exchange is integrated here ([`integrator`]). Both are a
//! [`Simulator`], as is [`worker::Remote`], the same calls made in a worker
//! process. What the standard lets an FMU report (`fmi2Error`, `fmi2Fatal`,
//! a failed instantiation) comes back as an [`FmiError`] with the FMU's own
//! log lines; a crash in the FMU's code (a segmentation fault) ends only
//! the worker when one is used ([`Isolation`]).

#![warn(missing_docs)]
#![deny(clippy::undocumented_unsafe_blocks)]

mod cosim;
pub mod description;
mod ffi;
mod inputs;
mod instance;
pub mod integrator;
pub mod jacobian;
mod model_exchange;
pub mod worker;

pub use cosim::CoSimulation;
pub use description::{ModelDescription, Variable, VariableType};
pub use inputs::{InputTable, Interpolation};
pub use instance::Kind;
pub use model_exchange::{EventCounts, ModelExchange};

use std::path::{Path, PathBuf};

/// What went wrong importing or running an FMU.
#[derive(Debug, thiserror::Error)]
pub enum FmiError {
    /// The archive or a file in it.
    #[error("{file}: {message}")]
    File {
        /// The file's path.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// modelDescription.xml does not parse or lacks what fsid needs.
    #[error("modelDescription.xml: {0}")]
    Description(String),
    /// The binary lacks an FMI function.
    #[error("{file}: the binary has no function {symbol}: not an FMI 2.0 binary")]
    Symbol {
        /// The binary's path.
        file: String,
        /// The function's name.
        symbol: String,
    },
    /// An FMI function returned an error status.
    #[error("{function} returned {status}{log}")]
    Call {
        /// The function called.
        function: &'static str,
        /// The status it returned.
        status: &'static str,
        /// The FMU's log lines, as a suffix of the message (empty without).
        log: String,
    },
    /// A call the importer refuses, and why.
    #[error("{0}")]
    Usage(String),
}

/// A running FMU, whichever interface: the importer's one view of it.
/// Values are set and read by value reference; booleans travel as 0 or 1.
pub trait Simulator {
    /// The FMU's time, s.
    fn time(&self) -> f64;
    /// Setup and initialization mode; start values may be set before, inputs
    /// between this and [`Simulator::exit_initialization`].
    fn enter_initialization(
        &mut self,
        start: f64,
        stop: Option<f64>,
        tolerance: Option<f64>,
    ) -> Result<(), FmiError>;
    /// Leaves initialization mode: the FMU is ready to step.
    fn exit_initialization(&mut self) -> Result<(), FmiError>;
    /// Advances from the communication point `t` by `h` seconds with the
    /// inputs last set. `t` is the caller's `t0 + n h` (see
    /// [`communication_points`]), as `fmi2DoStep` takes it: time is never
    /// built by adding steps, which drifts.
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), FmiError>;
    /// How fast each Real input changes over the next step (per second,
    /// from the value last set): model exchange follows these ramps at every
    /// integrator step, without events; co-simulation holds the values set
    /// at the communication point, as FMPy does (the default here).
    fn set_real_input_derivatives(&mut self, refs: &[u32], rates: &[f64]) -> Result<(), FmiError> {
        let _ = (refs, rates);
        Ok(())
    }
    /// Reads the Reals `refs` into `values`.
    fn get_real(&mut self, refs: &[u32], values: &mut [f64]) -> Result<(), FmiError>;
    /// Sets the Reals `refs` to `values`.
    fn set_real(&mut self, refs: &[u32], values: &[f64]) -> Result<(), FmiError>;
    /// Reads the Integers `refs` into `values`.
    fn get_integer(&mut self, refs: &[u32], values: &mut [i32]) -> Result<(), FmiError>;
    /// Sets the Integers `refs` to `values`.
    fn set_integer(&mut self, refs: &[u32], values: &[i32]) -> Result<(), FmiError>;
    /// Reads the Booleans `refs` into `values` (0 or 1).
    fn get_boolean(&mut self, refs: &[u32], values: &mut [i32]) -> Result<(), FmiError>;
    /// Sets the Booleans `refs` to `values` (0 or 1).
    fn set_boolean(&mut self, refs: &[u32], values: &[i32]) -> Result<(), FmiError>;
    /// The FMU's log lines since the last call to this.
    fn take_log(&mut self) -> Vec<String>;
}

/// The communication points from `start` to `stop` every `step`:
/// `start + n step`, each computed from `n` (never by adding steps, which
/// drifts), and the last exactly `stop` (a shorter last step where the
/// interval is not a multiple of the step).
pub fn communication_points(start: f64, stop: f64, step: f64) -> Vec<f64> {
    // A grid point within a millionth of a step of `stop` is `stop`.
    let steps = ((stop - start) / step - 1e-6).ceil().max(1.0) as usize;
    (0..steps)
        .map(|n| start + n as f64 * step)
        .chain(std::iter::once(stop))
        .collect()
}

/// The value calls of [`Simulator`], for an interface that holds an `instance`.
macro_rules! values_through_instance {
    () => {
        fn get_real(&mut self, refs: &[u32], values: &mut [f64]) -> Result<(), FmiError> {
            self.instance.get_real(refs, values)
        }
        fn set_real(&mut self, refs: &[u32], values: &[f64]) -> Result<(), FmiError> {
            self.instance.set_real(refs, values)
        }
        fn get_integer(&mut self, refs: &[u32], values: &mut [i32]) -> Result<(), FmiError> {
            self.instance.get_integer(refs, values)
        }
        fn set_integer(&mut self, refs: &[u32], values: &[i32]) -> Result<(), FmiError> {
            self.instance.set_integer(refs, values)
        }
        fn get_boolean(&mut self, refs: &[u32], values: &mut [i32]) -> Result<(), FmiError> {
            self.instance.get_boolean(refs, values)
        }
        fn set_boolean(&mut self, refs: &[u32], values: &[i32]) -> Result<(), FmiError> {
            self.instance.set_boolean(refs, values)
        }
        fn take_log(&mut self) -> Vec<String> {
            self.instance.take_log()
        }
    };
}
pub(crate) use values_through_instance;

/// Instantiates the FMU through `kind`, or, without one, through
/// co-simulation where the FMU has it (the FMU's own solver knows its
/// model) and model exchange otherwise.
pub fn instantiate(
    fmu: &Fmu,
    kind: Option<Kind>,
    instance_name: &str,
) -> Result<Box<dyn Simulator>, FmiError> {
    let kind = kind.unwrap_or(if fmu.description.co_simulation.is_some() {
        Kind::CoSimulation
    } else {
        Kind::ModelExchange
    });
    Ok(match kind {
        Kind::CoSimulation => Box::new(CoSimulation::new(fmu, instance_name)?),
        Kind::ModelExchange => Box::new(ModelExchange::new(fmu, instance_name)?),
    })
}

/// Where an FMU's code runs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Isolation {
    /// In this process: no cost per call, but a crash in the FMU's code ends the caller.
    InProcess,
    /// In a worker process started as `program args...`, one that calls
    /// [`worker::serve_stdio`]: a crash ends the worker, and the caller gets an error.
    Worker {
        /// The worker's executable.
        program: PathBuf,
        /// The arguments it is started with.
        args: Vec<String>,
    },
}

/// [`instantiate`], in this process or in a worker.
pub fn start(
    fmu: &Fmu,
    kind: Option<Kind>,
    instance_name: &str,
    isolation: &Isolation,
) -> Result<Box<dyn Simulator>, FmiError> {
    fmu.check_binary(kind)?;
    match isolation {
        Isolation::InProcess => instantiate(fmu, kind, instance_name),
        Isolation::Worker { program, args } => Ok(Box::new(worker::Remote::start(
            program,
            args,
            fmu,
            kind,
            instance_name,
        )?)),
    }
}

/// An FMU: its `modelDescription.xml`, read from the archive, and the
/// files that running it needs (the description, the Linux binary and
/// `resources/`), unpacked into a temporary folder the first time they are
/// asked for ([`Fmu::folder`]) and removed when dropped. Documentation and
/// sources, often most of an exporter's files, stay in the archive.
pub struct Fmu {
    /// The archive's path.
    pub path: PathBuf,
    /// Its modelDescription.xml.
    pub description: ModelDescription,
    /// The platforms it has binaries for (`binaries/<platform>/`).
    pub platforms: Vec<String>,
    /// The files under `binaries/linux64/` in the archive.
    linux_binaries: Vec<String>,
    folder: std::sync::OnceLock<Folder>,
}

enum Folder {
    /// Ours: removed when the Fmu is dropped.
    Temporary(tempfile::TempDir),
    /// Unpacked by another process, which removes it.
    Borrowed(PathBuf),
}

impl Folder {
    fn path(&self) -> &Path {
        match self {
            Folder::Temporary(t) => t.path(),
            Folder::Borrowed(p) => p,
        }
    }
}

/// The most an archive's modelDescription.xml may hold, bytes: the
/// largest Modelica exports' are tens of MB; a zip bomb's is gigabytes
/// from a small archive, refused before it is inflated.
pub const MAX_DESCRIPTION_BYTES: u64 = 256 << 20;
/// The most one unpacked file (the binary, a resource) may hold, bytes.
pub const MAX_ENTRY_BYTES: u64 = 2 << 30;
/// The most all unpacked files may hold together, bytes.
pub const MAX_UNPACKED_BYTES: u64 = 8 << 30;

/// Reads at most `limit` bytes of `entry`, refusing more (whatever size
/// the archive's header claims: a header can lie).
fn read_capped(
    entry: &mut impl std::io::Read,
    declared: u64,
    limit: u64,
    into: &mut impl std::io::Write,
) -> Result<u64, String> {
    let over = |n: u64| {
        format!(
            "inflates to {n} bytes or more, over the {limit} bytes fsid reads of it (a zip bomb?)"
        )
    };
    if declared > limit {
        return Err(over(declared));
    }
    let n = std::io::copy(&mut std::io::Read::take(entry, limit + 1), into)
        .map_err(|e| format!("cannot be read ({e})"))?;
    if n > limit {
        return Err(over(n));
    }
    Ok(n)
}

/// Whether an archive's file is needed to run the FMU here.
fn needed(name: &str) -> bool {
    name == "modelDescription.xml"
        || name.starts_with("binaries/linux64/")
        || name.starts_with("resources/")
}

impl Fmu {
    /// Reads the FMU's description; nothing is unpacked yet.
    pub fn open(path: &Path) -> Result<Self, FmiError> {
        let mut zip = archive(path)?;
        let fail = |message: String| FmiError::File {
            file: path.display().to_string(),
            message,
        };
        let xml = {
            let mut entry = zip
                .by_name("modelDescription.xml")
                .map_err(|_| fail("not an FMU: no modelDescription.xml at its root".into()))?;
            let mut bytes = Vec::new();
            let declared = entry.size();
            read_capped(&mut entry, declared, MAX_DESCRIPTION_BYTES, &mut bytes)
                .map_err(|e| fail(format!("modelDescription.xml {e}")))?;
            String::from_utf8(bytes)
                .map_err(|_| fail("modelDescription.xml is not UTF-8 text".into()))?
        };
        let description = ModelDescription::parse(&xml).map_err(|e| fail(e.to_string()))?;
        let names: Vec<String> = zip
            .file_names()
            .flatten()
            .map(|n| n.replace('\\', "/"))
            .collect();
        let mut platforms: Vec<String> = names
            .iter()
            .filter_map(|n| Some(n.strip_prefix("binaries/")?.split_once('/')?.0.to_string()))
            .collect();
        platforms.sort();
        platforms.dedup();
        let linux_binaries = names
            .iter()
            .filter_map(|n| n.strip_prefix("binaries/linux64/"))
            .map(str::to_string)
            .collect();
        Ok(Self {
            path: path.to_path_buf(),
            description,
            platforms,
            linux_binaries,
            folder: std::sync::OnceLock::new(),
        })
    }

    /// An FMU that another process (the one that started a worker) unpacked into `folder`.
    pub fn unpacked(path: &Path, folder: &Path) -> Result<Self, FmiError> {
        let platforms = std::fs::read_dir(folder.join("binaries"))
            .map(|d| {
                d.flatten()
                    .map(|e| e.file_name().to_string_lossy().into_owned())
                    .collect()
            })
            .unwrap_or_default();
        let lock = std::sync::OnceLock::new();
        let _ = lock.set(Folder::Borrowed(folder.to_path_buf()));
        Ok(Self {
            path: path.to_path_buf(),
            description: read_description(path, folder)?,
            linux_binaries: Vec::new(),
            platforms,
            folder: lock,
        })
    }

    /// The unpacked folder: the description, the Linux binary and
    /// `resources/`, unpacked on the first call.
    pub fn folder(&self) -> Result<&Path, FmiError> {
        if let Some(f) = self.folder.get() {
            return Ok(f.path());
        }
        let unpacked = self.unpack()?;
        // Another thread may have unpacked it meanwhile: either copy serves.
        let _ = self.folder.set(Folder::Temporary(unpacked));
        Ok(self.folder.get().expect("set above").path())
    }

    fn unpack(&self) -> Result<tempfile::TempDir, FmiError> {
        let fail = |message: String| FmiError::File {
            file: self.path.display().to_string(),
            message,
        };
        let mut zip = archive(&self.path)?;
        let folder = tempfile::Builder::new()
            .prefix("fsid-fmu-")
            .tempdir()
            .map_err(|e| fail(format!("cannot unpack ({e})")))?;
        let mut unpacked = 0;
        for i in 0..zip.len() {
            let mut entry = zip
                .by_index(i)
                .map_err(|e| fail(format!("cannot unpack ({e})")))?;
            // A name that would leave the folder (`../`) is not unpacked.
            let Some(name) = entry.enclosed_name() else {
                continue;
            };
            if entry.is_dir() || !needed(&name.to_string_lossy().replace('\\', "/")) {
                continue;
            }
            let to = folder.path().join(&name);
            let mut file = to
                .parent()
                .map_or(Ok(()), std::fs::create_dir_all)
                .and_then(|_| std::fs::File::create(&to))
                .map_err(|e| fail(format!("cannot unpack {} ({e})", name.display())))?;
            let declared = entry.size();
            let limit = MAX_ENTRY_BYTES.min(MAX_UNPACKED_BYTES - unpacked);
            unpacked += read_capped(&mut entry, declared, limit, &mut file)
                .map_err(|e| fail(format!("{} {e}", name.display())))?;
        }
        // fmi2Instantiate is given this folder's URI, and some FMUs (JModelica.org's)
        // refuse to start when it does not exist, even if their archive holds no file
        // there (only its directory entry, which the loop above skips).
        std::fs::create_dir_all(folder.path().join("resources"))
            .map_err(|e| fail(format!("cannot unpack resources/ ({e})")))?;
        Ok(folder)
    }

    /// That the archive holds `binaries/linux64/<modelIdentifier>.so` for
    /// the interface `kind` would run through (as [`instantiate`] chooses
    /// without one), before anything is unpacked or a worker started: what
    /// it has instead (`win64` only, or no binary: a source-only FMU) is
    /// said as such.
    pub fn check_binary(&self, kind: Option<Kind>) -> Result<(), FmiError> {
        let d = &self.description;
        let interface = match kind {
            Some(Kind::CoSimulation) => d.co_simulation.as_ref(),
            Some(Kind::ModelExchange) => d.model_exchange.as_ref(),
            None => d.co_simulation.as_ref().or(d.model_exchange.as_ref()),
        };
        let Some(interface) = interface else {
            return Ok(()); // instantiating says which interface is missing
        };
        let so = format!("{}.so", interface.model_identifier);
        if self.folder.get().is_some() || self.linux_binaries.contains(&so) {
            return Ok(());
        }
        Err(FmiError::File {
            file: self.path.display().to_string(),
            message: format!(
                "no Linux binary binaries/linux64/{so}: {}",
                self.has_instead()
            ),
        })
    }

    /// What binaries the FMU has, for a message that it lacks this platform's.
    fn has_instead(&self) -> String {
        let others: Vec<&str> = self
            .platforms
            .iter()
            .map(String::as_str)
            .filter(|p| *p != "linux64")
            .collect();
        match others.as_slice() {
            [] if self.platforms.is_empty() => {
                "the FMU has no binaries at all (a source-only FMU: compile it for Linux first)"
                    .into()
            }
            [] if !self.linux_binaries.is_empty() => format!(
                "binaries/linux64/ holds {} instead",
                self.linux_binaries.join(", ")
            ),
            [] => "binaries/linux64/ holds another library".into(),
            [one] => format!("the FMU has binaries for {one} only"),
            _ => format!("the FMU has binaries for {} only", others.join(", ")),
        }
    }

    /// `binaries/linux64/<modelIdentifier>.so`, which must exist.
    pub fn binary(&self, model_identifier: &str) -> Result<PathBuf, FmiError> {
        let so = self
            .folder()?
            .join("binaries")
            .join("linux64")
            .join(format!("{model_identifier}.so"));
        if so.is_file() {
            return Ok(so);
        }
        Err(FmiError::File {
            file: self.path.display().to_string(),
            message: format!(
                "no Linux binary binaries/linux64/{model_identifier}.so: {}",
                self.has_instead()
            ),
        })
    }

    /// `file://` URI of the `resources` folder, as `fmi2Instantiate` takes it.
    pub fn resource_uri(&self) -> Result<String, FmiError> {
        Ok(format!("file://{}/resources", self.folder()?.display()))
    }
}

fn archive(path: &Path) -> Result<zip::ZipArchive<std::fs::File>, FmiError> {
    let fail = |message: String| FmiError::File {
        file: path.display().to_string(),
        message,
    };
    let reader = std::fs::File::open(path).map_err(|e| fail(format!("cannot open ({e})")))?;
    zip::ZipArchive::new(reader).map_err(|_| fail("not an FMU: not a zip archive".into()))
}

fn read_description(path: &Path, folder: &Path) -> Result<ModelDescription, FmiError> {
    let fail = |message: String| FmiError::File {
        file: path.display().to_string(),
        message,
    };
    let xml = std::fs::read_to_string(folder.join("modelDescription.xml"))
        .map_err(|_| fail("not an FMU: no modelDescription.xml at its root".into()))?;
    ModelDescription::parse(&xml).map_err(|e| fail(e.to_string()))
}
