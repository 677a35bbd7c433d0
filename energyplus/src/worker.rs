//! EnergyPlus in a worker process, so that a crash in it (a segmentation
//! fault, an abort in its C++) ends the worker and not fsid: fsid gets one
//! line and keeps the rows it had. The worker is any program that calls
//! [`serve_stdio`] (fsid runs itself as `fsid energyplus-worker`). The
//! protocol is private to one build: one JSON line each way, the [`Setup`]
//! first, then a step's inputs in and its [`Event`] out.

use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::sync::Arc;

use crate::library::Api;
use crate::run::{Event, Session, Setup};

/// The worker's side: serves one run on stdin and stdout. stdout carries
/// answers only: what EnergyPlus prints there (its "Program terminated"
/// line, console output off) goes nowhere, its messages are in eplusout.err.
pub fn serve_stdio() -> std::io::Result<()> {
    use std::os::fd::{AsRawFd, FromRawFd};
    unsafe extern "C" {
        fn dup(fd: i32) -> i32;
        fn dup2(from: i32, to: i32) -> i32;
    }
    std::io::stdout().flush()?;
    // SAFETY: dup takes a descriptor number and touches no memory.
    let answers = unsafe { dup(1) };
    let null = std::fs::OpenOptions::new().write(true).open("/dev/null")?;
    // SAFETY: as for dup; descriptor 1 becomes a copy of /dev/null's.
    if answers < 0 || unsafe { dup2(null.as_raw_fd(), 1) } < 0 {
        return Err(std::io::Error::last_os_error());
    }
    // SAFETY: `answers` is a fresh descriptor nothing else owns.
    let output = unsafe { std::fs::File::from_raw_fd(answers) };
    serve(BufReader::new(std::io::stdin()), BufWriter::new(output))
}

fn send(out: &mut impl Write, event: &Event) -> std::io::Result<()> {
    serde_json::to_writer(&mut *out, event)?;
    out.write_all(b"\n")?;
    out.flush()
}

/// Serves one run: its setup from `input`, then steps until `input` closes.
pub fn serve(mut input: impl BufRead, mut output: impl Write) -> std::io::Result<()> {
    let mut line = String::new();
    input.read_line(&mut line)?;
    let setup: Setup = serde_json::from_str(&line)
        .map_err(|e| std::io::Error::other(format!("a bad setup ({e})")))?;
    let api = match Api::load(&setup.library) {
        Ok(a) => Arc::new(a),
        Err(e) => return send(&mut output, &Event::Ended(e.to_string())),
    };
    let mut session = match Session::start(api, setup) {
        Ok((s, started)) => {
            send(&mut output, &started)?;
            s
        }
        Err(why) => return send(&mut output, &Event::Ended(why)),
    };
    loop {
        line.clear();
        if input.read_line(&mut line)? == 0 {
            return Ok(());
        }
        let inputs: Vec<f64> = serde_json::from_str(&line)
            .map_err(|e| std::io::Error::other(format!("bad inputs ({e})")))?;
        let event = session.step(inputs).unwrap_or_else(Event::Ended);
        send(&mut output, &event)?;
        if matches!(event, Event::Ended(_)) {
            return Ok(());
        }
    }
}

/// fsid's side: a run in a worker process.
pub struct Remote {
    child: Child,
    to: Option<BufWriter<ChildStdin>>,
    from: BufReader<ChildStdout>,
    line: String,
}

impl Remote {
    /// Starts `program args...` as the worker, hands it `setup` and waits for
    /// the end of EnergyPlus's warm-up.
    pub fn start(program: &Path, args: &[String], setup: &Setup) -> Result<(Self, Event), String> {
        let mut child = Command::new(program)
            .args(args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .map_err(|e| {
                format!(
                    "cannot start EnergyPlus's worker {} ({e})",
                    program.display()
                )
            })?;
        let to = BufWriter::new(child.stdin.take().expect("piped stdin"));
        let from = BufReader::new(child.stdout.take().expect("piped stdout"));
        let mut remote = Self {
            child,
            to: Some(to),
            from,
            line: String::new(),
        };
        let text = serde_json::to_string(setup).expect("a setup serialises");
        let event = remote.exchange(&text, "its start")?;
        Ok((remote, event))
    }

    fn exchange(&mut self, request: &str, during: &str) -> Result<Event, String> {
        let to = self.to.as_mut().expect("a worker not yet dropped");
        let sent = to
            .write_all(request.as_bytes())
            .and_then(|_| to.write_all(b"\n"))
            .and_then(|_| to.flush());
        self.line.clear();
        let read = sent.and_then(|_| self.from.read_line(&mut self.line));
        match read {
            Ok(n) if n > 0 => match serde_json::from_str(&self.line) {
                Ok(Event::Ended(why)) => Err(why),
                Ok(e) => Ok(e),
                Err(e) => Err(format!("EnergyPlus's worker answered nonsense ({e})")),
            },
            _ => Err(self.died(during)),
        }
    }

    /// One zone timestep with `inputs`.
    pub fn step(&mut self, inputs: &[f64]) -> Result<Event, String> {
        let text = serde_json::to_string(inputs).expect("numbers serialise");
        self.exchange(&text, "a step")
    }

    fn died(&mut self, during: &str) -> String {
        let how = match self.child.wait() {
            Ok(s) => describe_exit(s),
            Err(_) => "ended".into(),
        };
        format!("EnergyPlus crashed during {during} (its worker process {how})")
    }
}

fn describe_exit(status: std::process::ExitStatus) -> String {
    use std::os::unix::process::ExitStatusExt;
    match (status.code(), status.signal()) {
        (Some(code), _) => format!("exited with status {code}"),
        (None, Some(signal)) => {
            let name = match signal {
                6 => " (SIGABRT, an abort)",
                9 => " (SIGKILL, killed)",
                11 => " (SIGSEGV, a segmentation fault)",
                _ => "",
            };
            format!("died of signal {signal}{name}")
        }
        _ => "ended".into(),
    }
}

impl Drop for Remote {
    /// Closing its stdin stops EnergyPlus and ends the worker; one that
    /// hangs on its way out is killed.
    fn drop(&mut self) {
        drop(self.to.take());
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
        while std::time::Instant::now() < deadline {
            if !matches!(self.child.try_wait(), Ok(None)) {
                return;
            }
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
