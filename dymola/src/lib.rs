//! Dymola as a plant, the paper's section 2.2: a `.mos` script translates
//! the model and initializes it at the start; every step after is a run of
//! the translated `dymosim` from an experiment file `dsin.txt` made from the
//! previous run's `dsfinal.txt` (the states carried over, the interval
//! moved on), with the inputs in `dsu.txt`; the outputs are read back from
//! the result `dsres.mat`. [`Session`] runs the protocol; the modules hold
//! the file formats. Dymola is proprietary and not needed to test this: the
//! `dymosim-standin` program reads and writes the same files.

#![warn(missing_docs)]

pub mod mat4;
pub mod textmatrix;

use std::path::{Path, PathBuf};
use std::process::Command;

use textmatrix::{find, find_mut, Matrix};

/// What went wrong with Dymola, dymosim or their files.
#[derive(Debug, thiserror::Error)]
pub enum DymolaError {
    /// A text matrix file that does not parse.
    #[error("{file}, line {line}: {message}")]
    Format {
        /// The file's path.
        file: String,
        /// The line, 1-based.
        line: usize,
        /// What is wrong with it.
        message: String,
    },
    /// A file that parses but lacks what fsid needs (a matrix, a variable).
    #[error("{file}: {message}")]
    Result {
        /// The file's path.
        file: String,
        /// What is missing.
        message: String,
    },
    /// A file that cannot be read or written.
    #[error("{file}: {message}")]
    Io {
        /// The file's path.
        file: String,
        /// The OS error.
        message: String,
    },
    /// Dymola or dymosim failed to start or failed.
    #[error("{command}: {message}")]
    Run {
        /// The command run.
        command: String,
        /// Why it failed.
        message: String,
    },
}

fn io(file: &Path) -> impl Fn(std::io::Error) -> DymolaError + '_ {
    move |e| DymolaError::Io {
        file: file.display().to_string(),
        message: e.to_string(),
    }
}

/// An experiment file, dsin.txt or dsfinal.txt, to edit and write again.
#[derive(Debug, Clone, PartialEq)]
pub struct Experiment {
    /// The file's matrices, in order.
    pub matrices: Vec<Matrix>,
    file: String,
}

impl Experiment {
    /// Parses `text` (from `file`), checking it has experiment, initialName and initialValue.
    pub fn parse(text: &str, file: &str) -> Result<Self, DymolaError> {
        let matrices = textmatrix::parse(text, file)?;
        let e = Self {
            matrices,
            file: file.into(),
        };
        for name in ["experiment", "initialName", "initialValue"] {
            if find(&e.matrices, name).is_none() {
                return Err(e.missing(name));
            }
        }
        Ok(e)
    }

    /// Reads and parses the experiment file at `path`.
    pub fn read(path: &Path) -> Result<Self, DymolaError> {
        let text = std::fs::read_to_string(path).map_err(io(path))?;
        Self::parse(&text, &path.display().to_string())
    }

    fn missing(&self, name: &str) -> DymolaError {
        DymolaError::Result {
            file: self.file.clone(),
            message: format!("no matrix `{name}`: not a Dymola experiment file"),
        }
    }

    /// A new experiment file in Dymola's layout for these variables:
    /// (name, value, category: 1 parameter, 2 state, 4 output, 5 input).
    pub fn new(variables: &[(&str, f64, u8)], start: f64, stop: f64, intervals: usize) -> Self {
        let mut experiment = Matrix::numbers(
            "experiment",
            7,
            1,
            vec![start, stop, 0.0, intervals as f64, 1e-6, 0.0, 8.0],
        );
        experiment.comments = [
            "StartTime    Time at which integration starts",
            "StopTime     Time at which integration stops",
            "Increment    Communication step size, if > 0",
            "nInterval    Number of communication intervals, if > 0",
            "Tolerance    Relative precision of signals",
            "MaxFixedStep Maximum step size of fixed step size integrators",
            "Algorithm    Integration algorithm as integer (1...28)",
        ]
        .map(String::from)
        .to_vec();
        let names = Matrix::text(
            "initialName",
            variables.iter().map(|v| v.0.to_string()).collect(),
        );
        let mut values = Matrix::numbers(
            "initialValue",
            variables.len(),
            6,
            variables
                .iter()
                .flat_map(|&(_, v, c)| [-1.0, v, 0.0, 0.0, c as f64, 280.0])
                .collect(),
        );
        values.comments = variables.iter().map(|v| v.0.to_string()).collect();
        let aclass = Matrix::text(
            "Aclass",
            ["Adymosim", "1.4", "Modelica experiment file"]
                .map(String::from)
                .to_vec(),
        );
        Self {
            matrices: vec![aclass, experiment, names, values],
            file: "dsin.txt".into(),
        }
    }

    fn experiment(&self) -> &Matrix {
        find(&self.matrices, "experiment").expect("checked on parse")
    }

    /// The run's start time, s.
    pub fn start(&self) -> f64 {
        self.experiment().get(0, 0).unwrap_or(0.0)
    }

    /// The run's stop time, s.
    pub fn stop(&self) -> f64 {
        self.experiment().get(1, 0).unwrap_or(0.0)
    }

    /// The number of output intervals (at least 1).
    pub fn intervals(&self) -> usize {
        self.experiment().get(3, 0).unwrap_or(1.0).max(1.0) as usize
    }

    /// The next run: from `start` to `stop` in `intervals` output intervals.
    pub fn set_interval(&mut self, start: f64, stop: f64, intervals: usize) {
        let e = find_mut(&mut self.matrices, "experiment").expect("checked on parse");
        e.set(0, 0, start);
        e.set(1, 0, stop);
        e.set(2, 0, 0.0);
        e.set(3, 0, intervals as f64);
    }

    fn row(&self, name: &str) -> Option<usize> {
        find(&self.matrices, "initialName")?
            .lines()
            .iter()
            .position(|n| n == name)
    }

    /// The variable's value (column 2 of initialValue).
    pub fn value(&self, name: &str) -> Option<f64> {
        let r = self.row(name)?;
        find(&self.matrices, "initialValue")?.get(r, 1)
    }

    /// Sets the variable's value (column 2 of initialValue), or says it has none.
    pub fn set_value(&mut self, name: &str, value: f64) -> Result<(), DymolaError> {
        let r = self.row(name).ok_or_else(|| DymolaError::Result {
            file: self.file.clone(),
            message: format!("no variable `{name}` in initialName"),
        })?;
        find_mut(&mut self.matrices, "initialValue")
            .expect("checked on parse")
            .set(r, 1, value);
        Ok(())
    }

    /// (name, category) of every variable.
    pub fn variables(&self) -> Vec<(String, u8)> {
        let names = find(&self.matrices, "initialName")
            .expect("checked")
            .lines();
        let values = find(&self.matrices, "initialValue").expect("checked");
        names
            .iter()
            .enumerate()
            .map(|(r, n)| (n.clone(), values.get(r, 4).unwrap_or(0.0) as u8))
            .collect()
    }

    /// The file as text, to write for dymosim.
    pub fn to_text(&self) -> String {
        textmatrix::write(&self.matrices)
    }
}

/// dsu.txt: input trajectories, `time` then one column per input, one row per time.
pub fn inputs_file(names: &[String], time: &[f64], rows: &[Vec<f64>]) -> String {
    let mut all = vec!["time".to_string()];
    all.extend(names.iter().cloned());
    let aclass = Matrix::text(
        "Aclass",
        ["Atrajectory", "1.1", ""].map(String::from).to_vec(),
    );
    let data = time
        .iter()
        .zip(rows)
        .flat_map(|(t, r)| std::iter::once(*t).chain(r.iter().copied()))
        .collect();
    let data = Matrix::numbers("data", time.len(), all.len(), data);
    textmatrix::write(&[aclass, Matrix::text("names", all), data])
}

/// The input trajectories of a dsu.txt: names (after `time`), times, one row of values per time.
pub type InputTable = (Vec<String>, Vec<f64>, Vec<Vec<f64>>);

/// Parses a dsu.txt (`file` names it in errors): the names, times and values.
pub fn read_inputs(text: &str, file: &str) -> Result<InputTable, DymolaError> {
    let m = textmatrix::parse(text, file)?;
    let missing = |n: &str| DymolaError::Result {
        file: file.into(),
        message: format!("no matrix `{n}`: not a Dymola input trajectory"),
    };
    let names = find(&m, "names").ok_or_else(|| missing("names"))?.lines();
    let data = find(&m, "data").ok_or_else(|| missing("data"))?;
    if names.first().map(String::as_str) != Some("time") || data.cols != names.len() {
        return Err(DymolaError::Result {
            file: file.into(),
            message: format!(
                "expected `time` and {} columns of data",
                names.len().saturating_sub(1)
            ),
        });
    }
    let rows: Vec<Vec<f64>> = (0..data.rows)
        .map(|r| (0..data.cols).map(|c| data.get(r, c).unwrap()).collect())
        .collect();
    Ok((
        names[1..].to_vec(),
        rows.iter().map(|r| r[0]).collect(),
        rows.iter().map(|r| r[1..].to_vec()).collect(),
    ))
}

/// What the session runs and exchanges.
#[derive(Debug, Clone)]
pub struct Config {
    /// The Dymola command; the script's path is appended (e.g. `dymola -nowindow`).
    pub dymola: Vec<String>,
    /// The model to translate, e.g. `House.Zone`.
    pub model: String,
    /// Modelica files to open before translating.
    pub files: Vec<PathBuf>,
    /// Where Dymola and dymosim run and leave their files.
    pub workdir: PathBuf,
    /// The model's top-level inputs, in the order the session takes them.
    pub inputs: Vec<String>,
    /// The model variables read after each step, in order.
    pub outputs: Vec<String>,
    /// Modifiers of the model's parameters, set at translation.
    pub parameters: Vec<(String, f64)>,
}

/// The protocol, one step at a time.
pub struct Session {
    config: Config,
    time: f64,
    outputs: Vec<f64>,
    runs: usize,
}

impl Session {
    /// Translates the model and initializes it at `start` by the `.mos` script.
    pub fn start(mut config: Config, start: f64) -> Result<Self, DymolaError> {
        std::fs::create_dir_all(&config.workdir).map_err(io(&config.workdir))?;
        // Absolute, since the tools run inside it and are handed paths into it.
        config.workdir = config.workdir.canonicalize().map_err(io(&config.workdir))?;
        let dir = &config.workdir;
        let zeros = vec![0.0; config.inputs.len()];
        write(
            &dir.join("dsu.txt"),
            &inputs_file(
                &config.inputs,
                &[start, start + 1.0],
                &[zeros.clone(), zeros],
            ),
        )?;
        let script = dir.join("fsid_first_step.mos");
        write(&script, &mos(&config, start))?;
        let (program, args) = config
            .dymola
            .split_first()
            .ok_or_else(|| DymolaError::Run {
                command: "dymola".into(),
                message: "no Dymola command given".into(),
            })?;
        let mut command = Command::new(program);
        command.args(args).arg(&script).current_dir(dir);
        run(
            command,
            &format!("{} {}", config.dymola.join(" "), script.display()),
        )?;
        let mut session = Self {
            config,
            time: start,
            outputs: Vec::new(),
            runs: 1,
        };
        session.read_outputs()?;
        Ok(session)
    }

    /// The session's clock, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The outputs at the end of the last run, in the order of [`Config::outputs`].
    pub fn outputs(&self) -> &[f64] {
        &self.outputs
    }

    /// How many times Dymola or dymosim ran.
    pub fn runs(&self) -> usize {
        self.runs
    }

    /// One step of `interval` seconds with the inputs held: dsin.txt from
    /// dsfinal.txt, dsu.txt, a dymosim run, dsres.mat read back.
    pub fn advance(&mut self, interval: f64, inputs: &[f64]) -> Result<(), DymolaError> {
        let dir = self.config.workdir.clone();
        let (t0, t1) = (self.time, self.time + interval);
        let mut experiment = Experiment::read(&dir.join("dsfinal.txt"))?;
        experiment.set_interval(t0, t1, 1);
        write(&dir.join("dsin.txt"), &experiment.to_text())?;
        let rows = [inputs.to_vec(), inputs.to_vec()];
        write(
            &dir.join("dsu.txt"),
            &inputs_file(&self.config.inputs, &[t0, t1], &rows),
        )?;
        let dymosim = dir.join("dymosim");
        let mut command = Command::new(&dymosim);
        command
            .args(["-s", "dsin.txt", "dsres.mat"])
            .current_dir(&dir);
        run(command, &dymosim.display().to_string())?;
        self.runs += 1;
        self.time = t1;
        self.read_outputs()
    }

    fn read_outputs(&mut self) -> Result<(), DymolaError> {
        let path = self.config.workdir.join("dsres.mat");
        let bytes = std::fs::read(&path).map_err(io(&path))?;
        let file = path.display().to_string();
        let result = mat4::Trajectories::read(&bytes, &file)?;
        self.outputs = self
            .config
            .outputs
            .iter()
            .map(|name| {
                result
                    .values(name)
                    .and_then(|v| v.last().copied())
                    .ok_or_else(|| DymolaError::Result {
                        file: file.clone(),
                        message: format!("no variable `{name}` in the result"),
                    })
            })
            .collect::<Result<_, _>>()?;
        Ok(())
    }
}

/// The first step's script: open, translate with the parameters as modifiers, initialize at `start`.
fn mos(config: &Config, start: f64) -> String {
    let mut s = String::from("// fsid: the Dymola plant's first step\n");
    for f in &config.files {
        s += &format!("openModel(\"{}\");\n", f.display());
    }
    let problem = if config.parameters.is_empty() {
        config.model.clone()
    } else {
        let mods: Vec<String> = config
            .parameters
            .iter()
            .map(|(n, v)| format!("{n}={v:e}"))
            .collect();
        format!("{}({})", config.model, mods.join(", "))
    };
    s += &format!("translateModel(\"{problem}\");\n");
    s += &format!(
        "simulateModel(\"{problem}\", startTime={start:e}, stopTime={start:e}, numberOfIntervals=1, resultFile=\"dsres\");\n"
    );
    s += "exit();\n";
    s
}

fn write(path: &Path, text: &str) -> Result<(), DymolaError> {
    std::fs::write(path, text).map_err(io(path))
}

fn run(mut command: Command, shown: &str) -> Result<(), DymolaError> {
    let out = command.output().map_err(|e| DymolaError::Run {
        command: shown.into(),
        message: format!("cannot start ({e})"),
    })?;
    if !out.status.success() {
        let said = String::from_utf8_lossy(&out.stderr);
        let said = said.lines().last().unwrap_or("").trim();
        return Err(DymolaError::Run {
            command: shown.into(),
            message: format!(
                "failed ({}){}",
                out.status,
                if said.is_empty() {
                    String::new()
                } else {
                    format!(": {said}")
                }
            ),
        });
    }
    Ok(())
}
