//! EnergyPlus in a worker process, so that a crash in it (a segmentation
//! fault, an abort in its C++) ends the worker and not fsid: fsid gets one
//! line and keeps the rows it had. The worker is any program that calls
//! [`serve_stdio`] (fsid runs itself as `fsid energyplus-worker`). The
//! protocol is private to one build: the [`Setup`] first, one JSON line;
//! then, each zone timestep, one frame each way, written by EnergyPlus's
//! own callback thread straight to the pipe (no thread between, no
//! polling): a step's inputs in (a count and little-endian f64s), its
//! [`Event`] out (a step as f64s, the rare others as JSON). A frame is one
//! `write` and, mostly, one `read`.

use std::io::{BufRead, BufReader, BufWriter, Read, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::sync::Arc;

use crate::library::Api;
use crate::run::{Cpu, Event, Exchange, Setup};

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
    serve(BufReader::new(std::io::stdin()), output)
}

/// Frame tags, fsid's side and the worker's.
const STEP: u8 = 1;
const JSON: u8 = 2;

/// `event` as one frame: a step as its tag, three counts and its f64s; any
/// other as its tag, a length and JSON.
fn encode(event: &Event, frame: &mut Vec<u8>) {
    frame.clear();
    match event {
        Event::Step {
            outputs,
            delivered,
            meters,
            seconds,
            callbacks,
            cpu,
        } => {
            frame.push(STEP);
            for n in [outputs.len(), delivered.len(), meters.len()] {
                frame.extend_from_slice(&(n as u32).to_le_bytes());
            }
            let values = outputs.iter().chain(delivered).chain(meters);
            let timing = [seconds, callbacks, &cpu.energyplus, &cpu.callbacks];
            for v in values.chain(timing) {
                frame.extend_from_slice(&v.to_le_bytes());
            }
        }
        other => {
            let text = serde_json::to_vec(other).expect("an event serialises");
            frame.push(JSON);
            frame.extend_from_slice(&(text.len() as u32).to_le_bytes());
            frame.extend_from_slice(&text);
        }
    }
}

fn read_u32(from: &mut impl Read) -> std::io::Result<u32> {
    let mut b = [0u8; 4];
    from.read_exact(&mut b)?;
    Ok(u32::from_le_bytes(b))
}

fn read_f64s(from: &mut impl Read, n: usize, buffer: &mut Vec<u8>) -> std::io::Result<Vec<f64>> {
    buffer.resize(8 * n, 0);
    from.read_exact(buffer)?;
    Ok(buffer
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect())
}

/// One frame of [`encode`]'s, read back.
fn decode(from: &mut impl Read, buffer: &mut Vec<u8>) -> std::io::Result<Event> {
    let mut tag = [0u8; 1];
    from.read_exact(&mut tag)?;
    match tag[0] {
        STEP => {
            let counts = [read_u32(from)?, read_u32(from)?, read_u32(from)?].map(|n| n as usize);
            let mut v = read_f64s(from, counts.iter().sum::<usize>() + 4, buffer)?;
            let cpu = Cpu {
                callbacks: v.pop().expect("counted"),
                energyplus: v.pop().expect("counted"),
            };
            let callbacks = v.pop().expect("counted");
            let seconds = v.pop().expect("counted");
            let meters = v.split_off(counts[0] + counts[1]);
            let delivered = v.split_off(counts[0]);
            Ok(Event::Step {
                outputs: v,
                delivered,
                meters,
                seconds,
                callbacks,
                cpu,
            })
        }
        JSON => {
            let n = read_u32(from)? as usize;
            buffer.resize(n, 0);
            from.read_exact(buffer)?;
            serde_json::from_slice(buffer).map_err(std::io::Error::other)
        }
        t => Err(std::io::Error::other(format!("frame tag {t}"))),
    }
}

/// The worker's pipes, used by EnergyPlus's callback thread itself.
struct Pipes<R, W> {
    input: R,
    output: W,
    frame: Vec<u8>,
}

impl<R: Read, W: Write> Exchange for Pipes<R, W> {
    fn send(&mut self, event: &Event) -> bool {
        encode(event, &mut self.frame);
        self.output.write_all(&self.frame).is_ok() && self.output.flush().is_ok()
    }

    fn inputs(&mut self) -> Option<Vec<f64>> {
        let n = read_u32(&mut self.input).ok()? as usize;
        read_f64s(&mut self.input, n, &mut self.frame).ok()
    }
}

/// Points this process's stderr at `file`.
fn stderr_to(file: &Path) -> std::io::Result<()> {
    use std::os::fd::AsRawFd;
    unsafe extern "C" {
        fn dup2(from: i32, to: i32) -> i32;
    }
    if let Some(dir) = file.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let f = std::fs::File::create(file)?;
    // SAFETY: dup2 takes two descriptor numbers and touches no memory; `f`
    // is open, and descriptor 2 becomes a copy of it (kept after `f` drops).
    if unsafe { dup2(f.as_raw_fd(), 2) } < 0 {
        return Err(std::io::Error::last_os_error());
    }
    Ok(())
}

/// Serves one run: its setup from `input`, then steps until `input` closes.
/// EnergyPlus runs on this thread, its callbacks reading `input` and
/// writing `output` themselves.
pub fn serve(
    mut input: impl BufRead + Send + 'static,
    output: impl Write + Send + 'static,
) -> std::io::Result<()> {
    let mut line = String::new();
    input.read_line(&mut line)?;
    let setup: Setup = serde_json::from_str(&line)
        .map_err(|e| std::io::Error::other(format!("a bad setup ({e})")))?;
    let mut pipes = Pipes {
        input,
        output,
        frame: Vec::new(),
    };
    // EnergyPlus writes its own last words ("Program terminated: ...") to
    // stderr, which would be a second line beside fsid's one: they go to
    // the run's folder with the rest of its output.
    if let Err(e) = stderr_to(&setup.folder.join("energyplus.stderr")) {
        pipes.send(&Event::Ended(format!(
            "{}: cannot write EnergyPlus's stderr there ({e})",
            setup.folder.display()
        )));
        return Ok(());
    }
    let api = match Api::load(&setup.library) {
        Ok(a) => Arc::new(a),
        Err(e) => {
            pipes.send(&Event::Ended(e.to_string()));
            return Ok(());
        }
    };
    crate::run::run(api, setup, Box::new(pipes));
    Ok(())
}

/// fsid's side: a run in a worker process.
pub struct Remote {
    child: Child,
    to: Option<BufWriter<ChildStdin>>,
    from: BufReader<ChildStdout>,
    frame: Vec<u8>,
    buffer: Vec<u8>,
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
            frame: Vec::new(),
            buffer: Vec::new(),
        };
        let mut text = serde_json::to_vec(setup).expect("a setup serialises");
        text.push(b'\n');
        let event = remote.exchange(&text, "its start")?;
        Ok((remote, event))
    }

    /// Sends `request` (already framed) and reads the answer.
    fn exchange(&mut self, request: &[u8], during: &str) -> Result<Event, String> {
        let to = self.to.as_mut().expect("a worker not yet dropped");
        let sent = to.write_all(request).and_then(|_| to.flush());
        match sent.and_then(|_| decode(&mut self.from, &mut self.buffer)) {
            Ok(Event::Ended(why)) => Err(why),
            Ok(e) => Ok(e),
            Err(e) if e.kind() == std::io::ErrorKind::Other => {
                Err(format!("EnergyPlus's worker answered nonsense ({e})"))
            }
            Err(_) => Err(self.died(during)),
        }
    }

    /// One zone timestep with `inputs`.
    pub fn step(&mut self, inputs: &[f64]) -> Result<Event, String> {
        self.frame.clear();
        self.frame
            .extend_from_slice(&(inputs.len() as u32).to_le_bytes());
        for v in inputs {
            self.frame.extend_from_slice(&v.to_le_bytes());
        }
        let frame = std::mem::take(&mut self.frame);
        let answer = self.exchange(&frame, "a step");
        self.frame = frame;
        answer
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A frame read back is the event written, a step's numbers bit for bit.
    #[test]
    fn frames_read_back_as_written() {
        let events = [
            Event::Step {
                outputs: vec![21.5, -0.1, f64::MIN_POSITIVE],
                delivered: vec![],
                meters: vec![3.6e6],
                seconds: 1e-3,
                callbacks: 2e-6,
                cpu: Cpu {
                    energyplus: 9e-4,
                    callbacks: 3e-6,
                },
            },
            Event::Ended("EnergyPlus: a severe error".into()),
            Event::Started {
                outputs: vec![19.0],
                timestep: 600.0,
                day_of_year: 10,
                day_of_week: 3,
            },
        ];
        let mut bytes = Vec::new();
        let mut frame = Vec::new();
        for e in &events {
            encode(e, &mut frame);
            bytes.extend_from_slice(&frame);
        }
        let mut from = &bytes[..];
        let mut buffer = Vec::new();
        for e in &events {
            assert_eq!(&decode(&mut from, &mut buffer).unwrap(), e);
        }
        assert!(decode(&mut from, &mut buffer).is_err(), "nothing left");
    }
}
