//! A conventional thermostat in every zone, the MPC's baseline (and its
//! last-resort fallback): full heat when the zone is below the comfort
//! schedule's lower bound, off once it is `differential` above it.

use crate::comfort::ComfortSchedule;
use crate::controller::{Controller, ControllerError};

pub struct Thermostat {
    pub comfort: ComfortSchedule,
    /// Heat when on, W per zone.
    pub power: f64,
    /// How far above the lower bound it switches off, K. Default 1.
    pub differential: f64,
    on: Vec<bool>,
}

impl Thermostat {
    pub fn new(comfort: ComfortSchedule, zones: usize, power: f64) -> Self {
        Self {
            comfort,
            power,
            differential: 1.0,
            on: vec![false; zones],
        }
    }
}

impl Controller for Thermostat {
    fn control(&mut self, t: f64, measured: &[f64]) -> Result<Vec<f64>, ControllerError> {
        let (low, _) = self.comfort.at(t);
        Ok(self
            .on
            .iter_mut()
            .zip(measured)
            .map(|(on, &y)| {
                if y < low {
                    *on = true;
                } else if y > low + self.differential {
                    *on = false;
                }
                if *on {
                    self.power
                } else {
                    0.0
                }
            })
            .collect())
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
}
