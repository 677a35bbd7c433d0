//! The price of heat, per kWh: constant (the paper's 1), or a series in
//! which each value holds from its time until the next.

#[derive(Debug, Clone, PartialEq)]
pub enum Price {
    Constant(f64),
    Series { time: Vec<f64>, value: Vec<f64> },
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
}
