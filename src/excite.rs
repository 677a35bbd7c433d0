//! `fsid excite`: identification data from the emulator (or another plant).
//! The loop and the sampling live in `plants::excite` (shared with the
//! Python package's `fsid.excite`); this file keeps the command line: the
//! plant choice, the weather's coverage, the progress bar and the file.
//! `fsid emulator info` describes the building.

use fsid_base::signals::Kind;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, Result};
use plants::excite::{excite, Excitation, ExciteSettings, House};
use weather::Weather;

use crate::args;
use crate::loaders::{check_covers, load_building, load_weather};
use crate::plant::PlantKind;

/// What `fsid excite` was asked to do: its command line (clap derives on
/// it directly), and what the demo and `fleet excite` fill in themselves.
#[derive(clap::Args)]
pub struct ExciteArgs {
    /// Day of the year of the first sample (1 = 1 January).
    #[arg(long = "start", default_value_t = ExciteSettings::default().start_day, value_parser = args::day_of_year)]
    pub start_day: f64,
    /// Days of data.
    #[arg(long, default_value_t = ExciteSettings::default().days, value_parser = args::positive)]
    pub days: f64,
    /// Seconds between samples.
    #[arg(long, default_value_t = ExciteSettings::default().step, value_parser = args::positive)]
    pub step: f64,
    /// Seed of the measurement noise.
    #[arg(long, default_value_t = ExciteSettings::default().seed)]
    pub seed: u64,
    /// Standard deviation of the measurement noise, degC.
    #[arg(long, default_value_t = ExciteSettings::default().noise, value_parser = args::non_negative)]
    pub noise: f64,
    /// Building file (TOML; default: the built-in nine-zone house).
    #[arg(long, value_name = "FILE")]
    pub building: Option<PathBuf>,
    /// The plant: `emulator`, `fmu:PATH.fmu`, `dymola`, `boptest:http://HOST:PORT/TESTCASE` or `energyplus:MODEL.idf` (with --weather FILE.epw), all but the first with --plant-map (the heat split by its zone_areas, else equally).
    #[arg(long, default_value = "emulator", value_parser = args::plant)]
    pub plant: String,
    /// For an FMU plant: which FMU variable is each T_<zone> and Q_<zone> (TOML, as for deploy-mpc).
    #[arg(long, value_name = "MAP.toml")]
    pub plant_map: Option<PathBuf>,
    /// Weather file: .mos, .TMY, .epw, TMY3 .csv or plain .csv (default: the built-in Uccle TMY).
    #[arg(long, value_name = "FILE")]
    pub weather: Option<PathBuf>,
    /// Run on when the weather file ends before the run does, holding its last values (refused otherwise).
    #[arg(long)]
    pub weather_hold: bool,
    /// The zone whose temperature the thermostat reads.
    #[arg(long, default_value = "living")]
    pub sensor: String,
    /// The thermostat's band LOW..HIGH, degC: on below LOW, off above HIGH.
    #[arg(long, default_value = "21..23", value_name = "LOW..HIGH", value_parser = args::band)]
    pub band: (f64, f64),
    /// The thermostat's total heating power when on, W (split by floor area).
    #[arg(long, default_value_t = ExciteSettings::default().power, value_parser = args::non_negative)]
    pub power: f64,
    /// Where to write: CSV, or Parquet for a name ending in .parquet.
    #[arg(short, long, default_value = "data.csv")]
    pub output: PathBuf,
    /// `--quiet`, a global flag: set from the top-level command line.
    #[arg(skip)]
    pub quiet: bool,
}

impl ExciteArgs {
    pub fn settings(&self) -> ExciteSettings {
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
    let made = make(&args, weather)?;
    write(&args.output, &made)?;
    if !args.quiet {
        println!(
            "wrote {}: {} samples every {} s from day {}, {} zones, noise sigma {} degC (seed {})",
            args.output.display(),
            made.rows.len(),
            args.step,
            args.start_day,
            made.columns
                .iter()
                .filter(|c| Kind::Temperature.zone(c).is_some())
                .count(),
            args.noise,
            args.seed
        );
    }
    Ok(())
}

/// The samples `args` ask for, on `weather`. (No `Qg_<zone>` column here:
/// a model fitted with one takes the gains as an input that deploy-mpc has
/// no forecast of; `fleet excite` adds them for identification alone.)
pub fn make(args: &ExciteArgs, weather: Weather) -> Result<Excitation> {
    let settings = args.settings();
    settings.validate().map_err(|e| crate::args::setting(&e))?;
    let mut kind = PlantKind::new(&args.plant, &args.plant_map, &args.building)?;
    kind.energyplus_files(&args.weather, crate::plant::runs_beside(&args.output))?;
    kind.check_step(args.step, "--step")?;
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
    Ok(made?)
}

/// The samples as Parquet (as computed) or CSV (rounded as fsid has always
/// written it: `Excitation::rounded`).
pub fn write(path: &Path, made: &Excitation) -> Result<()> {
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
