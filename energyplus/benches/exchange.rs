//! fsid's own cost per zone timestep of an EnergyPlus plant, apart from
//! EnergyPlus's: the small office (five zones) over two days of ten-minute
//! steps at a constant heat, in process and through a worker process (this
//! bench binary run as one). Per zone timestep: fsid's wall time, what
//! EnergyPlus itself took (the callbacks' clocks), fsid's time inside the
//! callbacks (the data exchange API calls, the answer's encoding), and the
//! exchange (the wall time less EnergyPlus's: the callbacks and the round
//! trip to the run's thread or process); and the CPU time of both sides
//! (thread CPU clocks: EnergyPlus's own, and the exchange's, what it ran
//! whatever the load made it wait). Run:
//! `cargo bench --workspace --bench exchange` (the tests' EnergyPlus in
//! target/eplus-venv, or FSID_ENERGYPLUS_LIB).

#[path = "../tests/common/mod.rs"]
mod common;

use std::path::Path;
use std::time::Instant;

use closed_loop::plant::Plant;
use fsid_energyplus::{EnergyPlusMap, EnergyPlusPlant, Isolation, Options};

fn main() {
    if std::env::args().any(|a| a == "--energyplus-worker") {
        fsid_energyplus::worker::serve_stdio().unwrap();
        return;
    }
    // The CPU times too (the worker inherits the variable).
    std::env::set_var(fsid_energyplus::run::CPU_TIMING_VAR, "1");
    if std::env::var_os(fsid_energyplus::library::LIBRARY_VAR).is_none() {
        std::env::set_var(fsid_energyplus::library::LIBRARY_VAR, common::library());
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let map = EnergyPlusMap::read(&root.join("datasets/energyplus/small_office.toml")).unwrap();
    let days: usize = std::env::var("FSID_BENCH_DAYS")
        .ok()
        .and_then(|d| d.parse().ok())
        .unwrap_or(2);
    let worker = Isolation::Worker {
        program: std::env::current_exe().unwrap(),
        args: vec!["--energyplus-worker".into()],
    };
    for (name, isolation) in [("worker", worker), ("in process", Isolation::InProcess)] {
        let dir = tempfile::tempdir().unwrap();
        let options = Options {
            start: 9.0 * 86_400.0,
            folder: dir.path().join("run"),
            setpoints: false,
            isolation,
        };
        let mut plant =
            EnergyPlusPlant::new(&common::small_office(), &common::chicago(), &map, &options)
                .unwrap();
        let heat = vec![2000.0; plant.inputs().len()];
        let t0 = Instant::now();
        for _ in 0..days * 144 {
            plant.advance(600.0, &heat).unwrap();
            plant.read().unwrap();
        }
        let total = t0.elapsed().as_secs_f64();
        let t = plant.timing();
        let each = |s: f64| 1e6 * s / t.steps as f64;
        println!(
            "{name:>10}: {} zone timesteps, per step: wall {:.0} us (loop {:.0} us), EnergyPlus {:.0} us, exchange {:.1} us (callbacks {:.1} us, round trip {:.1} us); CPU: EnergyPlus {:.0} us, exchange {:.1} us",
            t.steps,
            each(t.wall),
            each(total),
            each(t.energyplus),
            each(t.wall - t.energyplus),
            each(t.callbacks),
            each(t.wall - t.energyplus - t.callbacks),
            each(t.cpu_energyplus),
            each(t.cpu_exchange),
        );
    }
}
