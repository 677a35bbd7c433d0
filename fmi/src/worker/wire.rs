//! The worker's wire: little-endian framing over pipes, and a pipe reader
//! that spins a bounded, adaptive time before it sleeps.

use std::io::{Read, Write};
use std::os::fd::AsRawFd;
use std::time::{Duration, Instant};

/// Little-endian framing: what is sent.
pub(crate) struct Out<W>(pub(crate) W);

/// Little-endian framing: what is received.
pub(crate) struct In<R>(pub(crate) R);

impl<W: Write> Out<W> {
    pub(crate) fn u8(&mut self, v: u8) -> std::io::Result<()> {
        self.0.write_all(&[v])
    }
    pub(crate) fn u32(&mut self, v: u32) -> std::io::Result<()> {
        self.0.write_all(&v.to_le_bytes())
    }
    pub(crate) fn f64(&mut self, v: f64) -> std::io::Result<()> {
        self.0.write_all(&v.to_le_bytes())
    }
    pub(crate) fn option(&mut self, v: Option<f64>) -> std::io::Result<()> {
        self.u8(v.is_some() as u8)?;
        self.f64(v.unwrap_or(0.0))
    }
    pub(crate) fn text(&mut self, s: &str) -> std::io::Result<()> {
        self.u32(s.len() as u32)?;
        self.0.write_all(s.as_bytes())
    }
    pub(crate) fn u32s(&mut self, v: &[u32]) -> std::io::Result<()> {
        self.u32(v.len() as u32)?;
        v.iter().try_for_each(|x| self.u32(*x))
    }
    pub(crate) fn f64s(&mut self, v: &[f64]) -> std::io::Result<()> {
        self.u32(v.len() as u32)?;
        v.iter().try_for_each(|x| self.f64(*x))
    }
    pub(crate) fn i32s(&mut self, v: &[i32]) -> std::io::Result<()> {
        self.u32(v.len() as u32)?;
        v.iter().try_for_each(|x| self.u32(*x as u32))
    }
    pub(crate) fn flush(&mut self) -> std::io::Result<()> {
        self.0.flush()
    }
}

impl<R: Read> In<R> {
    pub(crate) fn u8(&mut self) -> std::io::Result<u8> {
        let mut b = [0u8; 1];
        self.0.read_exact(&mut b)?;
        Ok(b[0])
    }
    pub(crate) fn u32(&mut self) -> std::io::Result<u32> {
        let mut b = [0u8; 4];
        self.0.read_exact(&mut b)?;
        Ok(u32::from_le_bytes(b))
    }
    pub(crate) fn f64(&mut self) -> std::io::Result<f64> {
        let mut b = [0u8; 8];
        self.0.read_exact(&mut b)?;
        Ok(f64::from_le_bytes(b))
    }
    pub(crate) fn option(&mut self) -> std::io::Result<Option<f64>> {
        let some = self.u8()? != 0;
        let v = self.f64()?;
        Ok(some.then_some(v))
    }
    pub(crate) fn text(&mut self) -> std::io::Result<String> {
        let n = self.u32()? as usize;
        let mut b = vec![0u8; n];
        self.0.read_exact(&mut b)?;
        Ok(String::from_utf8_lossy(&b).into_owned())
    }
    pub(crate) fn u32s(&mut self) -> std::io::Result<Vec<u32>> {
        let n = self.u32()? as usize;
        (0..n).map(|_| self.u32()).collect()
    }
    pub(crate) fn f64s(&mut self) -> std::io::Result<Vec<f64>> {
        let n = self.u32()? as usize;
        (0..n).map(|_| self.f64()).collect()
    }
    pub(crate) fn i32s(&mut self) -> std::io::Result<Vec<i32>> {
        let n = self.u32()? as usize;
        (0..n).map(|_| self.u32().map(|v| v as i32)).collect()
    }
}

/// The most a reader spins before it blocks. An answer usually comes within
/// microseconds, and a process put to sleep and woken again costs tens of
/// them (measured: 50 us per round trip through blocking pipes, 2 vCPUs);
/// but on a busy machine a spinning reader takes the core the other side
/// needs to answer.
const MAX_SPIN: Duration = Duration::from_micros(200);

/// The least a reader spins while answers come quickly: one average serves
/// waits of two kinds (a get answered in a microsecond or two, a step that
/// takes the FMU's own time), and twice that average fell short of a step,
/// so every step ended in a sleep and a wake-up.
const MIN_SPIN: Duration = Duration::from_micros(50);

/// A pipe's read end that spins for a bounded, adaptive time before it
/// blocks in poll(2). The budget is twice the typical wait (a moving
/// average), and nothing once that passes [`MAX_SPIN`]: on an idle machine
/// answers come in microseconds and are caught spinning; under load they
/// come late (the other side waits for a core), the average grows, and the
/// reader only blocks, leaving the cores to the work.
pub(crate) struct SpinRead<T: AsRawFd> {
    pipe: T,
    typical: Duration,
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
    pub(crate) fn new(pipe: T) -> std::io::Result<Self> {
        const F_GETFL: i32 = 3;
        const F_SETFL: i32 = 4;
        const O_NONBLOCK: i32 = 0o4000;
        let fd = pipe.as_raw_fd();
        // SAFETY: fcntl on a descriptor we own (held by `pipe`), with
        // commands that read and set its flags and touch no memory.
        let flags = unsafe { fcntl(fd, F_GETFL) };
        // SAFETY: as above.
        if flags < 0 || unsafe { fcntl(fd, F_SETFL, flags | O_NONBLOCK) } < 0 {
            return Err(std::io::Error::last_os_error());
        }
        Ok(Self {
            pipe,
            typical: Duration::from_micros(10),
        })
    }

    /// One non-blocking read: the bytes read, or None if none are there yet.
    fn try_read(&self, buf: &mut [u8]) -> std::io::Result<Option<usize>> {
        loop {
            // SAFETY: the descriptor is ours and open (held by `pipe`); the
            // kernel writes at most `buf.len()` bytes into `buf`.
            let n = unsafe { read(self.pipe.as_raw_fd(), buf.as_mut_ptr(), buf.len()) };
            if n >= 0 {
                return Ok(Some(n as usize));
            }
            let e = std::io::Error::last_os_error();
            match e.kind() {
                std::io::ErrorKind::WouldBlock => return Ok(None),
                std::io::ErrorKind::Interrupted => continue,
                _ => return Err(e),
            }
        }
    }

    /// Sleeps until the pipe has data (or is closed).
    fn block(&self) {
        const POLLIN: i16 = 1;
        let mut p = PollFd {
            fd: self.pipe.as_raw_fd(),
            events: POLLIN,
            revents: 0,
        };
        // SAFETY: one valid pollfd for a descriptor we own; poll writes only its revents.
        unsafe { poll(&mut p, 1, -1) };
    }
}

impl<T: AsRawFd> Read for SpinRead<T> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if let Some(n) = self.try_read(buf)? {
            return Ok(n);
        }
        let start = Instant::now();
        let budget = if self.typical < MAX_SPIN {
            (2 * self.typical).clamp(MIN_SPIN, MAX_SPIN)
        } else {
            Duration::ZERO
        };
        let n = loop {
            if start.elapsed() >= budget {
                self.block();
            } else {
                std::hint::spin_loop();
            }
            if let Some(n) = self.try_read(buf)? {
                break n;
            }
        };
        // One long wait (the other side's own work) counts as no more than
        // twice the bound, so that quick answers bring spinning back soon.
        self.typical = (3 * self.typical + start.elapsed().min(2 * MAX_SPIN)) / 4;
        Ok(n)
    }
}
