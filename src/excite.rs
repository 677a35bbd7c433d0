//! `fsid excite`: identification data from the emulator (or another plant).
//! The loop and the sampling live in `plants::excite` (shared with the
//! Python package's `fsid.excite`); this file keeps the command line: the
//! plant choice, the weather's coverage, the progress bar and the file.
//! `fsid emulator info` describes the building.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, Result};
use plants::excite::{excite, Excitation, ExciteSettings, House};
use weather::Weather;

use crate::loaders::{check_covers, load_building, load_weather};
use crate::plant::PlantKind;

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

impl ExciteArgs {
    fn settings(&self) -> ExciteSettings {
        ExciteSettings {
            start_day: self.start_day,
            days: self.days,
            step: self.step,
            seed: self.seed,
            noise: self.noise,
            band: self.band,
            power: self.power,
        }
    }
}

pub fn run(args: ExciteArgs) -> Result<()> {
    let weather = load_weather(&args.weather)?;
    run_on(args, weather)
}

/// `run` on weather already read (`args.weather` names it in messages).
pub fn run_on(args: ExciteArgs, weather: Weather) -> Result<()> {
    let settings = args.settings();
    settings.check()?;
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
    let span = settings.span();
    check_covers(&weather, &args.weather, span, args.weather_hold)?;
    let house = House {
        plant: kind.make(&weather, span.0, 20.0)?,
        zones: &names,
        floor_areas: &kind.floor_areas()?,
        sensor,
        weather: &weather,
    };
    let bar = crate::progress::bar(settings.samples_made(), "simulating", args.quiet);
    let made = excite(house, &settings, &mut || bar.inc(1));
    bar.finish_and_clear();
    let made = made?;
    write(&args.output, &made)?;
    if !args.quiet {
        println!(
            "wrote {}: {} samples every {} s from day {}, {} zones, noise sigma {} degC (seed {})",
            args.output.display(),
            made.rows.len(),
            args.step,
            args.start_day,
            names.len(),
            args.noise,
            args.seed
        );
    }
    Ok(())
}

/// The samples as Parquet (as computed) or CSV (rounded as fsid has always
/// written it: `Excitation::rounded`).
fn write(path: &Path, made: &Excitation) -> Result<()> {
    if crate::table::is_parquet(path) {
        return crate::table::write_numbers(path, &made.columns, &made.rows);
    }
    crate::table::write_numbers(path, &made.columns, &made.rounded())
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
