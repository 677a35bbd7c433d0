//! BOPTEST's three electricity price scenarios (`constant`, `dynamic`,
//! `highly_dynamic`) for one test case: a flat rate and two daily profiles
//! of 24 hourly values, turned into `mpc`'s price staircase.

use mpc::price::Price;
use serde::Deserialize;

/// The test case's electricity prices per scenario.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Prices {
    /// Per kWh.
    pub constant: f64,
    /// Per kWh, hour 0 to 23 of every day.
    pub dynamic: Vec<f64>,
    /// Per kWh, hour 0 to 23 of every day: the highly dynamic scenario's profile.
    pub highly_dynamic: Vec<f64>,
}

/// BOPTEST's electricity price scenarios.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scenario {
    /// One price at all hours.
    Constant,
    /// A day's profile, the same every day.
    Dynamic,
    /// The highly dynamic day's profile, the same every day.
    HighlyDynamic,
}

impl Scenario {
    /// Every scenario, in BOPTEST's order.
    pub const ALL: [Scenario; 3] = [
        Scenario::Constant,
        Scenario::Dynamic,
        Scenario::HighlyDynamic,
    ];

    /// The scenario BOPTEST names `s` (`constant`, `dynamic`, `highly_dynamic`).
    pub fn parse(s: &str) -> Option<Scenario> {
        Self::ALL.into_iter().find(|x| x.name() == s)
    }

    /// BOPTEST's name of the scenario.
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Constant => "constant",
            Scenario::Dynamic => "dynamic",
            Scenario::HighlyDynamic => "highly_dynamic",
        }
    }

    /// BOPTEST's forecast point of the scenario's price.
    pub fn point(self) -> &'static str {
        match self {
            Scenario::Constant => "PriceElectricPowerConstant",
            Scenario::Dynamic => "PriceElectricPowerDynamic",
            Scenario::HighlyDynamic => "PriceElectricPowerHighlyDynamic",
        }
    }
}

/// Two years of hours: a test may start late in the year and run on.
const HOURS: usize = 2 * 365 * 24;

impl Prices {
    /// That every price is finite and each profile as long as it should be, or what is wrong.
    pub fn check(&self) -> Result<(), String> {
        let profiles = [
            ("dynamic", &self.dynamic),
            ("highly_dynamic", &self.highly_dynamic),
        ];
        for (key, p) in profiles {
            if p.len() != 24 || p.iter().any(|v| !v.is_finite()) {
                return Err(format!(
                    "{key}: {} values: expected 24 finite hourly prices",
                    p.len()
                ));
            }
        }
        if !self.constant.is_finite() {
            return Err(format!("constant = {}: expected a number", self.constant));
        }
        Ok(())
    }

    /// The scenario's price as a staircase in time, s.
    pub fn price(&self, s: Scenario) -> Price {
        let profile = match s {
            Scenario::Constant => return Price::Constant(self.constant),
            Scenario::Dynamic => &self.dynamic,
            Scenario::HighlyDynamic => &self.highly_dynamic,
        };
        Price::Series {
            time: (0..HOURS).map(|h| h as f64 * 3600.0).collect(),
            value: (0..HOURS).map(|h| profile[h % 24]).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profiles_repeat_every_day_and_hold_each_hour() {
        let mut hours: Vec<f64> = (0..24).map(|h| h as f64).collect();
        let p = Prices {
            constant: 0.25,
            dynamic: hours.clone(),
            highly_dynamic: {
                hours.reverse();
                hours
            },
        };
        let d = p.price(Scenario::Dynamic);
        let day = 86_400.0;
        assert_eq!(d.at(7.5 * 3600.0), 7.0);
        assert_eq!(d.at(40.0 * day + 23.99 * 3600.0), 23.0);
        assert_eq!(p.price(Scenario::HighlyDynamic).at(3.0 * day + 60.0), 23.0);
        assert_eq!(p.price(Scenario::Constant).at(1e7), 0.25);
        assert_eq!(
            Scenario::parse("highly_dynamic"),
            Some(Scenario::HighlyDynamic)
        );
        assert_eq!(Scenario::parse("cheap"), None);
    }
}
