//! One simulated January of the default nine-zone house on the Uccle TMY,
//! 60 s internal steps, heaters switched hourly. Run:
//! `cargo bench -p fsid-emulator --bench month`.

use std::path::Path;
use std::time::Instant;

use emulator::{Building, Emulator};
use weather::Weather;

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let building = Building::read(&root.join("datasets/house.toml")).unwrap();
    let weather = Weather::read(&root.join("datasets/weather/Uccle.TMY")).unwrap();
    let mut times = Vec::new();
    let mut states = 0;
    let mut last = Vec::new();
    for _ in 0..5 {
        let mut e = Emulator::new(building.clone(), weather.clone(), 0.0, 20.0);
        states = e.network.n_states();
        let clock = Instant::now();
        for h in 0..(31 * 24) {
            let heat = vec![if h % 3 == 0 { 700.0 } else { 0.0 }; 9];
            e.advance(3600.0, &heat).unwrap();
        }
        times.push(clock.elapsed().as_secs_f64());
        last = e.zone_temperatures();
    }
    times.sort_by(f64::total_cmp);
    println!(
        "one month, {states} states, 60 s steps: median {:.3} s (of {times:.3?})",
        times[2]
    );
    // The month's end, to the last digit: a faster step must give it again (to rounding).
    println!("zone air temperatures at the end, degC: {last:.12?}");
}
