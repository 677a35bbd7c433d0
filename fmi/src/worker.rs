//! FMUs in a worker process, so that an FMU that crashes (a segmentation
//! fault in its C code, an abort) ends the worker and not fsid: the caller
//! gets one line naming the signal and the call, and keeps what it had.
//!
//! [`Remote`] is the caller's side, a [`Simulator`] whose calls travel over
//! the worker's stdin and stdout; [`serve`] is the worker's side, a loop
//! over those calls in front of an in-process simulator. The worker is any
//! program that calls [`serve`] (fsid runs itself as `fsid fmu-worker`).
//! The protocol is private to one build: a request is an op byte and its
//! arguments, an answer a status byte and the values or an error's text,
//! all little-endian.

use std::io::{BufReader, BufWriter, Read, Write};
use std::os::fd::AsRawFd;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::time::{Duration, Instant};

use crate::{FmiError, Fmu, Kind, Simulator};

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[repr(u8)]
enum Op {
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
}

const OPS: [Op; 11] = [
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
];

impl Op {
    fn what(self) -> &'static str {
        match self {
            Op::Open => "instantiation",
            Op::EnterInitialization => "setup and initialization",
            Op::ExitInitialization => "fmi2ExitInitializationMode",
            Op::DoStep => "a step",
            Op::GetReal | Op::GetInteger | Op::GetBoolean => "a get",
            Op::SetReal | Op::SetInteger | Op::SetBoolean => "a set",
            Op::TakeLog => "reading its log",
        }
    }
}

/// Little-endian framing: what is sent.
struct Out<W>(W);

/// Little-endian framing: what is received.
struct In<R>(R);

impl<W: Write> Out<W> {
    fn u8(&mut self, v: u8) -> std::io::Result<()> {
        self.0.write_all(&[v])
    }
    fn u32(&mut self, v: u32) -> std::io::Result<()> {
        self.0.write_all(&v.to_le_bytes())
    }
    fn f64(&mut self, v: f64) -> std::io::Result<()> {
        self.0.write_all(&v.to_le_bytes())
    }
    fn option(&mut self, v: Option<f64>) -> std::io::Result<()> {
        self.u8(v.is_some() as u8)?;
        self.f64(v.unwrap_or(0.0))
    }
    fn text(&mut self, s: &str) -> std::io::Result<()> {
        self.u32(s.len() as u32)?;
        self.0.write_all(s.as_bytes())
    }
    fn u32s(&mut self, v: &[u32]) -> std::io::Result<()> {
        self.u32(v.len() as u32)?;
        v.iter().try_for_each(|x| self.u32(*x))
    }
    fn f64s(&mut self, v: &[f64]) -> std::io::Result<()> {
        self.u32(v.len() as u32)?;
        v.iter().try_for_each(|x| self.f64(*x))
    }
    fn i32s(&mut self, v: &[i32]) -> std::io::Result<()> {
        self.u32(v.len() as u32)?;
        v.iter().try_for_each(|x| self.u32(*x as u32))
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.0.flush()
    }
}

impl<R: Read> In<R> {
    fn u8(&mut self) -> std::io::Result<u8> {
        let mut b = [0u8; 1];
        self.0.read_exact(&mut b)?;
        Ok(b[0])
    }
    fn u32(&mut self) -> std::io::Result<u32> {
        let mut b = [0u8; 4];
        self.0.read_exact(&mut b)?;
        Ok(u32::from_le_bytes(b))
    }
    fn f64(&mut self) -> std::io::Result<f64> {
        let mut b = [0u8; 8];
        self.0.read_exact(&mut b)?;
        Ok(f64::from_le_bytes(b))
    }
    fn option(&mut self) -> std::io::Result<Option<f64>> {
        let some = self.u8()? != 0;
        let v = self.f64()?;
        Ok(some.then_some(v))
    }
    fn text(&mut self) -> std::io::Result<String> {
        let n = self.u32()? as usize;
        let mut b = vec![0u8; n];
        self.0.read_exact(&mut b)?;
        Ok(String::from_utf8_lossy(&b).into_owned())
    }
    fn u32s(&mut self) -> std::io::Result<Vec<u32>> {
        let n = self.u32()? as usize;
        (0..n).map(|_| self.u32()).collect()
    }
    fn f64s(&mut self) -> std::io::Result<Vec<f64>> {
        let n = self.u32()? as usize;
        (0..n).map(|_| self.f64()).collect()
    }
    fn i32s(&mut self) -> std::io::Result<Vec<i32>> {
        let n = self.u32()? as usize;
        (0..n).map(|_| self.u32().map(|v| v as i32)).collect()
    }
}

/// How long a reader polls before it sleeps: an answer usually comes within
/// microseconds, and a process put to sleep and woken again costs tens of
/// them (measured: 50 us per round trip through blocking pipes, 2 vCPUs).
const SPIN: Duration = Duration::from_micros(200);

/// A pipe's read end, read without sleeping for the first [`SPIN`], then in poll(2).
struct SpinRead<T: AsRawFd> {
    pipe: T,
}

#[repr(C)]
struct PollFd {
    fd: i32,
    events: i16,
    revents: i16,
}

unsafe extern "C" {
    fn fcntl(fd: i32, cmd: i32, ...) -> i32;
    fn read(fd: i32, buf: *mut u8, count: usize) -> isize;
    fn poll(fds: *mut PollFd, nfds: u64, timeout: i32) -> i32;
}

impl<T: AsRawFd> SpinRead<T> {
    fn new(pipe: T) -> std::io::Result<Self> {
        const F_GETFL: i32 = 3;
        const F_SETFL: i32 = 4;
        const O_NONBLOCK: i32 = 0o4000;
        let fd = pipe.as_raw_fd();
        let flags = unsafe { fcntl(fd, F_GETFL) };
        if flags < 0 || unsafe { fcntl(fd, F_SETFL, flags | O_NONBLOCK) } < 0 {
            return Err(std::io::Error::last_os_error());
        }
        Ok(Self { pipe })
    }
}

impl<T: AsRawFd> Read for SpinRead<T> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let fd = self.pipe.as_raw_fd();
        let start = Instant::now();
        loop {
            let n = unsafe { read(fd, buf.as_mut_ptr(), buf.len()) };
            if n >= 0 {
                return Ok(n as usize);
            }
            let e = std::io::Error::last_os_error();
            match e.kind() {
                std::io::ErrorKind::WouldBlock => {}
                std::io::ErrorKind::Interrupted => continue,
                _ => return Err(e),
            }
            if start.elapsed() < SPIN {
                std::hint::spin_loop();
                continue;
            }
            const POLLIN: i16 = 1;
            let mut p = PollFd {
                fd,
                events: POLLIN,
                revents: 0,
            };
            unsafe { poll(&mut p, 1, -1) };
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
            w.text(&fmu.folder().display().to_string())?;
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
        // Closing its stdin ends the worker's loop; it frees the FMU on the way out.
        drop(self.to.take());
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

    fn do_step(&mut self, h: f64) -> Result<(), FmiError> {
        self.call(Op::DoStep, |w| w.f64(h))?;
        self.settle()?;
        self.time += h;
        Ok(())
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

/// The worker's side: answers requests from `input` on `output` until
/// `input` closes. Nothing else may write to `output` (see [`serve_stdio`]).
pub fn serve(input: impl Read, output: impl Write) -> std::io::Result<()> {
    let (mut from, mut to) = (In(BufReader::new(input)), Out(BufWriter::new(output)));
    // The Fmu must outlive the simulator, which borrows its unpacked folder.
    let mut running: Option<(Box<dyn Simulator>, Fmu)> = None;
    loop {
        let op = match from.u8() {
            Ok(op) => op,
            Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => return Ok(()),
            Err(e) => return Err(e),
        };
        let Some(&op) = OPS.iter().find(|o| **o as u8 == op) else {
            return Err(std::io::Error::other(format!("unknown request {op}")));
        };
        let result = answer(op, &mut from, &mut running)?;
        match result {
            Ok(values) => {
                to.u8(0)?;
                values.write(&mut to)?;
            }
            Err(e) => {
                to.u8(1)?;
                to.text(&e.to_string())?;
            }
        }
        to.flush()?;
    }
}

/// What an answer carries besides its status.
enum Values {
    None,
    Reals(Vec<f64>),
    Integers(Vec<i32>),
    Log(Vec<String>),
}

impl Values {
    fn write<W: Write>(&self, to: &mut Out<W>) -> std::io::Result<()> {
        match self {
            Values::None => Ok(()),
            Values::Reals(v) => to.f64s(v),
            Values::Integers(v) => to.i32s(v),
            Values::Log(lines) => {
                to.u32(lines.len() as u32)?;
                lines.iter().try_for_each(|l| to.text(l))
            }
        }
    }
}

fn answer<R: Read>(
    op: Op,
    from: &mut In<R>,
    running: &mut Option<(Box<dyn Simulator>, Fmu)>,
) -> std::io::Result<Result<Values, FmiError>> {
    if op == Op::Open {
        let path = PathBuf::from(from.text()?);
        let folder = PathBuf::from(from.text()?);
        let kind = match from.u8()? {
            1 => Some(Kind::ModelExchange),
            2 => Some(Kind::CoSimulation),
            _ => None,
        };
        let name = from.text()?;
        let opened = Fmu::unpacked(&path, &folder)
            .and_then(|fmu| crate::instantiate(&fmu, kind, &name).map(|s| (s, fmu)));
        return Ok(opened.map(|r| {
            *running = Some(r);
            Values::None
        }));
    }
    // Read the arguments before looking at the state, to stay in step.
    let args = Arguments::read(op, from)?;
    let Some((s, _)) = running.as_mut() else {
        return Ok(Err(FmiError::Usage("no FMU is open in the worker".into())));
    };
    Ok(args.apply(s.as_mut()))
}

enum Arguments {
    None(Op),
    Step(f64),
    Init(f64, Option<f64>, Option<f64>),
    Get(Op, Vec<u32>),
    SetReals(Vec<u32>, Vec<f64>),
    SetInts(Op, Vec<u32>, Vec<i32>),
}

impl Arguments {
    fn read<R: Read>(op: Op, from: &mut In<R>) -> std::io::Result<Self> {
        Ok(match op {
            Op::EnterInitialization => Arguments::Init(from.f64()?, from.option()?, from.option()?),
            Op::DoStep => Arguments::Step(from.f64()?),
            Op::GetReal | Op::GetInteger | Op::GetBoolean => Arguments::Get(op, from.u32s()?),
            Op::SetReal => Arguments::SetReals(from.u32s()?, from.f64s()?),
            Op::SetInteger | Op::SetBoolean => Arguments::SetInts(op, from.u32s()?, from.i32s()?),
            _ => Arguments::None(op),
        })
    }

    fn apply(self, s: &mut dyn Simulator) -> Result<Values, FmiError> {
        let none = |r: Result<(), FmiError>| r.map(|_| Values::None);
        match self {
            Arguments::Init(start, stop, tol) => none(s.enter_initialization(start, stop, tol)),
            Arguments::Step(h) => none(s.do_step(h)),
            Arguments::Get(Op::GetReal, refs) => {
                let mut v = vec![0.0; refs.len()];
                s.get_real(&refs, &mut v).map(|_| Values::Reals(v))
            }
            Arguments::Get(op, refs) => {
                let mut v = vec![0; refs.len()];
                if op == Op::GetInteger {
                    s.get_integer(&refs, &mut v)
                } else {
                    s.get_boolean(&refs, &mut v)
                }
                .map(|_| Values::Integers(v))
            }
            Arguments::SetReals(refs, v) => none(s.set_real(&refs, &v)),
            Arguments::SetInts(op, refs, v) => none(if op == Op::SetInteger {
                s.set_integer(&refs, &v)
            } else {
                s.set_boolean(&refs, &v)
            }),
            Arguments::None(Op::ExitInitialization) => none(s.exit_initialization()),
            Arguments::None(_) => Ok(Values::Log(s.take_log())),
        }
    }
}

/// [`serve`] on this process's stdin and stdout, with stdout first moved
/// aside: FMUs print to stdout, which would corrupt the answers, so the
/// answers go to a copy of the original descriptor and descriptor 1 is
/// pointed at stderr.
pub fn serve_stdio() -> std::io::Result<()> {
    use std::os::fd::FromRawFd;
    unsafe extern "C" {
        fn dup(fd: i32) -> i32;
        fn dup2(from: i32, to: i32) -> i32;
    }
    std::io::stdout().flush()?;
    let answers = unsafe { dup(1) };
    if answers < 0 || unsafe { dup2(2, 1) } < 0 {
        return Err(std::io::Error::last_os_error());
    }
    let output = unsafe { std::fs::File::from_raw_fd(answers) };
    serve(SpinRead::new(std::io::stdin())?, output)
}
