//! The importer's own cost per co-simulation step: the emulator FMU driven
//! through `fmi` (set the nine heat inputs, `fmi2DoStep`, get the nine
//! temperatures) against the same emulator called directly, over one day
//! of 60 s steps; and the value exchange alone (set and get, no step); in
//! process and through a worker process (this bench binary run as one),
//! with the CPU time both processes spent per step (a worker that spins
//! burns it). Run: `cargo bench -p fsid-emulator-fmu --bench overhead`; under
//! load, with another process keeping both cores busy meanwhile.

use std::path::Path;
use std::time::Instant;

use emulator::{Building, Emulator};
use fmi::{Fmu, Isolation};
use weather::Weather;

fn main() {
    if std::env::args().any(|a| a == "--fmu-worker") {
        fmi::worker::serve_stdio().unwrap();
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap();
    let so = [
        deps.join("libfsid_emulator.so"),
        deps.parent().unwrap().join("libfsid_emulator.so"),
    ]
    .into_iter()
    .find(|p| p.is_file())
    .expect("libfsid_emulator.so");
    let toml = std::fs::read_to_string(root.join("datasets/house.toml")).unwrap();
    let tmy = std::fs::read(root.join("datasets/weather/Uccle.TMY")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("house.fmu");
    fsid_emulator::package(&so, &toml, ("TMY", &tmy), &path).unwrap();
    let fmu = Fmu::open(&path).unwrap();
    let steps = 1440;
    let worker = Isolation::Worker {
        program: exe.clone(),
        args: vec!["--fmu-worker".into()],
    };
    for (label, isolation) in [
        ("in process", Isolation::InProcess),
        ("in a worker process", worker),
    ] {
        let (via, direct, exchange, cpu) = measure(&fmu, &isolation, &root, steps);
        println!(
            "{label}: per 60 s step, median of 5 days: through the FMU {:.1} us, direct {:.1} us, difference {:.1} us; set 9 + get 9 values alone {:.2} us; CPU of both processes through the FMU {:.1} us",
            via, direct, via - direct, exchange, cpu
        );
    }
}

/// CPU seconds so far of this process and its waited-for children.
fn cpu_seconds() -> f64 {
    #[repr(C)]
    struct Rusage {
        utime: [i64; 2],
        stime: [i64; 2],
        rest: [i64; 14],
    }
    unsafe extern "C" {
        fn getrusage(who: i32, usage: *mut Rusage) -> i32;
    }
    let mut total = 0.0;
    // RUSAGE_SELF, RUSAGE_CHILDREN.
    for who in [0, -1] {
        let mut u = Rusage {
            utime: [0; 2],
            stime: [0; 2],
            rest: [0; 14],
        };
        // SAFETY: getrusage writes one struct rusage (Linux x86-64 layout
        // above: two timevals and fourteen longs) into `u`.
        unsafe { getrusage(who, &mut u) };
        let s = |t: [i64; 2]| t[0] as f64 + t[1] as f64 * 1e-6;
        total += s(u.utime) + s(u.stime);
    }
    total
}

/// Medians over 5 days of (through the FMU, direct, exchange alone, CPU of
/// both processes through the FMU), in us per step.
fn measure(fmu: &Fmu, isolation: &Isolation, root: &Path, steps: usize) -> (f64, f64, f64, f64) {
    let inputs: Vec<u32> = (0..9).collect();
    let outputs: Vec<u32> = (0..9).map(|i| fsid_emulator::OUTPUT_BASE + i).collect();
    let heat = |k: usize| vec![if k % 7 < 3 { 1000.0 } else { 0.0 }; 9];
    let (mut via, mut direct, mut exchange, mut cpu) = (vec![], vec![], vec![], vec![]);
    for _ in 0..5 {
        let start = |cs: &mut Box<dyn fmi::Simulator>| {
            cs.enter_initialization(864_000.0, None, None).unwrap();
            cs.exit_initialization().unwrap();
        };
        let cpu_start = cpu_seconds();
        let mut cs = fmi::start(fmu, None, "bench", isolation).unwrap();
        start(&mut cs);
        let mut y = vec![0.0; 9];
        let clock = Instant::now();
        for k in 0..steps {
            cs.set_real(&inputs, &heat(k)).unwrap();
            cs.do_step(864_000.0 + k as f64 * 60.0, 60.0).unwrap();
            cs.get_real(&outputs, &mut y).unwrap();
        }
        via.push(clock.elapsed().as_secs_f64() / steps as f64 * 1e6);
        // The worker's CPU time counts once it is waited for (its Drop).
        drop(cs);
        cpu.push((cpu_seconds() - cpu_start) / steps as f64 * 1e6);
        let mut cs = fmi::start(fmu, None, "bench", isolation).unwrap();
        start(&mut cs);
        let clock = Instant::now();
        for k in 0..steps {
            cs.set_real(&inputs, &heat(k)).unwrap();
            cs.get_real(&outputs, &mut y).unwrap();
        }
        exchange.push(clock.elapsed().as_secs_f64() / steps as f64 * 1e6);

        let building = Building::read(&root.join("datasets/house.toml")).unwrap();
        let weather = Weather::read(&root.join("datasets/weather/Uccle.TMY")).unwrap();
        let mut e = Emulator::new(building, weather, 864_000.0, 20.0);
        let clock = Instant::now();
        for k in 0..steps {
            e.advance(60.0, &heat(k)).unwrap();
            std::hint::black_box(e.zone_temperatures());
        }
        direct.push(clock.elapsed().as_secs_f64() / steps as f64 * 1e6);
    }
    for v in [&mut via, &mut direct, &mut exchange, &mut cpu] {
        v.sort_by(f64::total_cmp);
    }
    (via[2], direct[2], exchange[2], cpu[2])
}
