//! The price of heat, per kWh: constant (the paper's 1), a daily two-tier
//! tariff, a daily hourly profile, or a series in which each value holds
//! from its time until the next; and BOPTEST's electricity price scenarios
//! ([`Scenario`], [`Prices`]), for `deploy-mpc` and the `boptest` crate alike.

/// The price of heat at a time, per kWh.
#[derive(Debug, Clone, PartialEq)]
pub enum Price {
    /// The same price at all times.
    Constant(f64),
    /// `day` from `from` to `to` (hours of the day) every day, `night` otherwise.
    DayNight {
        /// The price from `from` to `to`.
        day: f64,
        /// The price otherwise.
        night: f64,
        /// The hour of the day the day price starts.
        from: f64,
        /// The hour it ends.
        to: f64,
    },
    /// Each value from its time until the next.
    Series {
        /// s, increasing.
        time: Vec<f64>,
        /// The price from each time on.
        value: Vec<f64>,
    },
    /// A price per hour of the day (24 values, 00:00-01:00 first), every day.
    Daily(Vec<f64>),
}

/// BOPTEST's three electricity price scenarios (`constant`, `dynamic`,
/// `highly_dynamic`), fsid's one price module: `deploy-mpc --price` and the
/// `boptest` crate's test cases ([`Prices`]) both take them from here.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scenario {
    /// 0.2535 EUR/kWh at every hour.
    Constant,
    /// 0.2666 EUR/kWh from 7:00 to 22:00, 0.2383 from 22:00 to 7:00.
    Dynamic,
    /// [`HIGHLY_DYNAMIC`]: an hourly day-ahead-like profile.
    HighlyDynamic,
}

/// The `highly_dynamic` scenario's price per hour of the day, 00:00-01:00
/// first, EUR/kWh. BOPTEST's own `highly_dynamic` is a year of Belpex
/// day-ahead prices (2019), which fsid does not ship; this profile is
/// fsid's, not market data: BOPTEST's 0.20 EUR/kWh of network fees and taxes
/// plus an energy part of the shape of a winter weekday on a European
/// day-ahead market (a trough of 43 EUR/MWh at 3:00, a morning peak of 97 at
/// 8:00, a midday dip, the day's peak of 112 at 18:00), the same every day.
/// Give the real series as a file (`--price FILE`).
pub const HIGHLY_DYNAMIC: [f64; 24] = [
    0.252, 0.248, 0.245, 0.243, 0.244, 0.250, 0.265, 0.288, 0.297, 0.290, 0.280, 0.274, 0.270,
    0.268, 0.270, 0.276, 0.288, 0.305, 0.312, 0.300, 0.285, 0.272, 0.263, 0.256,
];

impl Scenario {
    /// Every scenario.
    pub const ALL: [Scenario; 3] = [
        Scenario::Constant,
        Scenario::Dynamic,
        Scenario::HighlyDynamic,
    ];

    /// The name BOPTEST's `/scenario` API gives it.
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Constant => "constant",
            Scenario::Dynamic => "dynamic",
            Scenario::HighlyDynamic => "highly_dynamic",
        }
    }

    /// The scenario BOPTEST names `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }

    /// BOPTEST's forecast point of the scenario's price.
    pub fn point(self) -> &'static str {
        match self {
            Scenario::Constant => "PriceElectricPowerConstant",
            Scenario::Dynamic => "PriceElectricPowerDynamic",
            Scenario::HighlyDynamic => "PriceElectricPowerHighlyDynamic",
        }
    }

    /// The scenario's price, with the values of BOPTEST's `bestest_hydronic`
    /// test case documentation (ibpsa/project1-boptest,
    /// `testcases/bestest_hydronic/doc/index.html`, "Energy Pricing"), each
    /// with 0.20 EUR/kWh of transmission fees and taxes; `highly_dynamic`
    /// is [`HIGHLY_DYNAMIC`].
    pub fn price(self) -> Price {
        match self {
            Scenario::Constant => Price::Constant(0.2535),
            Scenario::Dynamic => Price::DayNight {
                day: 0.2666,
                night: 0.2383,
                from: 7.0,
                to: 22.0,
            },
            Scenario::HighlyDynamic => Price::Daily(HIGHLY_DYNAMIC.to_vec()),
        }
    }
}

/// A test case's prices in the three scenarios (the `[prices]` table of a
/// `boptest` test case file): a flat rate and two daily profiles.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Prices {
    /// Per kWh.
    pub constant: f64,
    /// Per kWh, hour 0 to 23 of every day.
    pub dynamic: Vec<f64>,
    /// Per kWh, hour 0 to 23 of every day: the highly dynamic scenario's profile.
    pub highly_dynamic: Vec<f64>,
}

impl Prices {
    /// That every price is finite and each profile 24 hours long, or what is wrong.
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

    /// The scenario's price.
    pub fn price(&self, s: Scenario) -> Price {
        match s {
            Scenario::Constant => Price::Constant(self.constant),
            Scenario::Dynamic => Price::Daily(self.dynamic.clone()),
            Scenario::HighlyDynamic => Price::Daily(self.highly_dynamic.clone()),
        }
    }
}

impl Default for Price {
    fn default() -> Self {
        Price::Constant(1.0)
    }
}

impl Price {
    /// The price at `t`; before the series' first time, its first value.
    pub fn at(&self, t: f64) -> f64 {
        match self {
            Price::Constant(p) => *p,
            Price::DayNight {
                day,
                night,
                from,
                to,
            } => {
                let hour = t.rem_euclid(86_400.0) / 3600.0;
                if *from <= hour && hour < *to {
                    *day
                } else {
                    *night
                }
            }
            Price::Daily(hourly) => {
                let hour = (t.rem_euclid(86_400.0) / 3600.0) as usize;
                hourly[hour.min(hourly.len() - 1)]
            }
            Price::Series { time, value } => {
                let i = time.partition_point(|&x| x <= t);
                value[i.saturating_sub(1)]
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_series_is_a_staircase() {
        let p = Price::Series {
            time: vec![0.0, 3600.0],
            value: vec![0.2, 0.4],
        };
        assert_eq!(
            [p.at(-1.0), p.at(0.0), p.at(3599.0), p.at(3600.0), p.at(1e9)],
            [0.2, 0.2, 0.2, 0.4, 0.4]
        );
    }

    /// BOPTEST's day/night tariff: on-peak 7:00 to 22:00, every day.
    #[test]
    fn the_dynamic_scenario_is_a_day_night_tariff() {
        let p = Scenario::from_name("dynamic").unwrap().price();
        let h = 3600.0;
        let monday = [6.99, 7.0, 21.99, 22.0].map(|x| p.at(x * h));
        assert_eq!(monday, [0.2383, 0.2666, 0.2666, 0.2383]);
        assert_eq!(p.at(5.0 * 86_400.0 + 12.0 * h), 0.2666, "Saturday noon");
        assert_eq!(
            Scenario::from_name("constant").unwrap().price().at(1e6),
            0.2535
        );
        assert_eq!(Scenario::from_name("hourly"), None);
    }

    /// `highly_dynamic`: the profile's hour at any day's clock, and a test
    /// case's profiles likewise.
    #[test]
    fn hourly_profiles_repeat_every_day() {
        let p = Scenario::from_name("highly_dynamic").unwrap().price();
        let h = 3600.0;
        assert_eq!(p.at(3.5 * h), 0.243);
        assert_eq!(p.at(40.0 * 86_400.0 + 18.99 * h), 0.312);
        assert_eq!(p.at(-0.5 * h), 0.256, "the hour before midnight");
        let mut hours: Vec<f64> = (0..24).map(|h| h as f64).collect();
        let case = Prices {
            constant: 0.25,
            dynamic: hours.clone(),
            highly_dynamic: {
                hours.reverse();
                hours
            },
        };
        assert_eq!(case.price(Scenario::Dynamic).at(7.5 * h), 7.0);
        assert_eq!(
            case.price(Scenario::HighlyDynamic)
                .at(3.0 * 86_400.0 + 60.0),
            23.0
        );
        assert_eq!(case.price(Scenario::Constant).at(1e7), 0.25);
    }
}
