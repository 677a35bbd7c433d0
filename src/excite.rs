//! `fsid excite`: identification data from the emulator. The house runs on
//! its weather under the paper's hysteresis controller (3 kW on below 21
//! degC in the living room, off above 23, split by floor area) after a day of
//! warm-up, in `mpc`'s closed loop with the identification thermostat as its
//! controller. The thermostat acts at every internal step of the emulator (a
//! minute), as a real one would between the logger's samples; each sample
//! holds every zone temperature with seeded white noise and the mean heating
//! power of the interval that follows it (what an energy meter logs), in
//! fsid's column convention. `fsid emulator info`
//! describes the building.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Result};
use mpc::comfort::ComfortSchedule;
use mpc::controllers::thermostat::Thermostat;
use mpc::kpi::KpiCalculator;
use mpc::plant::Plant;
use mpc::price::Price;
use mpc::simulation::{Record, Simulation, SimulationSettings, Stop};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use weather::Weather;

use crate::args;
use crate::loaders::{check_covers, load_building, load_weather};
use crate::plant::PlantKind;

/// What `fsid excite` was asked to do: its command line (clap derives on
/// it directly), and what the demo and `fleet excite` fill in themselves.
#[derive(clap::Args)]
pub struct ExciteArgs {
    /// Day of the year of the first sample (1 = 1 January).
    #[arg(long = "start", default_value_t = 1.0, value_parser = args::day_of_year)]
    pub start_day: f64,
    /// Days of data.
    #[arg(long, default_value_t = 31.0, value_parser = args::positive)]
    pub days: f64,
    /// Seconds between samples.
    #[arg(long, default_value_t = mpc::settings::MpcSettings::default().step, value_parser = args::positive)]
    pub step: f64,
    /// Seed of the measurement noise.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Standard deviation of the measurement noise, degC.
    #[arg(long, default_value_t = 0.3, value_parser = args::non_negative)]
    pub noise: f64,
    /// Building file (TOML; default: the built-in nine-zone house).
    #[arg(long, value_name = "FILE")]
    pub building: Option<PathBuf>,
    /// The plant: `emulator`, `fmu:PATH.fmu`, `dymola` or `boptest:http://HOST:PORT/TESTCASE`, the last three with --plant-map (the heat split by its zone_areas, else equally).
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
    #[arg(long, default_value_t = 3000.0, value_parser = args::non_negative)]
    pub power: f64,
    /// Where to write: CSV, or Parquet for a name ending in .parquet.
    #[arg(short, long, default_value = "data.csv")]
    pub output: PathBuf,
    /// `--quiet`, a global flag: set from the top-level command line.
    #[arg(skip)]
    pub quiet: bool,
}

/// Warm-up before the first sample, s: the paper's one day.
const WARM_UP: f64 = 86_400.0;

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
    let start = (args.start_day - 1.0) * 86_400.0;
    check_covers(
        &weather,
        &args.weather,
        (start - WARM_UP, start + args.days * 86_400.0),
        args.weather_hold,
    )?;
    let plant = kind.make(&weather, start - WARM_UP, 20.0)?;
    let thermostat = Thermostat::identification(&kind.floor_areas()?, sensor)
        .band(args.band.0, args.band.1)
        .power(args.power);
    let sampling = Sampling::new(&args);
    let record = simulate(plant, thermostat, &kind, &sampling, args.quiet)?;
    let rows = sampling.samples(&record, &weather, names.len(), args.noise, args.seed);
    write(&args.output, &names, &rows)?;
    if !args.quiet {
        println!(
            "wrote {}: {} samples every {} s from day {}, {} zones, noise sigma {} degC (seed {})",
            args.output.display(),
            sampling.samples,
            args.step,
            args.start_day,
            names.len(),
            args.noise,
            args.seed
        );
    }
    Ok(())
}

/// The logger against the thermostat: a sample every `step`, the thermostat
/// every `substeps`-th of it (the emulator's internal step at most).
struct Sampling {
    /// Samples in the warm-up, not written.
    warm_up: usize,
    /// Samples written.
    samples: usize,
    /// Thermostat decisions per sample.
    substeps: usize,
    /// Between decisions, s.
    dt: f64,
}

impl Sampling {
    fn new(args: &ExciteArgs) -> Self {
        let substeps = (args.step / emulator::simulation::MAX_STEP).ceil() as usize;
        Self {
            warm_up: (WARM_UP / args.step).round() as usize,
            samples: (args.days * 86_400.0 / args.step).round() as usize,
            substeps,
            dt: args.step / substeps as f64,
        }
    }

    /// The thermostat's decisions from the warm-up's start to the end.
    fn decisions(&self) -> usize {
        (self.warm_up + self.samples) * self.substeps
    }

    /// The logger's rows from the loop's (one per decision, noise-free):
    /// time, Ta, Isol, each zone measured (seeded white noise, drawn for the
    /// warm-up's samples too), the mean heat of the interval, the truth.
    fn samples(
        &self,
        record: &Record,
        weather: &Weather,
        zones: usize,
        noise: f64,
        seed: u64,
    ) -> Vec<Vec<f64>> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let noise = Normal::new(0.0, noise).expect("a non-negative sigma");
        // The record's columns: time, the truth, its (noise-free) measurement, the heat.
        let (truth, heat) = (1..1 + zones, 1 + 2 * zones..1 + 3 * zones);
        let mut rows = Vec::with_capacity(self.samples);
        for (k, interval) in record.rows.chunks(self.substeps).enumerate() {
            let (t0, truth) = (interval[0][0], &interval[0][truth.clone()]);
            let measured: Vec<f64> = truth.iter().map(|t| t + noise.sample(&mut rng)).collect();
            if k < self.warm_up {
                continue;
            }
            let mut mean_heat = vec![0.0; zones];
            for row in interval {
                for (m, h) in mean_heat.iter_mut().zip(&row[heat.clone()]) {
                    *m += h / self.substeps as f64;
                }
            }
            let w = weather.at(t0);
            let values = [t0, w.dry_bulb, w.ghi].into_iter();
            rows.push(
                values
                    .chain(measured)
                    .chain(mean_heat)
                    .chain(truth.iter().copied())
                    .collect(),
            );
        }
        rows
    }
}

/// The closed loop of `mpc::Simulation` with the thermostat deciding at every
/// substep on the noise-free sensor (the logger adds its noise to its samples).
fn simulate(
    plant: Box<dyn Plant>,
    thermostat: Thermostat,
    kind: &PlantKind,
    sampling: &Sampling,
    quiet: bool,
) -> Result<Record> {
    let (outputs, _) = kind.signals()?;
    let zones = outputs
        .iter()
        .map(|o| o.trim_start_matches("T_").to_string());
    let kpis = KpiCalculator::new(
        ComfortSchedule::default(),
        Price::default(),
        kind.floor_area(),
        zones.collect(),
        sampling.dt,
    );
    let settings = SimulationSettings {
        end: plant.time() + sampling.decisions() as f64 * sampling.dt,
        step: sampling.dt,
        substep: sampling.dt,
        noise: 0.0,
        reading: sampling.dt,
        seed: 0,
    };
    let mut sim = Simulation::new(plant, thermostat, settings, kpis);
    let bar = crate::progress::bar(sampling.warm_up + sampling.samples, "simulating", quiet);
    let mut decisions = 0;
    let outcome = sim.run(&mut || {
        decisions += 1;
        if decisions % sampling.substeps == 0 {
            bar.inc(1);
        }
    });
    bar.finish_and_clear();
    if let Stop::Failed { error, .. } = outcome.stop {
        return Err(error.into());
    }
    Ok(outcome.record)
}

/// The samples as Parquet (as computed) or CSV, rounded as fsid has always
/// written them: Ta to 1 mK, Isol to 0.01 W/m2, temperatures to 0.1 mK, heat
/// to 0.01 W (far below the sensors' noise).
fn write(path: &Path, zones: &[String], rows: &[Vec<f64>]) -> Result<()> {
    let mut columns = vec!["time".to_string(), "Ta".into(), "Isol".into()];
    for prefix in ["T", "Q", "Ttrue"] {
        columns.extend(zones.iter().map(|z| format!("{prefix}_{z}")));
    }
    if crate::table::is_parquet(path) {
        return crate::table::write_numbers(path, &columns, rows);
    }
    let n = zones.len();
    let decimals = |j: usize| match j {
        0 => None,
        1 => Some(3),
        2 => Some(2),
        j if j < 3 + n => Some(4),
        j if j < 3 + 2 * n => Some(2),
        _ => Some(4),
    };
    let rounded: Vec<Vec<f64>> = rows
        .iter()
        .map(|r| {
            r.iter()
                .enumerate()
                .map(|(j, &v)| decimals(j).map_or(v, |d| round(v, d)))
                .collect()
        })
        .collect();
    crate::table::write_numbers(path, &columns, &rounded)
}

/// `v` to `decimals` places, as the decimal text says (`{:.4}` and parsed back).
fn round(v: f64, decimals: usize) -> f64 {
    format!("{v:.decimals$}").parse().unwrap_or(v)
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
