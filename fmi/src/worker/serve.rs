//! The worker's side: requests in, answers out, an in-process simulator behind.

use std::io::{BufReader, BufWriter, Read, Write};
use std::path::PathBuf;

use super::wire::{In, Out, SpinRead};
use super::{Op, OPS};
use crate::{FmiError, Fmu, Kind, Simulator};

/// Ends this process within a tenth of a second of its parent's death,
/// however the parent died (a SIGKILL runs none of its destructors) and
/// whatever this process is doing (an FMU that hangs never reads the
/// closed pipe). The parent changes when this process is re-parented.
fn watch_parent() {
    unsafe extern "C" {
        fn _exit(code: i32) -> !;
    }
    let parent = std::os::unix::process::parent_id();
    std::thread::spawn(move || loop {
        std::thread::sleep(std::time::Duration::from_millis(100));
        if std::os::unix::process::parent_id() != parent {
            // SAFETY: _exit ends the process at once, running no handlers
            // (the FMU's thread may hold any lock).
            unsafe { _exit(1) }
        }
    });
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
    Step(f64, f64),
    Init(f64, Option<f64>, Option<f64>),
    Get(Op, Vec<u32>),
    SetReals(Op, Vec<u32>, Vec<f64>),
    SetInts(Op, Vec<u32>, Vec<i32>),
}

impl Arguments {
    fn read<R: Read>(op: Op, from: &mut In<R>) -> std::io::Result<Self> {
        Ok(match op {
            Op::EnterInitialization => Arguments::Init(from.f64()?, from.option()?, from.option()?),
            Op::DoStep => Arguments::Step(from.f64()?, from.f64()?),
            Op::GetReal | Op::GetInteger | Op::GetBoolean => Arguments::Get(op, from.u32s()?),
            Op::SetReal | Op::SetRealRates => Arguments::SetReals(op, from.u32s()?, from.f64s()?),
            Op::SetInteger | Op::SetBoolean => Arguments::SetInts(op, from.u32s()?, from.i32s()?),
            _ => Arguments::None(op),
        })
    }

    fn apply(self, s: &mut dyn Simulator) -> Result<Values, FmiError> {
        let none = |r: Result<(), FmiError>| r.map(|_| Values::None);
        match self {
            Arguments::Init(start, stop, tol) => none(s.enter_initialization(start, stop, tol)),
            Arguments::Step(t, h) => none(s.do_step(t, h)),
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
            Arguments::SetReals(Op::SetReal, refs, v) => none(s.set_real(&refs, &v)),
            Arguments::SetReals(_, refs, v) => none(s.set_real_input_derivatives(&refs, &v)),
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
    watch_parent();
    std::io::stdout().flush()?;
    // SAFETY: dup takes a descriptor number and touches no memory.
    let answers = unsafe { dup(1) };
    // SAFETY: as for dup; descriptor 1 is replaced by a copy of stderr,
    // and std's stdout (flushed above) writes there from now on.
    if answers < 0 || unsafe { dup2(2, 1) } < 0 {
        return Err(std::io::Error::last_os_error());
    }
    // SAFETY: `answers` is a fresh descriptor (dup succeeded) that nothing
    // else owns: the File takes it over and closes it.
    let output = unsafe { std::fs::File::from_raw_fd(answers) };
    serve(SpinRead::new(std::io::stdin())?, output)
}
