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

mod cosim;
pub mod description;
mod ffi;
mod instance;
pub mod integrator;
pub mod jacobian;
mod model_exchange;
pub mod worker;

pub use cosim::CoSimulation;
pub use description::{ModelDescription, Variable, VariableType};
pub use instance::Kind;
pub use model_exchange::{EventCounts, ModelExchange};

use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum FmiError {
    #[error("{file}: {message}")]
    File { file: String, message: String },
    #[error("modelDescription.xml: {0}")]
    Description(String),
    #[error("{file}: the binary has no function {symbol}: not an FMI 2.0 binary")]
    Symbol { file: String, symbol: String },
    #[error("{function} returned {status}{log}")]
    Call {
        function: &'static str,
        status: &'static str,
        log: String,
    },
    #[error("{0}")]
    Usage(String),
}

/// A running FMU, whichever interface: the importer's one view of it.
/// Values are set and read by value reference; booleans travel as 0 or 1.
pub trait Simulator {
    fn time(&self) -> f64;
    /// Setup and initialization mode; start values may be set before, inputs
    /// between this and [`Simulator::exit_initialization`].
    fn enter_initialization(
        &mut self,
        start: f64,
        stop: Option<f64>,
        tolerance: Option<f64>,
    ) -> Result<(), FmiError>;
    fn exit_initialization(&mut self) -> Result<(), FmiError>;
    /// Advances `h` seconds from the current time with the inputs last set.
    fn do_step(&mut self, h: f64) -> Result<(), FmiError>;
    fn get_real(&mut self, refs: &[u32], values: &mut [f64]) -> Result<(), FmiError>;
    fn set_real(&mut self, refs: &[u32], values: &[f64]) -> Result<(), FmiError>;
    fn get_integer(&mut self, refs: &[u32], values: &mut [i32]) -> Result<(), FmiError>;
    fn set_integer(&mut self, refs: &[u32], values: &[i32]) -> Result<(), FmiError>;
    fn get_boolean(&mut self, refs: &[u32], values: &mut [i32]) -> Result<(), FmiError>;
    fn set_boolean(&mut self, refs: &[u32], values: &[i32]) -> Result<(), FmiError>;
    /// The FMU's log lines since the last call to this.
    fn take_log(&mut self) -> Vec<String>;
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
    Worker { program: PathBuf, args: Vec<String> },
}

/// [`instantiate`], in this process or in a worker.
pub fn start(
    fmu: &Fmu,
    kind: Option<Kind>,
    instance_name: &str,
    isolation: &Isolation,
) -> Result<Box<dyn Simulator>, FmiError> {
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

/// An FMU unpacked into a temporary folder (removed when dropped).
pub struct Fmu {
    pub path: PathBuf,
    pub description: ModelDescription,
    folder: Folder,
}

enum Folder {
    /// Ours: removed when the Fmu is dropped.
    Temporary(tempfile::TempDir),
    /// Unpacked by another process, which removes it.
    Borrowed(PathBuf),
}

impl Fmu {
    pub fn open(path: &Path) -> Result<Self, FmiError> {
        let file = path.display().to_string();
        let fail = |message: String| FmiError::File {
            file: file.clone(),
            message,
        };
        let reader = std::fs::File::open(path).map_err(|e| fail(format!("cannot open ({e})")))?;
        let mut zip = zip::ZipArchive::new(reader)
            .map_err(|_| fail("not an FMU: not a zip archive".into()))?;
        let folder = tempfile::Builder::new()
            .prefix("fsid-fmu-")
            .tempdir()
            .map_err(|e| fail(format!("cannot unpack ({e})")))?;
        zip.extract(folder.path())
            .map_err(|e| fail(format!("cannot unpack ({e})")))?;
        let description = read_description(path, folder.path())?;
        Ok(Self {
            path: path.to_path_buf(),
            description,
            folder: Folder::Temporary(folder),
        })
    }

    /// An FMU that another process (the one that started a worker) unpacked into `folder`.
    pub fn unpacked(path: &Path, folder: &Path) -> Result<Self, FmiError> {
        Ok(Self {
            path: path.to_path_buf(),
            description: read_description(path, folder)?,
            folder: Folder::Borrowed(folder.to_path_buf()),
        })
    }

    /// The unpacked folder.
    pub fn folder(&self) -> &Path {
        match &self.folder {
            Folder::Temporary(t) => t.path(),
            Folder::Borrowed(p) => p,
        }
    }

    /// `binaries/linux64/<modelIdentifier>.so`, which must exist.
    pub fn binary(&self, model_identifier: &str) -> Result<PathBuf, FmiError> {
        let so = self
            .folder()
            .join("binaries")
            .join("linux64")
            .join(format!("{model_identifier}.so"));
        if so.is_file() {
            return Ok(so);
        }
        let platforms: Vec<String> = std::fs::read_dir(self.folder().join("binaries"))
            .map(|d| {
                d.flatten()
                    .map(|e| e.file_name().to_string_lossy().into_owned())
                    .collect()
            })
            .unwrap_or_default();
        Err(FmiError::File {
            file: self.path.display().to_string(),
            message: format!(
                "no Linux binary binaries/linux64/{model_identifier}.so (it has: {})",
                if platforms.is_empty() {
                    "no binaries".to_string()
                } else {
                    platforms.join(", ")
                }
            ),
        })
    }

    /// `file://` URI of the `resources` folder, as `fmi2Instantiate` takes it.
    pub fn resource_uri(&self) -> String {
        format!("file://{}/resources", self.folder().display())
    }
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
