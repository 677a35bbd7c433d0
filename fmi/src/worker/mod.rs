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

mod serve;
mod wire;

pub use serve::{serve, serve_stdio};

use std::io::{BufReader, BufWriter};
use std::path::Path;
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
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

/// The caller's side: a simulator in a worker process.
pub struct Remote {
    child: Child,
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
            .stderr(Stdio::inherit())
            .spawn()
            .map_err(|e| FmiError::File {
                file: file.clone(),
                message: format!("cannot start the FMU worker {} ({e})", program.display()),
            })?;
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
        let how = match status {
            Some(s) => describe_exit(s),
            None => "ended".to_string(),
        };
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
        while Instant::now() < deadline {
            if !matches!(self.child.try_wait(), Ok(None)) {
                return;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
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
