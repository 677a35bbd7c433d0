//! The importer's own cost per co-simulation step: the emulator FMU driven
//! through `fmi` (set the nine heat inputs, `fmi2DoStep`, get the nine
//! temperatures) against the same emulator called directly, over one day
//! of 60 s steps; and the value exchange alone (set and get, no step); in
//! process and through a worker process (this bench binary run as one).
//! Run: `cargo bench -p emulator-fmu --bench overhead`.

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
        let (via, direct, exchange) = measure(&fmu, &isolation, &root, steps);
        println!(
            "{label}: per 60 s step, median of 5 days: through the FMU {:.1} us, direct {:.1} us, difference {:.1} us; set 9 + get 9 values alone {:.2} us",
            via, direct, via - direct, exchange
        );
    }
}

/// Medians over 5 days of (through the FMU, direct, exchange alone), in us per step.
fn measure(fmu: &Fmu, isolation: &Isolation, root: &Path, steps: usize) -> (f64, f64, f64) {
    let inputs: Vec<u32> = (0..9).collect();
    let outputs: Vec<u32> = (0..9).map(|i| fsid_emulator::OUTPUT_BASE + i).collect();
    let heat = |k: usize| vec![if k % 7 < 3 { 1000.0 } else { 0.0 }; 9];
    let (mut via, mut direct, mut exchange) = (vec![], vec![], vec![]);
    for _ in 0..5 {
        let mut cs = fmi::start(fmu, None, "bench", isolation).unwrap();
        cs.enter_initialization(864_000.0, None, None).unwrap();
        cs.exit_initialization().unwrap();
        let mut y = vec![0.0; 9];
        let clock = Instant::now();
        for k in 0..steps {
            cs.set_real(&inputs, &heat(k)).unwrap();
            cs.do_step(864_000.0 + k as f64 * 60.0, 60.0).unwrap();
            cs.get_real(&outputs, &mut y).unwrap();
        }
        via.push(clock.elapsed().as_secs_f64() / steps as f64 * 1e6);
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
    for v in [&mut via, &mut direct, &mut exchange] {
        v.sort_by(f64::total_cmp);
    }
    (via[2], direct[2], exchange[2])
}
