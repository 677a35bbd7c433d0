//! The on/off thermostat, fsid's one hysteresis controller, in its two uses:
//!
//! - the MPC's baseline (and its last-resort fallback), [`Thermostat::new`]:
//!   a thermostat in every zone, full heat when the zone is below the comfort
//!   schedule's lower bound, off once it is `differential` above it;
//! - the identification thermostat of the paper's section 3.2,
//!   [`Thermostat::identification`]: one sensor zone, all heaters on at full
//!   power below the lower bound, off above the upper one, the power split
//!   over the zones in proportion to their floor area.
//!
//! Either way a heater is unchanged between the bounds.

use crate::comfort::ComfortSchedule;
use crate::controller::{Controller, ControllerError};

/// Where the switching bounds come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Band {
    /// On below the schedule's lower bound at `t`, off `differential` K above it.
    Comfort {
        /// The schedule whose lower bound switches the heat on.
        schedule: ComfortSchedule,
        /// How far above the lower bound it switches off, K. Default 1.
        differential: f64,
    },
    /// On below `low`, off above `high`, degC, whatever the time.
    Fixed {
        /// Switch on below this, degC.
        low: f64,
        /// Switch off above this, degC.
        high: f64,
    },
}

/// A hysteresis (on/off) thermostat over a plant's zones.
#[derive(Debug, Clone, PartialEq)]
pub struct Thermostat {
    /// The switching bounds.
    pub band: Band,
    /// Heat when on, W: per zone for the baseline, in total for the
    /// identification thermostat (split by `shares`).
    pub power: f64,
    /// Each zone's share of `power` (1 each for the baseline; floor-area
    /// shares adding up to 1 for the identification thermostat).
    pub shares: Vec<f64>,
    /// The one zone whose reading switches every heater; None: each zone its own.
    pub sensor: Option<usize>,
    on: Vec<bool>,
}

impl Thermostat {
    /// The baseline: one thermostat per zone, `power` W each, switched by `comfort`.
    pub fn new(comfort: ComfortSchedule, zones: usize, power: f64) -> Self {
        Self {
            band: Band::Comfort {
                schedule: comfort,
                differential: 1.0,
            },
            power,
            shares: vec![1.0; zones],
            sensor: None,
            on: vec![false; zones],
        }
    }

    /// The paper's identification thermostat: the zone `sensor` switches
    /// 3 kW, split by `floor_areas`, on below 21 degC and off above 23.
    pub fn identification(floor_areas: &[f64], sensor: usize) -> Self {
        let total: f64 = floor_areas.iter().sum();
        Self {
            band: Band::Fixed {
                low: 21.0,
                high: 23.0,
            },
            power: 3000.0,
            shares: floor_areas.iter().map(|a| a / total).collect(),
            sensor: Some(sensor),
            on: vec![false; floor_areas.len()],
        }
    }

    /// Fixed bounds: on below `low`, off above `high`, degC.
    pub fn band(mut self, low: f64, high: f64) -> Self {
        self.band = Band::Fixed { low, high };
        self
    }

    /// The heat when on, W (see [`Thermostat::power`]).
    pub fn power(mut self, watts: f64) -> Self {
        self.power = watts;
        self
    }

    /// The (on below, off above) bounds at `t`, degC.
    fn bounds(&self, t: f64) -> (f64, f64) {
        match &self.band {
            Band::Comfort {
                schedule,
                differential,
            } => {
                let (low, _) = schedule.at(t);
                (low, low + differential)
            }
            Band::Fixed { low, high } => (*low, *high),
        }
    }
}

impl Controller for Thermostat {
    fn control(&mut self, t: f64, measured: &[f64]) -> Result<Vec<f64>, ControllerError> {
        let (low, high) = self.bounds(t);
        let sensor = self.sensor;
        let reading = |i: usize| measured.get(sensor.unwrap_or(i)).copied();
        let mut heat = Vec::with_capacity(self.on.len());
        for (i, (on, share)) in self.on.iter_mut().zip(&self.shares).enumerate() {
            let y = reading(i).ok_or_else(|| {
                ControllerError(format!(
                    "the thermostat got {} readings for {} zones",
                    measured.len(),
                    self.shares.len()
                ))
            })?;
            if y < low {
                *on = true;
            } else if y > high {
                *on = false;
            }
            heat.push(if *on { share * self.power } else { 0.0 });
        }
        Ok(heat)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_zone_switches_on_its_own_reading() {
        let mut t = Thermostat::new(ComfortSchedule::default(), 2, 2000.0);
        let eight = 8.0 * 3600.0; // Monday 8:00, low = 21
        assert_eq!(t.control(eight, &[20.9, 21.5]).unwrap(), [2000.0, 0.0]);
        assert_eq!(
            t.control(eight, &[21.8, 21.5]).unwrap(),
            [2000.0, 0.0],
            "rising: stays on"
        );
        assert_eq!(t.control(eight, &[22.1, 20.0]).unwrap(), [0.0, 2000.0]);
        let night = 2.0 * 3600.0; // low = 17
        assert_eq!(t.control(night, &[17.5, 19.0]).unwrap(), [0.0, 0.0]);
    }

    #[test]
    fn the_identification_thermostat_switches_at_the_bounds_and_holds_in_between() {
        let mut h = Thermostat::identification(&[30.0, 10.0], 0);
        let mut control = |y: f64| h.control(0.0, &[y, 0.0]).unwrap();
        assert_eq!(control(22.0), [0.0, 0.0]);
        assert_eq!(control(20.9), [2250.0, 750.0]);
        assert_eq!(control(22.5), [2250.0, 750.0], "still rising: stays on");
        assert_eq!(control(23.1), [0.0, 0.0]);
        assert_eq!(control(21.5), [0.0, 0.0], "still falling: stays off");
    }

    #[test]
    fn one_sensor_switches_every_zone_whatever_the_others_read() {
        let mut h = Thermostat::identification(&[1.0, 1.0], 1).band(18.0, 20.0);
        assert_eq!(h.control(0.0, &[10.0, 19.0]).unwrap(), [0.0, 0.0]);
        assert_eq!(h.control(0.0, &[25.0, 17.0]).unwrap(), [1500.0, 1500.0]);
        assert!(
            h.control(0.0, &[25.0]).is_err(),
            "the sensor's reading is missing"
        );
    }
}
