//! Key performance indicators with BOPTEST's definitions
//! (ibpsa/project1-boptest `kpis/kpi_calculator.py`), integrated by the
//! trapezoid rule over the plant's true outputs at every substep:
//!
//! - `tdis_tot`: thermal discomfort, K h per zone (the sum over zones of the
//!   integral of the deviation outside the comfort bounds, divided by the
//!   number of zones);
//! - `ener_tot`: heat delivered, kWh per m2 of floor;
//! - `cost_tot`: its cost at the price, per m2;
//! - `time_rat`: the controller's mean wall time per step (readings between
//!   steps included) over the step.
//!
//! Beside them the totals a reader wants: discomfort in K h and energy in kWh,
//! summed over the zones and per zone.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::comfort::ComfortSchedule;
use crate::price::Price;

/// One zone's totals.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ZoneKpis {
    /// Discomfort, K h.
    pub discomfort_kelvin_hours: f64,
    /// Heat delivered, kWh.
    pub energy_kwh: f64,
}

/// The KPIs of a run (see the module's definitions).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Kpis {
    /// BOPTEST's thermal discomfort, K h per zone.
    pub tdis_tot: f64,
    /// BOPTEST's energy use, kWh/m2.
    pub ener_tot: f64,
    /// BOPTEST's cost, per m2.
    pub cost_tot: f64,
    /// BOPTEST's computational time ratio: the controller's wall time per step over the step.
    pub time_rat: f64,
    /// Discomfort summed over the zones, K h.
    pub discomfort_kelvin_hours: f64,
    /// Heat delivered, all zones, kWh.
    pub energy_kwh: f64,
    /// Its cost at the price.
    pub cost: f64,
    /// The run's length, days.
    pub days: f64,
    /// Control steps taken.
    pub steps: usize,
    /// Steps at which the controller fell back (a failed LP).
    pub fallbacks: usize,
    /// Per zone, by name.
    pub zones: BTreeMap<String, ZoneKpis>,
    /// The final energy the plant tallied itself over the run, kWh by
    /// name (an EnergyPlus model's meters, by carrier); none for most plants.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub final_energy_kwh: BTreeMap<String, f64>,
}

/// Accumulates the integrals as the loop runs.
pub struct KpiCalculator {
    comfort: ComfortSchedule,
    price: Price,
    floor_area: f64,
    zones: Vec<String>,
    discomfort: Vec<f64>,
    energy: Vec<f64>,
    cost: f64,
    seconds: f64,
    controller_seconds: f64,
    control_step: f64,
    steps: usize,
}

impl KpiCalculator {
    /// `zones` names the plant's outputs and inputs alike, in their order.
    pub fn new(
        comfort: ComfortSchedule,
        price: Price,
        floor_area: f64,
        zones: Vec<String>,
        control_step: f64,
    ) -> Self {
        let n = zones.len();
        Self {
            comfort,
            price,
            floor_area,
            zones,
            discomfort: vec![0.0; n],
            energy: vec![0.0; n],
            cost: 0.0,
            seconds: 0.0,
            controller_seconds: 0.0,
            control_step,
            steps: 0,
        }
    }

    /// The deviation outside the bounds at `t`, K.
    fn deviation(&self, t: f64, y: f64) -> f64 {
        let (low, high) = self.comfort.at(t);
        (low - y).max(0.0) + (y - high).max(0.0)
    }

    /// One substep from `t0` to `t1`, true outputs at both ends, heat `u` (W) held over it.
    pub fn add(&mut self, t0: f64, y0: &[f64], t1: f64, y1: &[f64], u: &[f64]) {
        let dt = t1 - t0;
        for z in 0..self.zones.len() {
            let e = 0.5 * (self.deviation(t0, y0[z]) + self.deviation(t1, y1[z]));
            self.discomfort[z] += e * dt / 3600.0;
            self.energy[z] += u[z] * dt / 3.6e6;
            self.cost += self.price.at(t0) * u[z] * dt / 3.6e6;
        }
        self.seconds += dt;
    }

    /// One control step's controller wall time, s.
    pub fn add_step(&mut self, controller_seconds: f64) {
        self.controller_seconds += controller_seconds;
        self.steps += 1;
    }

    /// The controller's wall time on a reading between steps, s: part of its work.
    pub fn add_reading(&mut self, controller_seconds: f64) {
        self.controller_seconds += controller_seconds;
    }

    /// The KPIs so far, with the controller's `fallbacks`.
    pub fn finish(&self, fallbacks: usize) -> Kpis {
        let n = self.zones.len().max(1) as f64;
        let discomfort: f64 = self.discomfort.iter().sum();
        let energy: f64 = self.energy.iter().sum();
        Kpis {
            tdis_tot: discomfort / n,
            ener_tot: energy / self.floor_area,
            cost_tot: self.cost / self.floor_area,
            time_rat: self.controller_seconds / (self.steps.max(1) as f64 * self.control_step),
            discomfort_kelvin_hours: discomfort,
            energy_kwh: energy,
            cost: self.cost,
            days: self.seconds / 86_400.0,
            steps: self.steps,
            fallbacks,
            zones: self
                .zones
                .iter()
                .enumerate()
                .map(|(z, name)| {
                    (
                        name.clone(),
                        ZoneKpis {
                            discomfort_kelvin_hours: self.discomfort[z],
                            energy_kwh: self.energy[z],
                        },
                    )
                })
                .collect(),
            final_energy_kwh: BTreeMap::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A zone 1 K below the 21 degC bound for an hour, then rising linearly
    /// back to it over the next: 1 K h + 0.5 K h; 2 kW for two hours: 4 kWh.
    #[test]
    fn integrals_by_the_trapezoid_rule() {
        let mut k = KpiCalculator::new(
            ComfortSchedule::default(),
            Price::Constant(0.25),
            40.0,
            vec!["a".into()],
            3600.0,
        );
        let t0 = 8.0 * 3600.0; // Monday 8:00, bounds 21..24
        let steps = 60;
        for i in 0..2 * steps {
            let (a, b) = (t0 + i as f64 * 60.0, t0 + (i + 1) as f64 * 60.0);
            let y = |t: f64| {
                if t <= t0 + 3600.0 {
                    20.0
                } else {
                    20.0 + (t - t0 - 3600.0) / 3600.0
                }
            };
            k.add(a, &[y(a)], b, &[y(b)], &[2000.0]);
        }
        k.add_step(36.0);
        let r = k.finish(0);
        assert!(
            (r.discomfort_kelvin_hours - 1.5).abs() < 1e-12,
            "{}",
            r.discomfort_kelvin_hours
        );
        assert!((r.energy_kwh - 4.0).abs() < 1e-12);
        assert!((r.ener_tot - 0.1).abs() < 1e-12);
        assert!((r.cost_tot - 1.0 / 40.0).abs() < 1e-12);
        assert!((r.time_rat - 0.01).abs() < 1e-12);
    }
}
