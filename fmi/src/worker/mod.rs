//! FMUs in a worker process, so that an FMU that crashes (a segmentation
//! fault in its C code, an abort) ends the worker and not fsid: the caller
//! gets one line naming the signal and the call, and keeps what it had.
//!
//! [`Remote`] is the caller's side, a [`Simulator`] whose calls travel over
//! the worker's stdin and stdout; [`serve`] is the worker's side, a loop
//! over those calls in front of an in-process simulator. The worker is any
//! program that calls [`serve_stdio`] (fsid runs itself as `fsid fmu-worker`).
//! The protocol is private to one build: a request is an op byte and its
//! arguments, an answer a status byte and the values or an error's text,
//! all little-endian.
//!
//! A worker is in its own process group, so that a terminal's Ctrl-C
//! reaches fsid alone, which ends its workers ([`kill_workers`], from its
//! signal handler; [`Remote`]'s drop otherwise); one whose parent dies
//! however it dies (SIGKILL included) exits within a tenth of a second
//! (it watches its parent), even while its FMU hangs. What it writes to
//! stderr is passed on, but for the Rust runtime's own report of a crash
//! (a stack overflow), which becomes part of the one line that says the
//! FMU crashed.

mod serve;
mod wire;

pub use serve::{serve, serve_stdio};

use std::io::{BufRead, BufReader, BufWriter, Write};
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Child, ChildStderr, ChildStdin, ChildStdout, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::{FmiError, Fmu, Kind, Simulator};
use wire::{In, Out, SpinRead};

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[repr(u8)]
pub(crate) enum Op {
    Open = 1,
    EnterInitialization,
    ExitInitialization,
    DoStep,
    GetReal,
    SetReal,
    GetInteger,
    SetInteger,
    GetBoolean,
    SetBoolean,
    TakeLog,
    SetRealRates,
}

pub(crate) const OPS: [Op; 12] = [
    Op::Open,
    Op::EnterInitialization,
    Op::ExitInitialization,
    Op::DoStep,
    Op::GetReal,
    Op::SetReal,
    Op::GetInteger,
    Op::SetInteger,
    Op::GetBoolean,
    Op::SetBoolean,
    Op::TakeLog,
    Op::SetRealRates,
];

impl Op {
    fn what(self) -> &'static str {
        match self {
            Op::Open => "instantiation",
            Op::EnterInitialization => "setup and initialization",
            Op::ExitInitialization => "fmi2ExitInitializationMode",
            Op::DoStep => "a step",
            Op::GetReal | Op::GetInteger | Op::GetBoolean => "a get",
            Op::SetReal | Op::SetInteger | Op::SetBoolean | Op::SetRealRates => "a set",
            Op::TakeLog => "reading its log",
        }
    }
}

/// The process ids of the workers running now.
static WORKERS: Mutex<Vec<u32>> = Mutex::new(Vec::new());

unsafe extern "C" {
    fn kill(pid: i32, signal: i32) -> i32;
}

/// Kills every worker running now (and what each started: its process
/// group), for a caller about to exit on a signal without its destructors.
pub fn kill_workers() {
    let Ok(workers) = WORKERS.try_lock() else {
        return;
    };
    for &pid in workers.iter() {
        // SAFETY: kill takes numbers and touches no memory; -pid is the
        // worker's own process group (it was started as its leader).
        unsafe {
            kill(-(pid as i32), 9);
        }
    }
}

fn forget_worker(pid: u32) {
    if let Ok(mut w) = WORKERS.lock() {
        w.retain(|p| *p != pid);
    }
}

/// The Rust runtime's lines about a crash of the worker itself, kept out of
/// the user's terminal: the caller reports the crash in its own one line.
fn runtime_report(line: &str) -> Option<&'static str> {
    if line.contains("has overflowed its stack") {
        Some("its stack overflowed")
    } else if line.starts_with("fatal runtime error") {
        Some("")
    } else {
        None
    }
}

/// Passes the worker's stderr on, line by line, but for the runtime's crash
/// report, whose meaning it keeps for [`Remote::died`].
fn relay_stderr(stderr: ChildStderr, crash: Arc<Mutex<Option<String>>>) -> JoinHandle<()> {
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines() {
            let Ok(line) = line else { break };
            match runtime_report(&line) {
                Some(what) if !what.is_empty() => {
                    if let Ok(mut c) = crash.lock() {
                        *c = Some(what.to_string());
                    }
                }
                Some(_) => {}
                // The runtime's report starts with an empty line; an empty line says nothing.
                None if line.trim().is_empty() => {}
                None => {
                    let _ = writeln!(std::io::stderr(), "{line}");
                }
            }
        }
    })
}

/// The caller's side: a simulator in a worker process.
pub struct Remote {
    child: Child,
    /// What the runtime said of a crash of the worker (a stack overflow).
    crash: Arc<Mutex<Option<String>>>,
    relay: Option<JoinHandle<()>>,
    /// None once dropped: closing it ends the worker's loop.
    to: Option<Out<BufWriter<ChildStdin>>>,
    from: In<BufReader<SpinRead<ChildStdout>>>,
    time: f64,
    /// Set once the worker died: its status, for every later call.
    dead: Option<String>,
    /// Sets sent but not yet answered: they go out with the next call, so
    /// that a plant's step (set inputs, step, get outputs) is two round trips.
    queued: usize,
    /// The first of their errors, reported by the call that read it.
    deferred: Option<FmiError>,
}

impl Remote {
    /// Starts `program args...` as the worker and instantiates the unpacked
    /// `fmu` there through `kind` (as [`crate::instantiate`] chooses without one).
    pub fn start(
        program: &Path,
        args: &[String],
        fmu: &Fmu,
        kind: Option<Kind>,
        instance_name: &str,
    ) -> Result<Self, FmiError> {
        let file = fmu.path.display().to_string();
        let folder = fmu.folder()?.display().to_string();
        let mut child = Command::new(program)
            .args(args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .process_group(0)
            .spawn()
            .map_err(|e| FmiError::File {
                file: file.clone(),
                message: format!("cannot start the FMU worker {} ({e})", program.display()),
            })?;
        if let Ok(mut w) = WORKERS.lock() {
            w.push(child.id());
        }
        let crash = Arc::new(Mutex::new(None));
        let relay = child.stderr.take().map(|e| relay_stderr(e, crash.clone()));
        let to = Some(Out(BufWriter::new(
            child.stdin.take().expect("piped stdin"),
        )));
        let stdout = SpinRead::new(child.stdout.take().expect("piped stdout")).map_err(|e| {
            FmiError::File {
                file: file.clone(),
                message: format!("cannot set up the FMU worker's pipe ({e})"),
            }
        })?;
        let from = In(BufReader::new(stdout));
        let mut remote = Self {
            child,
            crash,
            relay,
            to,
            from,
            time: 0.0,
            dead: None,
            queued: 0,
            deferred: None,
        };
        let kind = match kind {
            None => 0,
            Some(Kind::ModelExchange) => 1,
            Some(Kind::CoSimulation) => 2,
        };
        remote.call(Op::Open, |w| {
            w.text(&fmu.path.display().to_string())?;
            w.text(&folder)?;
            w.u8(kind)?;
            w.text(instance_name)
        })?;
        Ok(remote)
    }

    /// Writes one request, unflushed.
    fn send(
        &mut self,
        op: Op,
        args: impl FnOnce(&mut Out<BufWriter<ChildStdin>>) -> std::io::Result<()>,
    ) -> Result<(), FmiError> {
        if let Some(why) = &self.dead {
            return Err(FmiError::Usage(why.clone()));
        }
        let to = self.to.as_mut().expect("a worker not yet dropped");
        to.u8(op as u8)
            .and_then(|_| args(to))
            .map_err(|_| self.died(op))
    }

    /// Reads one answer's status: Ok, or the error's text.
    fn status(&mut self, op: Op) -> Result<Result<(), FmiError>, FmiError> {
        match self.from.u8() {
            Ok(0) => Ok(Ok(())),
            // Errors cross the pipe as their text, shown as they are.
            Ok(_) => self
                .from
                .text()
                .map(|m| Err(FmiError::Usage(m)))
                .map_err(|_| self.died(op)),
            Err(_) => Err(self.died(op)),
        }
    }

    /// Sends one request with the queued sets before it and reads their
    /// answers and its status; its values, if any, follow, then [`Self::settle`].
    fn call(
        &mut self,
        op: Op,
        args: impl FnOnce(&mut Out<BufWriter<ChildStdin>>) -> std::io::Result<()>,
    ) -> Result<(), FmiError> {
        self.send(op, args)?;
        let flushed = self.to.as_mut().expect("a worker").flush();
        flushed.map_err(|_| self.died(op))?;
        for _ in 0..std::mem::take(&mut self.queued) {
            if let Err(e) = self.status(Op::SetReal)? {
                self.deferred.get_or_insert(e);
            }
        }
        match self.status(op)? {
            Ok(()) => Ok(()),
            Err(e) => Err(self.deferred.take().unwrap_or(e)),
        }
    }

    /// After a call's values were read: the error of a queued set, if one failed.
    fn settle(&mut self) -> Result<(), FmiError> {
        self.deferred.take().map_or(Ok(()), Err)
    }

    fn queue(
        &mut self,
        op: Op,
        args: impl FnOnce(&mut Out<BufWriter<ChildStdin>>) -> std::io::Result<()>,
    ) -> Result<(), FmiError> {
        self.send(op, args)?;
        self.queued += 1;
        Ok(())
    }

    /// The worker is gone: why, in one line.
    fn died(&mut self, op: Op) -> FmiError {
        let status = self.child.wait().ok();
        forget_worker(self.child.id());
        // Its stderr ends with it: what the runtime said of the crash is read by then.
        if let Some(relay) = self.relay.take() {
            let deadline = Instant::now() + Duration::from_millis(500);
            while !relay.is_finished() && Instant::now() < deadline {
                std::thread::sleep(Duration::from_millis(5));
            }
        }
        let mut how = match status {
            Some(s) => describe_exit(s),
            None => "ended".to_string(),
        };
        if let Some(what) = self.crash.lock().ok().and_then(|c| c.clone()) {
            how = format!("{how}: {what}");
        }
        let message = format!(
            "the FMU crashed during {} (its worker process {how})",
            op.what()
        );
        self.dead = Some(message.clone());
        FmiError::Usage(message)
    }

    fn read<T>(
        &mut self,
        op: Op,
        f: impl FnOnce(&mut In<BufReader<SpinRead<ChildStdout>>>) -> std::io::Result<T>,
    ) -> Result<T, FmiError> {
        f(&mut self.from).map_err(|_| self.died(op))
    }
}

fn describe_exit(status: std::process::ExitStatus) -> String {
    use std::os::unix::process::ExitStatusExt;
    match (status.code(), status.signal()) {
        (Some(code), _) => format!("exited with status {code}"),
        (None, Some(signal)) => {
            let name = match signal {
                4 => " (SIGILL, an illegal instruction)",
                6 => " (SIGABRT, an abort)",
                7 => " (SIGBUS, a bus error)",
                8 => " (SIGFPE, an arithmetic fault)",
                9 => " (SIGKILL, killed)",
                11 => " (SIGSEGV, a segmentation fault)",
                _ => "",
            };
            format!("died of signal {signal}{name}")
        }
        _ => "ended".to_string(),
    }
}

impl Drop for Remote {
    fn drop(&mut self) {
        // Closing its stdin ends the worker's loop; it frees the FMU on the
        // way out. One that hangs there (an FMU stuck in its free) is killed.
        drop(self.to.take());
        let deadline = Instant::now() + Duration::from_secs(2);
        let mut ended = false;
        while Instant::now() < deadline {
            if !matches!(self.child.try_wait(), Ok(None)) {
                ended = true;
                break;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        if !ended {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
        forget_worker(self.child.id());
    }
}

impl Simulator for Remote {
    fn time(&self) -> f64 {
        self.time
    }

    fn enter_initialization(
        &mut self,
        start: f64,
        stop: Option<f64>,
        tolerance: Option<f64>,
    ) -> Result<(), FmiError> {
        self.call(Op::EnterInitialization, |w| {
            w.f64(start)?;
            w.option(stop)?;
            w.option(tolerance)
        })?;
        self.settle()?;
        self.time = start;
        Ok(())
    }

    fn exit_initialization(&mut self) -> Result<(), FmiError> {
        self.call(Op::ExitInitialization, |_| Ok(()))?;
        self.settle()
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), FmiError> {
        self.call(Op::DoStep, |w| {
            w.f64(t)?;
            w.f64(h)
        })?;
        self.settle()?;
        self.time = t + h;
        Ok(())
    }

    fn set_real_input_derivatives(&mut self, refs: &[u32], rates: &[f64]) -> Result<(), FmiError> {
        self.queue(Op::SetRealRates, |w| {
            w.u32s(refs)?;
            w.f64s(rates)
        })
    }

    fn get_real(&mut self, refs: &[u32], values: &mut [f64]) -> Result<(), FmiError> {
        self.call(Op::GetReal, |w| w.u32s(refs))?;
        let v = self.read(Op::GetReal, |r| r.f64s())?;
        self.settle()?;
        copy_into(values, &v)
    }

    fn set_real(&mut self, refs: &[u32], values: &[f64]) -> Result<(), FmiError> {
        self.queue(Op::SetReal, |w| {
            w.u32s(refs)?;
            w.f64s(values)
        })
    }

    fn get_integer(&mut self, refs: &[u32], values: &mut [i32]) -> Result<(), FmiError> {
        self.call(Op::GetInteger, |w| w.u32s(refs))?;
        let v = self.read(Op::GetInteger, |r| r.i32s())?;
        self.settle()?;
        copy_into(values, &v)
    }

    fn set_integer(&mut self, refs: &[u32], values: &[i32]) -> Result<(), FmiError> {
        self.queue(Op::SetInteger, |w| {
            w.u32s(refs)?;
            w.i32s(values)
        })
    }

    fn get_boolean(&mut self, refs: &[u32], values: &mut [i32]) -> Result<(), FmiError> {
        self.call(Op::GetBoolean, |w| w.u32s(refs))?;
        let v = self.read(Op::GetBoolean, |r| r.i32s())?;
        self.settle()?;
        copy_into(values, &v)
    }

    fn set_boolean(&mut self, refs: &[u32], values: &[i32]) -> Result<(), FmiError> {
        self.queue(Op::SetBoolean, |w| {
            w.u32s(refs)?;
            w.i32s(values)
        })
    }

    fn take_log(&mut self) -> Vec<String> {
        if self.call(Op::TakeLog, |_| Ok(())).is_err() {
            return Vec::new();
        }
        let n = self.read(Op::TakeLog, |r| r.u32()).unwrap_or(0);
        let lines = (0..n)
            .map_while(|_| self.read(Op::TakeLog, |r| r.text()).ok())
            .collect();
        let _ = self.settle();
        lines
    }
}

fn copy_into<T: Copy>(into: &mut [T], from: &[T]) -> Result<(), FmiError> {
    if into.len() != from.len() {
        return Err(FmiError::Usage(format!(
            "the worker sent {} values for {}",
            from.len(),
            into.len()
        )));
    }
    into.copy_from_slice(from);
    Ok(())
}
