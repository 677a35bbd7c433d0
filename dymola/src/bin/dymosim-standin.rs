//! A STAND-IN for Dymola and its dymosim, for tests: it is not Dymola. It
//! reads and writes the files the real tools do, for one built-in model,
//! `FsidStandIn.TwoNode` (a room's air and wall between the heating and the
//! outside), so that fsid's Dymola plant can be tested where Dymola is not.
//!
//! As Dymola: `dymosim-standin script.mos` runs the script's
//! `simulateModel("FsidStandIn.TwoNode(modifiers)", startTime=..,
//! stopTime=.., numberOfIntervals=..)`, writing dsin.txt, dsres.mat,
//! dsfinal.txt and a `dymosim` that runs this program as dymosim.
//! As dymosim: `dymosim -s dsin.txt dsres.mat` simulates the experiment in
//! dsin.txt with the inputs of dsu.txt (linear between rows, as Dymola
//! reads them) and writes dsres.mat and dsfinal.txt. Without a `T_out`
//! column the outside stays at the parameter `T_out0`.

use std::path::Path;
use std::process::ExitCode;

use dymola::{mat4, read_inputs, Experiment};

const MODEL: &str = "FsidStandIn.TwoNode";
const PARAMETERS: [(&str, f64); 5] = [
    ("C_zone", 1e6),
    ("C_wall", 1e7),
    ("R_zw", 0.005),
    ("R_wo", 0.01),
    ("T_out0", 278.15),
];
const STATES: [&str; 2] = ["zone.T", "wall.T"];
const INPUTS: [&str; 2] = ["Q_heat", "T_out"];

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let done = match args.first().map(String::as_str) {
        Some("--dymosim") => as_dymosim(&args[1..]),
        Some(s) if s.ends_with(".mos") => as_dymola(Path::new(s)),
        _ => Err("usage: dymosim-standin SCRIPT.mos | --dymosim -s dsin.txt dsres.mat".into()),
    };
    match done {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("dymosim-standin: {e}");
            ExitCode::FAILURE
        }
    }
}

fn as_dymola(script: &Path) -> Result<(), String> {
    let text = std::fs::read_to_string(script).map_err(|e| format!("{}: {e}", script.display()))?;
    let call = text
        .lines()
        .find(|l| l.trim_start().starts_with("simulateModel("))
        .ok_or("the script has no simulateModel(...)")?;
    let problem = quoted(call).ok_or("simulateModel needs the model name in quotes")?;
    let (model, modifiers) = match problem.split_once('(') {
        Some((m, rest)) => (m, rest.trim_end_matches(')')),
        None => (problem.as_str(), ""),
    };
    if model != MODEL {
        return Err(format!("the stand-in knows only {MODEL}, not {model}"));
    }
    let mut parameters = PARAMETERS.map(|(n, v)| (n.to_string(), v));
    for m in modifiers.split(',').filter(|m| !m.trim().is_empty()) {
        let (n, v) = m
            .split_once('=')
            .ok_or(format!("modifier `{m}`: expected name=value"))?;
        let v: f64 = v
            .trim()
            .parse()
            .map_err(|_| format!("modifier `{m}`: not a number"))?;
        let p = parameters
            .iter_mut()
            .find(|p| p.0 == n.trim())
            .ok_or(format!("{MODEL} has no parameter {}", n.trim()))?;
        p.1 = v;
    }
    let number = |key: &str| -> Result<f64, String> {
        let at = call
            .find(&format!("{key}="))
            .ok_or(format!("simulateModel needs {key}="))?;
        let rest = &call[at + key.len() + 1..];
        let end = rest.find([',', ')']).unwrap_or(rest.len());
        rest[..end]
            .trim()
            .parse()
            .map_err(|_| format!("{key}: not a number"))
    };
    let (start, stop) = (number("startTime")?, number("stopTime")?);
    let intervals = number("numberOfIntervals").unwrap_or(500.0) as usize;
    let mut variables: Vec<(&str, f64, u8)> = parameters
        .iter()
        .map(|(n, v)| (n.as_str(), *v, 1))
        .collect();
    variables.extend(STATES.map(|s| (s, 293.15, 2)));
    let dsin = Experiment::new(&variables, start, stop, intervals);
    std::fs::write("dsin.txt", dsin.to_text()).map_err(|e| e.to_string())?;
    let me = std::env::current_exe().map_err(|e| e.to_string())?;
    let wrapper = format!("#!/bin/sh\nexec \"{}\" --dymosim \"$@\"\n", me.display());
    std::fs::write("dymosim", wrapper).map_err(|e| e.to_string())?;
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions("dymosim", std::fs::Permissions::from_mode(0o755))
        .map_err(|e| e.to_string())?;
    simulate(dsin, "dsres.mat")
}

fn as_dymosim(args: &[String]) -> Result<(), String> {
    let files: Vec<&String> = args.iter().filter(|a| !a.starts_with('-')).collect();
    let dsin = files.first().map(|s| s.as_str()).unwrap_or("dsin.txt");
    let result = files.get(1).map(|s| s.as_str()).unwrap_or("dsres.mat");
    let experiment = Experiment::read(Path::new(dsin)).map_err(|e| e.to_string())?;
    simulate(experiment, result)
}

fn quoted(s: &str) -> Option<String> {
    let a = s.find('"')?;
    let b = s[a + 1..].find('"')?;
    Some(s[a + 1..a + 1 + b].to_string())
}

/// The model from the experiment's start to its stop, then the files.
fn simulate(mut experiment: Experiment, result: &str) -> Result<(), String> {
    let get = |e: &Experiment, n: &str| e.value(n).ok_or(format!("dsin.txt has no {n}"));
    let [cz, cw, rzw, rwo, t_out0] = PARAMETERS.map(|(n, _)| get(&experiment, n));
    let (cz, cw, rzw, rwo, t_out0) = (cz?, cw?, rzw?, rwo?, t_out0?);
    let mut x = [get(&experiment, STATES[0])?, get(&experiment, STATES[1])?];
    let inputs = Inputs::read(t_out0)?;
    let (start, stop, n) = (
        experiment.start(),
        experiment.stop(),
        experiment.intervals(),
    );
    let derivatives = |t: f64, x: [f64; 2]| {
        let [q, ta] = inputs.at(t);
        [
            (q + (x[1] - x[0]) / rzw) / cz,
            ((x[0] - x[1]) / rzw + (ta - x[1]) / rwo) / cw,
        ]
    };
    let mut time = vec![start];
    let u = inputs.at(start);
    let mut trajectories = vec![vec![x[0]], vec![x[1]], vec![u[0]], vec![u[1]], vec![x[0]]];
    // Classical Runge-Kutta at no more than 10 s a step: the air's time
    // constant is over an hour, so this is exact to far below a millikelvin.
    for k in 0..n {
        let (a, b) = (
            start + (stop - start) * k as f64 / n as f64,
            start + (stop - start) * (k + 1) as f64 / n as f64,
        );
        let steps = ((b - a) / 10.0).ceil().max(1.0) as usize;
        let h = (b - a) / steps as f64;
        for s in 0..steps {
            let t = a + s as f64 * h;
            let k1 = derivatives(t, x);
            let k2 = derivatives(
                t + h / 2.0,
                [x[0] + h / 2.0 * k1[0], x[1] + h / 2.0 * k1[1]],
            );
            let k3 = derivatives(
                t + h / 2.0,
                [x[0] + h / 2.0 * k2[0], x[1] + h / 2.0 * k2[1]],
            );
            let k4 = derivatives(t + h, [x[0] + h * k3[0], x[1] + h * k3[1]]);
            for i in 0..2 {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        time.push(b);
        let u = inputs.at(b);
        for (column, v) in trajectories.iter_mut().zip([x[0], x[1], u[0], u[1], x[0]]) {
            column.push(v);
        }
    }
    let names = [STATES[0], STATES[1], INPUTS[0], INPUTS[1], "T_zone"];
    let named: Vec<(String, Vec<f64>)> = names
        .iter()
        .map(|n| n.to_string())
        .zip(trajectories)
        .collect();
    let parameters: Vec<(String, f64)> =
        [("C_zone", cz), ("C_wall", cw), ("R_zw", rzw), ("R_wo", rwo)]
            .map(|(n, v)| (n.to_string(), v))
            .to_vec();
    std::fs::write(result, mat4::write_result(&parameters, &time, &named))
        .map_err(|e| e.to_string())?;
    for (s, v) in STATES.iter().zip(x) {
        experiment.set_value(s, v).map_err(|e| e.to_string())?;
    }
    std::fs::write("dsfinal.txt", experiment.to_text()).map_err(|e| e.to_string())
}

/// dsu.txt, linear between rows and held beyond them; none: all zero.
struct Inputs {
    time: Vec<f64>,
    rows: Vec<[f64; 2]>,
}

impl Inputs {
    fn read(t_out0: f64) -> Result<Self, String> {
        let Ok(text) = std::fs::read_to_string("dsu.txt") else {
            return Ok(Self {
                time: vec![0.0],
                rows: vec![[0.0, t_out0]],
            });
        };
        let (names, time, rows) = read_inputs(&text, "dsu.txt").map_err(|e| e.to_string())?;
        let column = |n: &str| names.iter().position(|m| m == n);
        let q = column(INPUTS[0]).ok_or(format!("dsu.txt has no input {}", INPUTS[0]))?;
        let ta = column(INPUTS[1]);
        let rows = rows
            .iter()
            .map(|r| [r[q], ta.map_or(t_out0, |c| r[c])])
            .collect();
        Ok(Self { time, rows })
    }

    fn at(&self, t: f64) -> [f64; 2] {
        let k = self.time.partition_point(|&s| s <= t);
        if k == 0 {
            return self.rows[0];
        }
        if k >= self.time.len() {
            return *self.rows.last().unwrap();
        }
        let w = (t - self.time[k - 1]) / (self.time[k] - self.time[k - 1]);
        [0, 1].map(|i| self.rows[k - 1][i] * (1.0 - w) + self.rows[k][i] * w)
    }
}
