//! The loop of the paper's figure 2, written once over [`Plant`] and
//! [`Controller`]: at the start of each step the plant's outputs are
//! measured (with seeded white noise), the controller chooses the inputs,
//! and the plant runs with them for the step, in substeps at which the KPIs
//! are integrated. Every `reading` seconds inside a step the controller gets
//! a further measurement, as a building's sensors log every minute whatever
//! the controller's step. Every signal that crosses a block boundary is
//! recorded, one row per step.

use fsid_base::signals::Kind;
use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::controller::{Controller, ControllerError};
use crate::kpi::{KpiCalculator, Kpis};
use crate::plant::{Plant, PlantError};
use fsid_base::settings::SettingsError;

/// The loop's settings, with the paper's defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationSettings {
    /// When the loop stops, on the plant's clock, s.
    pub end: f64,
    /// Control step, s. Default 3600.
    pub step: f64,
    /// Plant substep for the KPIs, s. Default 60 (BOPTEST samples at 30 s;
    /// the emulator steps at most 60 s anyway).
    pub substep: f64,
    /// Measurement noise on every output, degC. Default 0.3 (the paper's).
    pub noise: f64,
    /// Time between the readings the controller gets, s: a multiple of the
    /// substep. Default 3600 (one reading per step, the paper's).
    pub reading: f64,
    /// The seed of the measurement noise.
    pub seed: u64,
}

impl Default for SimulationSettings {
    fn default() -> Self {
        Self {
            end: 0.0,
            step: 3600.0,
            substep: 60.0,
            noise: 0.3,
            reading: 3600.0,
            seed: 1,
        }
    }
}

impl SimulationSettings {
    /// Every value in its range, or the first that is not, by field: the
    /// run from `start` (the plant's clock) to `end` at most
    /// [`fsid_base::settings::MAX_DAYS`] long.
    pub fn validate(&self, start: f64) -> Result<(), SettingsError> {
        use fsid_base::settings::{positive_to, within, MAX_DAYS, MAX_SPREAD};
        let longest = MAX_DAYS * 86_400.0;
        positive_to("step", self.step, longest, " s")?;
        positive_to("substep", self.substep, self.step, " s (the step)")?;
        positive_to("reading", self.reading, self.step, " s (the step)")?;
        within("noise", self.noise, 0.0, MAX_SPREAD, " K")?;
        if !(start.is_finite() && self.end.is_finite() && self.end - start <= longest) {
            return Err(SettingsError::new(
                "end",
                self.end,
                format!("a finite time at most {MAX_DAYS} days after the start ({start} s)"),
            ));
        }
        Ok(())
    }
}

/// A table of recorded signals: `time` and one column per signal.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Record {
    /// `time`, then one name per signal.
    pub columns: Vec<String>,
    /// One row per step, in the columns' order.
    pub rows: Vec<Vec<f64>>,
}

impl Record {
    /// The column `name`, if recorded.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.columns.iter().position(|c| c == name)?;
        Some(self.rows.iter().map(|r| r[i]).collect())
    }
}

/// What stopped the loop before its end.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LoopError {
    /// The plant failed.
    #[error(transparent)]
    Plant(#[from] PlantError),
    /// The controller failed.
    #[error(transparent)]
    Controller(#[from] ControllerError),
    /// The controller's answer does not fit the plant (a bug in the controller).
    #[error("the controller gave {given} inputs ({values:?}) for the plant's {expected}")]
    Inputs {
        /// How many inputs it gave.
        given: usize,
        /// The inputs it gave.
        values: Vec<f64>,
        /// How many the plant takes.
        expected: usize,
    },
    /// The plant gave a number that is no temperature or heat (a diverged
    /// or broken model): nothing after it is recorded.
    #[error("the plant's `{signal}` is {value} at t = {time} s: a diverged or broken plant model")]
    NotFinite {
        /// Its output (or, for delivered heat, input) name.
        signal: String,
        /// What it gave.
        value: f64,
        /// When, on the plant's clock, s.
        time: f64,
    },
}

/// Why the loop stopped.
#[derive(Debug, Clone, PartialEq)]
pub enum Stop {
    /// It ran to the end.
    Finished,
    /// The plant or the controller failed at this time; what came before is kept.
    Failed {
        /// When, on the plant's clock, s.
        time: f64,
        /// What failed.
        error: LoopError,
    },
}

/// What a run gives.
pub struct Outcome {
    /// Every signal at every step.
    pub record: Record,
    /// The KPIs.
    pub kpis: Kpis,
    /// Why it stopped.
    pub stop: Stop,
}

/// A plant and a controller in the loop.
pub struct Simulation<P: Plant, C: Controller> {
    /// The plant.
    pub plant: P,
    /// The controller.
    pub controller: C,
    /// The loop's settings.
    pub settings: SimulationSettings,
    /// The KPIs, integrated as the loop runs.
    pub kpis: KpiCalculator,
}

impl<P: Plant, C: Controller> Simulation<P, C> {
    /// The loop of `plant` and `controller`.
    pub fn new(plant: P, controller: C, settings: SimulationSettings, kpis: KpiCalculator) -> Self {
        Self {
            plant,
            controller,
            settings,
            kpis,
        }
    }

    /// The number of control steps from the plant's time to the end.
    pub fn steps(&self) -> usize {
        ((self.settings.end - self.plant.time()) / self.settings.step)
            .round()
            .max(0.0) as usize
    }

    /// The record's columns. A plant that takes setpoints gets them as
    /// `Tset_<zone>` (degC) and the heat it delivered over each step as its
    /// inputs' own names (`Q_<zone>`, W), at the end of the row: a column
    /// called Q is heat.
    fn columns(&self) -> Vec<String> {
        let mut c = vec!["time".to_string()];
        c.extend(self.plant.outputs().iter().cloned());
        c.extend(self.plant.outputs().iter().map(|o| format!("{o}_measured")));
        if self.plant.takes_setpoints() {
            c.extend(self.plant.inputs().iter().map(|i| setpoint_name(i)));
        } else {
            c.extend(self.plant.inputs().iter().cloned());
        }
        c.push("controller_seconds".into());
        c.extend(self.controller.signal_names());
        if self.plant.takes_setpoints() {
            c.extend(self.plant.inputs().iter().cloned());
        }
        c
    }

    /// Runs to the end, calling `on_step` after each step.
    pub fn run(&mut self, on_step: &mut dyn FnMut()) -> Outcome {
        let mut record = Record {
            columns: self.columns(),
            rows: Vec::new(),
        };
        let mut rng = ChaCha8Rng::seed_from_u64(self.settings.seed);
        let noise = Normal::new(0.0, self.settings.noise.max(0.0)).expect("a finite sigma");
        let mut stop = Stop::Finished;
        let tallied = self.plant.energy_tallies();
        for _ in 0..self.steps() {
            let t = self.plant.time();
            if let Err(error) = self.step(t, &mut rng, &noise, &mut record) {
                tracing::debug!(t, %error, "the loop stops");
                stop = Stop::Failed { time: t, error };
                break;
            }
            on_step();
        }
        let mut kpis = self.kpis.finish(self.controller.fallbacks());
        kpis.final_energy_kwh = since(&tallied, &self.plant.energy_tallies());
        Outcome { record, kpis, stop }
    }

    fn step(
        &mut self,
        t: f64,
        rng: &mut ChaCha8Rng,
        noise: &Normal<f64>,
        record: &mut Record,
    ) -> Result<(), LoopError> {
        let truth = self.read(t)?;
        let measured: Vec<f64> = truth.iter().map(|y| y + noise.sample(rng)).collect();
        let clock = Instant::now();
        let u = self.controller.control(t, &measured)?;
        let seconds = clock.elapsed().as_secs_f64();
        if u.len() != self.plant.inputs().len() || u.iter().any(|v| !v.is_finite()) {
            return Err(LoopError::Inputs {
                given: u.len(),
                values: u,
                expected: self.plant.inputs().len(),
            });
        }
        self.kpis.add_step(seconds);
        let mut row = vec![t];
        row.extend(&truth);
        row.extend(&measured);
        row.extend(&u);
        row.push(seconds);
        self.controller.signals(&mut row);
        // A step is recorded when it is done: one that failed has no row.
        let delivered = self.advance(t, truth, &u, rng, noise)?;
        if let Some(own) = self.plant.own_setpoints() {
            // The plant ran under its own controls: their setpoints, not the ignored inputs.
            let first = 1 + 2 * self.plant.outputs().len();
            for (slot, v) in row[first..first + u.len()].iter_mut().zip(own) {
                *slot = v;
            }
        }
        if self.plant.takes_setpoints() {
            match delivered {
                Some(heat) => row.extend(heat),
                // A plant that says nothing of its heat: none known (an empty cell).
                None => row.extend(std::iter::repeat_n(f64::NAN, u.len())),
            }
        }
        record.rows.push(row);
        Ok(())
    }

    /// The plant over one step, in substeps, with the readings in between;
    /// the mean heat the plant delivered over the step, where it says.
    fn advance(
        &mut self,
        t: f64,
        mut y0: Vec<f64>,
        u: &[f64],
        rng: &mut ChaCha8Rng,
        noise: &Normal<f64>,
    ) -> Result<Option<Vec<f64>>, LoopError> {
        let n = (self.settings.step / self.settings.substep).ceil().max(1.0) as usize;
        let dt = self.settings.step / n as f64;
        let every = (self.settings.reading / dt).round().max(1.0) as usize;
        let mut applied = Applied::default();
        let mut over_step = Applied::default();
        for i in 0..n {
            self.plant.advance(dt, u)?;
            let t0 = t + i as f64 * dt;
            let y1 = self.read(t0 + dt)?;
            match self.plant.delivered() {
                Some(heat) => {
                    finite(self.plant.inputs(), &heat, t0 + dt)?;
                    self.kpis.add(t0, &y0, t0 + dt, &y1, &heat);
                    applied.add(&heat);
                    over_step.add(&heat);
                }
                None => self.kpis.add(t0, &y0, t0 + dt, &y1, u),
            }
            // The reading at the step's end is the next step's, in control().
            let reading = (i + 1) % every == 0;
            if reading || i + 1 == n {
                if let Some(mean) = applied.take() {
                    self.controller.applied(&mean);
                }
            }
            if reading && i + 1 < n {
                let measured: Vec<f64> = y1.iter().map(|y| y + noise.sample(rng)).collect();
                let clock = Instant::now();
                self.controller.measure(t0 + dt, &measured);
                self.kpis.add_reading(clock.elapsed().as_secs_f64());
            }
            y0 = y1;
        }
        Ok(over_step.take())
    }
}

impl<P: Plant, C: Controller> Simulation<P, C> {
    /// The plant's outputs, refused unless every one is a number.
    fn read(&mut self, t: f64) -> Result<Vec<f64>, LoopError> {
        let y = self.plant.read()?;
        finite(self.plant.outputs(), &y, t)?;
        Ok(y)
    }
}

/// The first of `values` that is not finite, named by `names`, as the error.
fn finite(names: &[String], values: &[f64], time: f64) -> Result<(), LoopError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(k) => Err(LoopError::NotFinite {
            signal: names.get(k).cloned().unwrap_or_else(|| format!("#{k}")),
            value: values[k],
            time,
        }),
        None => Ok(()),
    }
}

/// Each tally's growth from `before` to `after`, by name.
fn since(
    before: &[(String, f64)],
    after: &[(String, f64)],
) -> std::collections::BTreeMap<String, f64> {
    after
        .iter()
        .map(|(name, a)| {
            let b = before
                .iter()
                .find(|(n, _)| n == name)
                .map_or(0.0, |(_, b)| *b);
            (name.clone(), a - b)
        })
        .collect()
}

/// A setpoint input's column: `Q_<zone>` becomes `Tset_<zone>`.
fn setpoint_name(input: &str) -> String {
    match Kind::Heat.zone(input) {
        Some(zone) => Kind::Setpoint.of(zone),
        None => format!("{input}_setpoint"),
    }
}

/// The plant's delivered inputs summed over the substeps since the last
/// reading (all of equal length), for their mean.
#[derive(Default)]
struct Applied {
    sum: Vec<f64>,
    substeps: usize,
}

impl Applied {
    fn add(&mut self, heat: &[f64]) {
        if self.sum.len() != heat.len() {
            self.sum = vec![0.0; heat.len()];
        }
        for (s, h) in self.sum.iter_mut().zip(heat) {
            *s += h;
        }
        self.substeps += 1;
    }

    /// The mean since the last take, if the plant reported any.
    fn take(&mut self) -> Option<Vec<f64>> {
        if self.substeps == 0 {
            return None;
        }
        let n = self.substeps as f64;
        let mean = self.sum.iter().map(|s| s / n).collect();
        *self = Self::default();
        Some(mean)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::comfort::ComfortSchedule;
    use crate::price::Price;

    /// A plant that takes a setpoint and delivers heat of its own: 100 W in
    /// the first minute of every ten, none in the others.
    struct Local {
        time: f64,
        names: (Vec<String>, Vec<String>),
        /// From when on its reading is NaN (a model that diverged).
        broken_from: f64,
    }

    impl Plant for Local {
        fn outputs(&self) -> &[String] {
            &self.names.0
        }
        fn inputs(&self) -> &[String] {
            &self.names.1
        }
        fn time(&self) -> f64 {
            self.time
        }
        fn read(&mut self) -> Result<Vec<f64>, PlantError> {
            Ok(vec![if self.time < self.broken_from {
                20.0
            } else {
                f64::NAN
            }])
        }
        fn advance(&mut self, interval: f64, _inputs: &[f64]) -> Result<(), PlantError> {
            self.time += interval;
            Ok(())
        }
        fn delivered(&self) -> Option<Vec<f64>> {
            let minute = (self.time / 60.0).round() as i64;
            Some(vec![if minute % 10 == 1 { 100.0 } else { 0.0 }])
        }
    }

    /// Writes down what it is told, in order.
    #[derive(Default)]
    struct Listener {
        heard: Vec<String>,
    }

    impl Controller for Listener {
        fn control(&mut self, t: f64, _: &[f64]) -> Result<Vec<f64>, ControllerError> {
            self.heard.push(format!("control {t}"));
            Ok(vec![21.0])
        }
        fn measure(&mut self, t: f64, _: &[f64]) {
            self.heard.push(format!("measure {t}"));
        }
        fn applied(&mut self, inputs: &[f64]) {
            self.heard.push(format!("applied {}", inputs[0]));
        }
    }

    /// `steps` 20-minute steps of a `Local` plant, broken from `broken_from`
    /// s, under a `Listener`, with a reading every 10 minutes.
    fn listened(steps: u32, broken_from: f64) -> Simulation<Local, Listener> {
        let names = (vec!["T_a".to_string()], vec!["Q_a".to_string()]);
        let plant = Local {
            time: 0.0,
            names,
            broken_from,
        };
        let settings = SimulationSettings {
            end: f64::from(steps) * 1200.0,
            step: 1200.0,
            reading: 600.0,
            noise: 0.0,
            ..Default::default()
        };
        let kpis = KpiCalculator::new(
            ComfortSchedule::default(),
            Price::default(),
            1.0,
            vec!["a".into()],
            1200.0,
        );
        Simulation::new(plant, Listener::default(), settings, kpis)
    }

    /// The heat a plant reports is handed on as its mean over each interval
    /// between readings, before the reading it ends at (and before the next
    /// decision): 100 W for one minute in ten is 10 W.
    #[test]
    fn the_delivered_heat_reaches_the_controller_before_each_reading() {
        let mut sim = listened(2, f64::INFINITY);
        let out = sim.run(&mut || {});
        assert_eq!(out.stop, Stop::Finished);
        let expected = [
            "control 0",
            "applied 10",
            "measure 600",
            "applied 10",
            "control 1200",
            "applied 10",
            "measure 1800",
            "applied 10",
        ];
        assert_eq!(sim.controller.heard, expected);
        // The KPIs count the delivered heat: 10 W over 40 minutes.
        assert!((out.kpis.energy_kwh - 10.0 * 2400.0 / 3.6e6).abs() < 1e-12);
    }

    /// A plant whose reading turns NaN stops the loop there, naming the
    /// signal and the time, with the steps done before it kept and no row
    /// holding the NaN.
    #[test]
    fn a_plant_that_gives_nan_stops_the_loop_with_its_name() {
        let mut sim = listened(5, 3000.0);
        let out = sim.run(&mut || {});
        let Stop::Failed { time, error } = &out.stop else {
            panic!("{:?}", out.stop)
        };
        assert_eq!(*time, 2400.0);
        let text = error.to_string();
        assert!(text.contains("`T_a` is NaN at t = 3000 s"), "{text}");
        assert_eq!(out.record.rows.len(), 2);
        assert!(out.record.rows.iter().flatten().all(|v| v.is_finite()));
    }
}
