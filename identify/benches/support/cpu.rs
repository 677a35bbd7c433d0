//! The CPU time of the bench process, the figure a loaded machine distorts
//! least; shared by the identify benches.

use std::time::Duration;

#[repr(C)]
struct Rusage {
    utime: [i64; 2],
    stime: [i64; 2],
    rest: [i64; 14],
}

extern "C" {
    fn getrusage(who: i32, usage: *mut Rusage) -> i32;
}

/// User plus system time of this process so far.
pub fn cpu_time() -> Duration {
    let mut r = Rusage {
        utime: [0; 2],
        stime: [0; 2],
        rest: [0; 14],
    };
    // SAFETY: getrusage(RUSAGE_SELF = 0) fills the struct it is given, which
    // has the layout of Linux's `struct rusage` on 64-bit targets.
    unsafe { getrusage(0, &mut r) };
    let t = |tv: [i64; 2]| Duration::new(tv[0] as u64, tv[1] as u32 * 1000);
    t(r.utime) + t(r.stime)
}
