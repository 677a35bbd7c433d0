//! Identification data from a plant, as `fsid excite` and `fsid.excite`
//! make it (moved here from the binary's `src/excite.rs`, which keeps the
//! command line, the plant choice and the file writing). The house runs on
//! its weather under the paper's hysteresis controller (on below the band's
//! low end in the sensor's zone, off above its high end, the power split by
//! floor area) after a day of warm-up, in `fsid-loop`'s closed loop with the
//! identification thermostat as its controller. The thermostat acts at every
//! internal step of the emulator (a minute), as a real one would between the
//! logger's samples; each sample holds every zone temperature with seeded
//! white noise and the mean heating power of the interval that follows it
//! (what an energy meter logs), in fsid's column convention.

use closed_loop::comfort::ComfortSchedule;
use closed_loop::kpi::KpiCalculator;
use closed_loop::plant::Plant;
use closed_loop::price::Price;
use closed_loop::simulation::{LoopError, Record, Simulation, SimulationSettings, Stop};
use closed_loop::thermostat::Thermostat;
use fsid_base::settings::SettingsError;
use fsid_base::signals::Kind;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use weather::Weather;

/// Warm-up before the first sample, s: the paper's one day.
pub const WARM_UP: f64 = 86_400.0;

/// How the data are made (`fsid excite`'s options, in SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct ExciteSettings {
    /// Day of the year the data start (1 = 1 January).
    pub start_day: f64,
    /// Days of data.
    pub days: f64,
    /// Between samples, s.
    pub step: f64,
    /// The seed of the measurement noise.
    pub seed: u64,
    /// Measurement noise on every temperature, degC (standard deviation).
    pub noise: f64,
    /// The thermostat's band, degC.
    pub band: (f64, f64),
    /// Its total power when on, W.
    pub power: f64,
}

impl Default for ExciteSettings {
    /// `fsid excite`'s defaults.
    fn default() -> Self {
        Self {
            start_day: 1.0,
            days: 31.0,
            step: 3600.0,
            seed: 0,
            noise: 0.3,
            band: (21.0, 23.0),
            power: 3000.0,
        }
    }
}

impl ExciteSettings {
    /// The first sample's time, s of the weather's year.
    pub fn start(&self) -> f64 {
        (self.start_day - 1.0) * 86_400.0
    }

    /// The times the plant runs (warm-up included), s: what the weather must cover.
    pub fn span(&self) -> (f64, f64) {
        (self.start() - WARM_UP, self.start() + self.days * 86_400.0)
    }

    /// Samples made, the warm-up's (not kept) included: a progress bar's length.
    pub fn samples_made(&self) -> usize {
        let s = Sampling::new(self, None);
        s.warm_up + s.samples
    }

    /// A builder from the defaults, checking every setting on `build`.
    pub fn builder() -> ExciteSettingsBuilder {
        ExciteSettingsBuilder(Self::default())
    }

    /// Every value in its range, or the first that is not, by field:
    /// settings that make no data, numbers that are not finite, and runs
    /// that would outgrow memory or a day of work are refused before any
    /// step is taken.
    pub fn validate(&self) -> Result<(), SettingsError> {
        use fsid_base::settings::{positive_to, within};
        within(
            "start_day",
            self.start_day,
            1.0,
            366.0,
            " (a day of the year)",
        )?;
        positive_to("days", self.days, MAX_DAYS, " days")?;
        within("step", self.step, MIN_STEP, MAX_DAYS * 86_400.0, " s")?;
        let samples = self.days * 86_400.0 / self.step;
        if samples > MAX_SAMPLES {
            return Err(SettingsError::new(
                "step",
                self.step,
                format!(
                    "a step that makes at most {MAX_SAMPLES:e} samples in {} days (this one makes {samples:.3e})",
                    self.days
                ),
            ));
        }
        within("noise", self.noise, 0.0, MAX_NOISE, " K")?;
        within("power", self.power, 0.0, MAX_POWER, " W")?;
        let (low, high) = self.band;
        if !(within("band", low, MIN_TEMPERATURE, MAX_TEMPERATURE, "").is_ok()
            && within("band", high, MIN_TEMPERATURE, MAX_TEMPERATURE, "").is_ok()
            && low < high)
        {
            return Err(SettingsError::new(
                "band",
                format!("{low}..{high}"),
                format!("LOW..HIGH in degC with LOW below HIGH, both from {MIN_TEMPERATURE} to {MAX_TEMPERATURE}"),
            ));
        }
        Ok(())
    }
}

/// The longest excitation, days.
pub use fsid_base::settings::MAX_DAYS;
/// The shortest step between samples, s (the emulator's own substep is a minute).
pub const MIN_STEP: f64 = 1.0;
/// The most samples one excitation makes: ten million rows are some hundred
/// MB of table and an hour of the emulator's work.
pub const MAX_SAMPLES: f64 = 1e7;
/// The largest measurement noise, K (standard deviation).
pub const MAX_NOISE: f64 = 100.0;
/// The largest heating power, W (ten megawatts: a district, not a house).
pub const MAX_POWER: f64 = 1e7;
/// The coldest and warmest temperature a setting may name, degC.
pub const MIN_TEMPERATURE: f64 = -100.0;
/// See [`MIN_TEMPERATURE`].
pub const MAX_TEMPERATURE: f64 = 100.0;

/// Builds [`ExciteSettings`] from the defaults, one setting at a time.
#[derive(Debug, Clone)]
pub struct ExciteSettingsBuilder(ExciteSettings);

impl ExciteSettingsBuilder {
    /// See [`ExciteSettings::start_day`].
    pub fn start_day(mut self, v: f64) -> Self {
        self.0.start_day = v;
        self
    }
    /// See [`ExciteSettings::days`].
    pub fn days(mut self, v: f64) -> Self {
        self.0.days = v;
        self
    }
    /// See [`ExciteSettings::step`].
    pub fn step(mut self, v: f64) -> Self {
        self.0.step = v;
        self
    }
    /// See [`ExciteSettings::seed`].
    pub fn seed(mut self, v: u64) -> Self {
        self.0.seed = v;
        self
    }
    /// See [`ExciteSettings::noise`].
    pub fn noise(mut self, v: f64) -> Self {
        self.0.noise = v;
        self
    }
    /// See [`ExciteSettings::band`].
    pub fn band(mut self, v: (f64, f64)) -> Self {
        self.0.band = v;
        self
    }
    /// See [`ExciteSettings::power`].
    pub fn power(mut self, v: f64) -> Self {
        self.0.power = v;
        self
    }
    /// The settings, checked.
    pub fn build(self) -> Result<ExciteSettings, SettingsError> {
        self.0.validate()?;
        Ok(self.0)
    }
}

/// What stops an excitation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExciteError {
    /// Settings out of their range, by field.
    #[error(transparent)]
    Settings(#[from] SettingsError),
    /// The plant or the thermostat failed in the loop.
    #[error(transparent)]
    Loop(#[from] LoopError),
}

/// The samples: `time`, `Ta`, `Isol`, then `T_<zone>` (measured), `Q_<zone>`
/// (the interval's mean heat), `Ttrue_<zone>` (noise-free), one row each.
#[derive(Debug, Clone, PartialEq)]
pub struct Excitation {
    /// The column names.
    pub columns: Vec<String>,
    /// One row per sample, in the columns' order, as computed.
    pub rows: Vec<Vec<f64>>,
}

impl Excitation {
    /// The rows rounded as fsid has always written its CSV: Ta to 1 mK, Isol
    /// to 0.01 W/m2, temperatures to 0.1 mK, heat to 0.01 W (far below the
    /// sensors' noise).
    pub fn rounded(&self) -> Vec<Vec<f64>> {
        let decimals = |name: &str| match name {
            "time" => None,
            "Ta" => Some(3),
            "Isol" => Some(2),
            n if Kind::Heat.zone(n).is_some() || Kind::Gains.zone(n).is_some() => Some(2),
            _ => Some(4),
        };
        let places: Vec<Option<usize>> = self.columns.iter().map(|c| decimals(c)).collect();
        self.rows
            .iter()
            .map(|r| {
                r.iter()
                    .zip(&places)
                    .map(|(&v, d)| d.map_or(v, |d| round(v, d)))
                    .collect()
            })
            .collect()
    }
}

impl Excitation {
    /// Append each zone's internal gains from `building`'s schedules as
    /// `Qg_<zone>` (W): the mean over the interval that follows each sample
    /// (`step` s), as `Q_<zone>` is. They are the known heat beside the
    /// heating that `fsid fit` takes into the air node; without them a fit
    /// reads the gains as a smaller heat-loss coefficient. A zone without a
    /// gains schedule gets no column; one the building does not have is an error.
    pub fn add_internal_gains(
        &mut self,
        building: &emulator::Building,
        zones: &[String],
        step: f64,
    ) -> Result<(), ExciteError> {
        let mut index = Vec::new();
        for z in zones {
            let i = building
                .zones
                .iter()
                .position(|b| b.name == *z)
                .ok_or_else(|| {
                    ExciteError::Settings(SettingsError::new("zones", z, "a zone of the building"))
                })?;
            if building.zones[i].gains.is_some() {
                index.push(i);
            }
        }
        for row in &mut self.rows {
            let t0 = row[0];
            row.extend(
                index
                    .iter()
                    .map(|&i| building.mean_internal_gains(i, t0, t0 + step)),
            );
        }
        self.columns.extend(
            index
                .iter()
                .map(|&i| Kind::Gains.of(&building.zones[i].name)),
        );
        Ok(())
    }
}

/// `v` to `decimals` places, as the decimal text says (`{:.4}` and parsed back).
fn round(v: f64, decimals: usize) -> f64 {
    format!("{v:.decimals$}").parse().unwrap_or(v)
}

/// The house it runs, as the thermostat and the samples need it.
pub struct House<'a> {
    /// The plant at [`ExciteSettings::span`]'s start.
    pub plant: Box<dyn Plant>,
    /// The zones, in the plant's output order.
    pub zones: &'a [String],
    /// Each zone's floor area, m2 (the thermostat splits its power by them).
    pub floor_areas: &'a [f64],
    /// The zone whose temperature the thermostat reads.
    pub sensor: usize,
    /// The weather it runs on (for the `Ta` and `Isol` columns).
    pub weather: &'a Weather,
}

/// Excite `house` as `settings` say; `on_sample` is called once per sample
/// made (the warm-up's included).
pub fn excite(
    house: House,
    settings: &ExciteSettings,
    on_sample: &mut dyn FnMut(),
) -> Result<Excitation, ExciteError> {
    settings.validate()?;
    let thermostat = Thermostat::identification(house.floor_areas, house.sensor)
        .band(settings.band.0, settings.band.1)
        .power(settings.power);
    let floor_area = house.floor_areas.iter().sum();
    let sampling = Sampling::new(settings, house.plant.timestep());
    let record = simulate(house.plant, thermostat, floor_area, &sampling, on_sample)?;
    let rows = sampling.samples(
        &record,
        house.weather,
        house.zones.len(),
        settings.noise,
        settings.seed,
    );
    let mut columns = vec!["time".to_string(), "Ta".into(), "Isol".into()];
    for prefix in ["T", "Q", "Ttrue"] {
        columns.extend(house.zones.iter().map(|z| format!("{prefix}_{z}")));
    }
    Ok(Excitation { columns, rows })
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
    /// The emulator's internal step at most between decisions, or the
    /// plant's own step where it moves only in whole ones (`plant_step`).
    fn new(s: &ExciteSettings, plant_step: Option<f64>) -> Self {
        let substeps = match plant_step {
            Some(dt) => (s.step / dt).round().max(1.0) as usize,
            None => (s.step / emulator::simulation::MAX_STEP).ceil() as usize,
        };
        Self {
            warm_up: (WARM_UP / s.step).round() as usize,
            samples: (s.days * 86_400.0 / s.step).round() as usize,
            substeps,
            dt: s.step / substeps as f64,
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

/// The closed loop of `closed_loop::simulation::Simulation` with the thermostat deciding at every
/// substep on the noise-free sensor (the logger adds its noise to its samples).
fn simulate(
    plant: Box<dyn Plant>,
    thermostat: Thermostat,
    floor_area: f64,
    sampling: &Sampling,
    on_sample: &mut dyn FnMut(),
) -> Result<Record, ExciteError> {
    let zones = plant
        .outputs()
        .iter()
        .map(|o| o.trim_start_matches("T_").to_string())
        .collect();
    let kpis = KpiCalculator::new(
        ComfortSchedule::default(),
        Price::default(),
        floor_area,
        zones,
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
    let mut decisions = 0;
    let outcome = sim.run(&mut || {
        decisions += 1;
        if decisions % sampling.substeps == 0 {
            on_sample();
        }
    });
    if let Stop::Failed { error, .. } = outcome.stop {
        return Err(error.into());
    }
    Ok(outcome.record)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::defaults::{load_building, load_weather};
    use crate::emulator::EmulatorPlant;

    fn day(seed: u64) -> Excitation {
        let b = load_building(None).unwrap();
        let w = load_weather(None).unwrap();
        let zones: Vec<String> = b.zones.iter().map(|z| z.name.clone()).collect();
        let areas: Vec<f64> = b.zones.iter().map(|z| z.floor_area).collect();
        let s = ExciteSettings {
            start_day: 10.0,
            days: 1.0,
            step: 900.0,
            seed,
            ..Default::default()
        };
        let house = House {
            plant: Box::new(EmulatorPlant::new(b.clone(), w.clone(), s.span().0, 20.0)),
            zones: &zones,
            floor_areas: &areas,
            sensor: 0,
            weather: &w,
        };
        let mut samples = 0;
        let made = excite(house, &s, &mut || samples += 1).unwrap();
        assert_eq!(samples, s.samples_made());
        made
    }

    #[test]
    fn a_day_of_samples_after_the_warm_up_with_seeded_noise() {
        let (a, b) = (day(1), day(2));
        assert_eq!(a.rows.len(), 96);
        assert_eq!(a.rows[0][0], 9.0 * 86_400.0);
        let col = |e: &Excitation, name: &str| {
            let j = e.columns.iter().position(|c| c == name).unwrap();
            e.rows.iter().map(|r| r[j]).collect::<Vec<f64>>()
        };
        // The same house and heat, other noise; the noise's sigma near 0.3 K.
        assert_eq!(col(&a, "Ttrue_living"), col(&b, "Ttrue_living"));
        let noise: Vec<f64> = col(&a, "T_living")
            .iter()
            .zip(col(&a, "Ttrue_living"))
            .map(|(m, t)| m - t)
            .collect();
        let sigma = (noise.iter().map(|e| e * e).sum::<f64>() / noise.len() as f64).sqrt();
        assert!((0.2..0.4).contains(&sigma), "{sigma}");
        assert_ne!(col(&a, "T_living"), col(&b, "T_living"));
    }

    /// The residential schedule's hours, integrated: a 900 s sample inside an
    /// hour holds that hour's value, a two-hour one the mean of its two.
    #[test]
    fn the_internal_gains_are_the_schedule_over_each_interval() {
        let b = load_building(None).unwrap();
        let zones: Vec<String> = b.zones.iter().map(|z| z.name.clone()).collect();
        let (z, schedule) = b
            .zones
            .iter()
            .enumerate()
            .find_map(|(i, z)| z.gains.as_ref().map(|s| (i, &b.schedules[s])))
            .expect("the default house has gains");
        let area = b.zones[z].floor_area;
        let w = &schedule.watts_per_m2;
        let mut e = Excitation {
            columns: vec!["time".into()],
            rows: vec![vec![7.0 * 3600.0 + 900.0], vec![86_400.0 + 7.0 * 3600.0]],
        };
        let mut two_hours = e.clone();
        e.add_internal_gains(&b, &zones, 900.0).unwrap();
        two_hours.add_internal_gains(&b, &zones, 7200.0).unwrap();
        let j = 1 + (0..z).filter(|&i| b.zones[i].gains.is_some()).count();
        assert_eq!(e.columns[j], format!("Qg_{}", zones[z]));
        assert!((e.rows[0][j] - w[7] * area).abs() < 1e-9);
        assert!((two_hours.rows[1][j] - (w[7] + w[8]) / 2.0 * area).abs() < 1e-9);
        let unknown = ["attic".to_string()];
        assert!(e.add_internal_gains(&b, &unknown, 900.0).is_err());
    }

    #[test]
    fn the_csv_rounding_is_per_column() {
        let e = Excitation {
            columns: ["time", "Ta", "Isol", "T_a", "Q_a", "Ttrue_a"]
                .map(String::from)
                .to_vec(),
            rows: vec![vec![1.23456789; 6]],
        };
        assert_eq!(
            e.rounded()[0],
            [1.23456789, 1.235, 1.23, 1.2346, 1.23, 1.2346]
        );
    }

    #[test]
    fn settings_that_make_no_data_are_refused() {
        for s in [
            ExciteSettings {
                step: 0.0,
                ..Default::default()
            },
            ExciteSettings {
                band: (23.0, 21.0),
                ..Default::default()
            },
            ExciteSettings {
                noise: -1.0,
                ..Default::default()
            },
        ] {
            assert!(s.validate().is_err(), "{s:?}");
        }
        // Runs past memory or a day of work, and numbers past any building, by field.
        let field = |b: ExciteSettingsBuilder| b.build().unwrap_err().field;
        let b = ExciteSettings::builder;
        assert_eq!(field(b().days(1e308)), "days");
        assert_eq!(field(b().days(1e6)), "days");
        assert_eq!(field(b().step(1e-9)), "step");
        assert_eq!(field(b().days(3000.0).step(1.0)), "step");
        assert_eq!(field(b().power(1e308)), "power");
        assert_eq!(field(b().noise(1e308)), "noise");
        assert_eq!(field(b().band((-300.0, 21.0))), "band");
        assert!(b().days(365.0).step(60.0).build().is_ok());
    }
}
