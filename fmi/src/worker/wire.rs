//! The worker's wire: little-endian framing over pipes, and a pipe reader
//! that polls before it sleeps.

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

/// How long a reader polls before it sleeps: an answer usually comes within
/// microseconds, and a process put to sleep and woken again costs tens of
/// them (measured: 50 us per round trip through blocking pipes, 2 vCPUs).
const SPIN: Duration = Duration::from_micros(200);

/// A pipe's read end, read without sleeping for the first [`SPIN`], then in poll(2).
pub(crate) struct SpinRead<T: AsRawFd> {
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
    pub(crate) fn new(pipe: T) -> std::io::Result<Self> {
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
