//! The price of heat, per kWh: constant (the paper's 1), a daily two-tier
//! tariff, or a series in which each value holds from its time until the
//! next; and BOPTEST's electricity price scenarios ([`Scenario`]).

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
}

/// BOPTEST's electricity price scenarios, with the values of its
/// `bestest_hydronic` test case documentation (ibpsa/project1-boptest,
/// `testcases/bestest_hydronic/doc/index.html`, "Energy Pricing"): each
/// includes 0.20 EUR/kWh of transmission fees and taxes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scenario {
    /// 0.2535 EUR/kWh at every hour.
    Constant,
    /// 0.2666 EUR/kWh from 7:00 to 22:00, 0.2383 from 22:00 to 7:00.
    Dynamic,
}

impl Scenario {
    /// Every scenario.
    pub const ALL: [Scenario; 2] = [Scenario::Constant, Scenario::Dynamic];

    /// The name BOPTEST's `/scenario` API gives it.
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Constant => "constant",
            Scenario::Dynamic => "dynamic",
        }
    }

    /// The scenario BOPTEST names `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }

    /// The scenario's price.
    pub fn price(self) -> Price {
        match self {
            Scenario::Constant => Price::Constant(0.2535),
            Scenario::Dynamic => Price::DayNight {
                day: 0.2666,
                night: 0.2383,
                from: 7.0,
                to: 22.0,
            },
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
}
