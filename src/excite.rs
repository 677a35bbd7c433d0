//! `fsid excite`: identification data from the emulator. The house runs on
//! its weather under the paper's hysteresis controller (3 kW on below 21
//! degC in the living room, off above 23, split by floor area) after a day of
//! warm-up. The thermostat acts at every internal step of the emulator (a
//! minute), as a real one would between the logger's samples; each sample
//! holds every zone temperature with seeded white noise and the mean heating
//! power of the interval that follows it (what an energy meter logs), in
//! fsid's column convention. `fsid emulator info`
//! describes the building.

use std::path::PathBuf;

use anyhow::{anyhow, bail, Result};
use emulator::Building;
use mpc::hysteresis::Hysteresis;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use weather::Weather;

use crate::modelfile::write_file_atomic;
use crate::plant::PlantKind;

/// The shipped defaults, built in so that `fsid excite` works from any folder.
pub const DEFAULT_BUILDING: &str = include_str!("../datasets/house.toml");
pub const DEFAULT_WEATHER: &str = include_str!("../datasets/weather/Uccle.TMY");

pub struct ExciteArgs {
    /// Day of the year the data starts (1 = 1 January).
    pub start_day: f64,
    pub days: f64,
    pub step: f64,
    pub seed: u64,
    pub noise: f64,
    pub building: Option<PathBuf>,
    /// `emulator` or `fmu:PATH.fmu`.
    pub plant: String,
    pub plant_map: Option<PathBuf>,
    pub weather: Option<PathBuf>,
    /// Hold the weather's last values past its end instead of refusing.
    pub weather_hold: bool,
    pub sensor: String,
    /// The thermostat's band, degC.
    pub band: (f64, f64),
    /// Its total power when on, W.
    pub power: f64,
    pub output: PathBuf,
    pub quiet: bool,
}

/// Warm-up before the first sample, s: the paper's one day.
const WARM_UP: f64 = 86_400.0;

pub fn load_building(path: &Option<PathBuf>) -> Result<Building> {
    Ok(match path {
        Some(p) => Building::read(p)?,
        None => Building::parse("datasets/house.toml (built in)", DEFAULT_BUILDING)?,
    })
}

pub fn load_weather(path: &Option<PathBuf>) -> Result<Weather> {
    let w = match path {
        Some(p) => Weather::read(p)?,
        None => Weather::parse(
            "datasets/weather/Uccle.TMY (built in)",
            "tmy",
            DEFAULT_WEATHER,
        )?,
    };
    if !(w.location.latitude.is_finite() && w.location.longitude.is_finite()) {
        bail!("the weather file has no location (a #LOCATION line): the sun cannot be placed");
    }
    Ok(w)
}

/// Refuse a weather file that stops before the run does: holding its last
/// value for the missing days would be made-up weather, so it takes
/// `--weather-hold` (`hold`), and then a warning says from when.
pub fn check_covers(
    weather: &Weather,
    path: &Option<PathBuf>,
    (from, to): (f64, f64),
    hold: bool,
) -> Result<()> {
    if let Some(t) = weather.first_uncovered(from, to) {
        let name = path
            .as_ref()
            .map_or("the weather".into(), |p| p.display().to_string());
        if hold {
            tracing::warn!(
                "{name}: no weather from t = {t} s on: its last values are held (--weather-hold)"
            );
            return Ok(());
        }
        bail!(
            "{name}: does not cover the run: no weather at t = {t} s (day {:.2}); the file runs from {} s to {} s, the run (warm-up included) from {from} s to {to} s (--weather-hold holds its last values)",
            t / 86_400.0 + 1.0,
            weather.time[0],
            weather.time[weather.time.len() - 1]
        );
    }
    Ok(())
}

pub fn run(args: ExciteArgs) -> Result<()> {
    let weather = load_weather(&args.weather)?;
    run_on(args, weather)
}

/// `run` on weather already read (`args.weather` names it in messages).
pub fn run_on(args: ExciteArgs, weather: Weather) -> Result<()> {
    if !(args.step > 0.0 && args.days > 0.0 && args.noise >= 0.0 && args.power >= 0.0) {
        bail!("--step and --days must be positive, --noise and --power not negative");
    }
    let kind = PlantKind::new(&args.plant, &args.plant_map, &args.building)?;
    let names = kind.zones()?;
    let sensor = names
        .iter()
        .position(|z| *z == args.sensor)
        .ok_or_else(|| {
            anyhow!(
                "--sensor {}: no such zone (zones: {})",
                args.sensor,
                names.join(", ")
            )
        })?;
    let areas = kind.floor_areas()?;
    let start = (args.start_day - 1.0) * 86_400.0;
    check_covers(
        &weather,
        &args.weather,
        (start - WARM_UP, start + args.days * 86_400.0),
        args.weather_hold,
    )?;
    let mut plant = kind.make(&weather, start - WARM_UP, 20.0)?;
    let mut controller = Hysteresis::new(&areas)
        .band(args.band.0, args.band.1)
        .power(args.power);
    let mut rng = ChaCha8Rng::seed_from_u64(args.seed);
    let noise = Normal::new(0.0, args.noise).expect("a non-negative sigma");
    let warm_steps = (WARM_UP / args.step).round() as usize;
    let steps = (args.days * 86_400.0 / args.step).round() as usize;
    let bar = crate::progress::bar(warm_steps + steps, "simulating", args.quiet);
    let mut csv = header(&names);
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let substeps = (args.step / emulator::simulation::MAX_STEP).ceil() as usize;
    let dt = args.step / substeps as f64;
    for k in 0..warm_steps + steps {
        let (t0, truth) = (plant.time(), plant.read()?);
        let measured: Vec<f64> = truth.iter().map(|t| t + noise.sample(&mut rng)).collect();
        let mut mean_heat = vec![0.0; names.len()];
        for _ in 0..substeps {
            let heat = controller.control(plant.read()?[sensor]);
            plant.advance(dt, &heat)?;
            for (m, h) in mean_heat.iter_mut().zip(&heat) {
                *m += h / substeps as f64;
            }
        }
        if k >= warm_steps {
            let w = weather.at(t0);
            row(
                &mut csv, t0, w.dry_bulb, w.ghi, &measured, &mean_heat, &truth,
            );
            let values = [t0, w.dry_bulb, w.ghi].into_iter();
            rows.push(
                values
                    .chain(measured)
                    .chain(mean_heat)
                    .chain(truth)
                    .collect(),
            );
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    if crate::table::is_parquet(&args.output) {
        let columns: Vec<String> = csv
            .lines()
            .next()
            .unwrap_or_default()
            .split(',')
            .map(String::from)
            .collect();
        crate::table::write_numbers(&args.output, &columns, &rows)?;
    } else {
        write_file_atomic(&args.output, csv.as_bytes())?;
    }
    if !args.quiet {
        println!(
            "wrote {}: {steps} samples every {} s from day {}, {} zones, noise sigma {} degC (seed {})",
            args.output.display(),
            args.step,
            args.start_day,
            names.len(),
            args.noise,
            args.seed
        );
    }
    Ok(())
}

fn header(zones: &[String]) -> String {
    let mut h = String::from("time,Ta,Isol");
    for prefix in ["T", "Q", "Ttrue"] {
        for z in zones {
            h += &format!(",{prefix}_{z}");
        }
    }
    h + "\n"
}

fn row(
    csv: &mut String,
    t: f64,
    ta: f64,
    isol: f64,
    measured: &[f64],
    heat: &[f64],
    truth: &[f64],
) {
    use std::fmt::Write;
    let _ = write!(csv, "{t},{ta:.3},{isol:.2}");
    for v in measured {
        let _ = write!(csv, ",{v:.4}");
    }
    for v in heat {
        let _ = write!(csv, ",{v:.2}");
    }
    for v in truth {
        let _ = write!(csv, ",{v:.4}");
    }
    csv.push('\n');
}

/// `fsid emulator info`: the zones, their floor areas, the UA value, the states.
pub fn info(building: &Option<PathBuf>) -> Result<()> {
    let b = load_building(building)?;
    let net = emulator::network::Network::build(&b);
    println!("{}", b.name);
    println!("{:<12} {:>10} {:>10}", "zone", "floor [m2]", "volume [m3]");
    for z in &b.zones {
        println!("{:<12} {:>10.1} {:>10.1}", z.name, z.floor_area, z.volume);
    }
    println!("floor area {:.1} m2, UA {:.1} W/K", b.floor_area(), net.ua);
    println!("{} states", net.n_states());
    Ok(())
}
