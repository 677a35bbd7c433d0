//! The rule-based controller of the paper's section 3.2: all heaters on at
//! full power when the sensor zone falls below the lower bound, off above the
//! upper bound, unchanged in between; the power split over the zones in
//! proportion to their floor area.

/// A hysteresis (on/off) thermostat.
#[derive(Debug, Clone, PartialEq)]
pub struct Hysteresis {
    /// Switch on below this, degC. Default 21.
    pub low: f64,
    /// Switch off above this, degC. Default 23.
    pub high: f64,
    /// Total heating power when on, W. Default 3000.
    pub power: f64,
    /// Shares of the power per zone (floor-area shares by default), adding up to 1.
    pub shares: Vec<f64>,
    pub on: bool,
}

impl Hysteresis {
    /// The paper's controller: 21 to 23 degC, 3 kW split by floor area.
    pub fn new(floor_areas: &[f64]) -> Self {
        let total: f64 = floor_areas.iter().sum();
        Self {
            low: 21.0,
            high: 23.0,
            power: 3000.0,
            shares: floor_areas.iter().map(|a| a / total).collect(),
            on: false,
        }
    }

    pub fn band(mut self, low: f64, high: f64) -> Self {
        self.low = low;
        self.high = high;
        self
    }

    pub fn power(mut self, watts: f64) -> Self {
        self.power = watts;
        self
    }

    /// The heat per zone (W) for the next interval, given the sensor's reading.
    pub fn control(&mut self, measured: f64) -> Vec<f64> {
        if measured < self.low {
            self.on = true;
        } else if measured > self.high {
            self.on = false;
        }
        let p = if self.on { self.power } else { 0.0 };
        self.shares.iter().map(|s| s * p).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn switches_at_the_bounds_and_holds_in_between() {
        let mut h = Hysteresis::new(&[30.0, 10.0]);
        assert_eq!(h.control(22.0), [0.0, 0.0]);
        assert_eq!(h.control(20.9), [2250.0, 750.0]);
        assert_eq!(h.control(22.5), [2250.0, 750.0], "still rising: stays on");
        assert_eq!(h.control(23.1), [0.0, 0.0]);
        assert_eq!(h.control(21.5), [0.0, 0.0], "still falling: stays off");
    }
}
