//! What the closed-loop figures show, taken from the records of a
//! deploy-mpc run: the zone temperatures, the heat and the comfort bounds
//! per row, the daily heat and discomfort per controller, the week to show
//! (the one with the most MPC discomfort unless one is asked for), and the
//! temperatures of the occupied hours measured from their lower bound.
//! Pure arithmetic, tested here; the drawing is in `report::deploy`.

use fsid_base::signals::Kind;
use mpc::comfort::ComfortSchedule;
use mpc::simulation::Record;

/// One controller's run as the figures read it: one value per recorded row.
pub struct Trace {
    pub name: String,
    /// s, in the weather year's seconds.
    pub time: Vec<f64>,
    /// How long each row's heat was held, s.
    pub held: Vec<f64>,
    /// degC, per zone.
    pub temps: Vec<Vec<f64>>,
    /// kW, per zone.
    pub heat_kw: Vec<Vec<f64>>,
    /// The comfort bounds in force at each row, degC.
    pub low: Vec<f64>,
    pub high: Vec<f64>,
    /// Whether the row falls in an occupied period.
    pub occupied: Vec<bool>,
}

impl Trace {
    /// The rows of `record`, the columns `T_<zone>` and `Q_<zone>` (W).
    pub fn new(name: &str, record: &Record, zones: &[String], comfort: &ComfortSchedule) -> Self {
        let col = |n: &str| {
            record
                .column(n)
                .unwrap_or_else(|| vec![f64::NAN; record.rows.len()])
        };
        let time = col("time");
        let night = comfort.unoccupied();
        let bounds: Vec<(f64, f64)> = time.iter().map(|t| comfort.at(*t)).collect();
        Self {
            name: name.to_string(),
            held: held(&time),
            temps: zones
                .iter()
                .map(|z| col(&Kind::Temperature.of(z)))
                .collect(),
            heat_kw: zones
                .iter()
                .map(|z| col(&Kind::Heat.of(z)).iter().map(|q| q / 1000.0).collect())
                .collect(),
            low: bounds.iter().map(|b| b.0).collect(),
            high: bounds.iter().map(|b| b.1).collect(),
            occupied: bounds.iter().map(|b| *b != night).collect(),
            time,
        }
    }

    /// Kelvin hours outside the bounds in row `i`, summed over the zones.
    fn discomfort(&self, i: usize) -> f64 {
        self.temps
            .iter()
            .map(|t| {
                let below = (self.low[i] - t[i]).max(0.0);
                let above = (t[i] - self.high[i]).max(0.0);
                if t[i].is_finite() {
                    (below + above) * self.held[i] / 3600.0
                } else {
                    0.0
                }
            })
            .sum()
    }

    /// kWh of heat in row `i`, summed over the zones.
    fn energy(&self, i: usize) -> f64 {
        self.heat_kw
            .iter()
            .map(|q| if q[i].is_finite() { q[i] } else { 0.0 })
            .sum::<f64>()
            * self.held[i]
            / 3600.0
    }

    /// The heat and the discomfort of every day the run touches.
    pub fn daily(&self) -> Daily {
        let mut d = Daily::default();
        for i in 0..self.time.len() {
            let day = (self.time[i] / 86_400.0).floor() * 86_400.0;
            if d.start.last() != Some(&day) {
                d.start.push(day);
                d.heat_kwh.push(0.0);
                d.discomfort_kh.push(0.0);
            }
            *d.heat_kwh.last_mut().expect("pushed") += self.energy(i);
            *d.discomfort_kh.last_mut().expect("pushed") += self.discomfort(i);
        }
        d
    }

    /// `T - T_low` of every zone in the occupied rows, K.
    pub fn occupied_margins(&self) -> Vec<Vec<f64>> {
        self.temps
            .iter()
            .map(|t| {
                (0..t.len())
                    .filter(|i| self.occupied[*i] && t[*i].is_finite())
                    .map(|i| t[i] - self.low[i])
                    .collect()
            })
            .collect()
    }

    /// This trace averaged over the intervals `[times[k], times[k+1])` (the
    /// last as long as the one before): a thermostat recorded every minute
    /// shown on the MPC's grid.
    pub fn on_grid(&self, times: &[f64]) -> Trace {
        let ends: Vec<f64> = times.iter().zip(held(times)).map(|(t, h)| t + h).collect();
        let mean = |v: &[f64]| -> Vec<f64> {
            let mut out = vec![(0.0, 0usize); times.len()];
            let mut k = 0;
            for (t, x) in self.time.iter().zip(v) {
                while k < times.len() && *t >= ends[k] {
                    k += 1;
                }
                if k < times.len() && *t >= times[k] && x.is_finite() {
                    out[k].0 += x;
                    out[k].1 += 1;
                }
            }
            out.iter()
                .map(|(s, n)| if *n > 0 { s / *n as f64 } else { f64::NAN })
                .collect()
        };
        Trace {
            name: self.name.clone(),
            time: times.to_vec(),
            held: held(times),
            temps: self.temps.iter().map(|v| mean(v)).collect(),
            heat_kw: self.heat_kw.iter().map(|v| mean(v)).collect(),
            low: Vec::new(),
            high: Vec::new(),
            occupied: Vec::new(),
        }
    }

    /// The rows in `[from, to)`.
    pub fn rows_in(&self, from: f64, to: f64) -> std::ops::Range<usize> {
        let a = self.time.partition_point(|t| *t < from);
        let b = self.time.partition_point(|t| *t < to);
        a..b
    }
}

/// How long each row holds: to the next row, the last as long as the one before.
fn held(time: &[f64]) -> Vec<f64> {
    let mut h: Vec<f64> = time.windows(2).map(|w| w[1] - w[0]).collect();
    if let Some(last) = h.last().copied().or(Some(0.0)) {
        if !time.is_empty() {
            h.push(last);
        }
    }
    h
}

/// Per day (starting at midnight, in the weather year's seconds).
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Daily {
    pub start: Vec<f64>,
    pub heat_kwh: Vec<f64>,
    pub discomfort_kh: Vec<f64>,
}

/// The first day of the seven consecutive days with the most discomfort
/// (the first such week on a tie; the first day when the run is shorter).
pub fn worst_week(daily: &Daily) -> Option<f64> {
    let n = daily.start.len();
    if n == 0 {
        return None;
    }
    let days = 7.min(n);
    (0..=n.checked_sub(days)?)
        .map(|i| (i, daily.discomfort_kh[i..i + days].iter().sum::<f64>()))
        .fold(None, |best: Option<(usize, f64)>, (i, s)| match best {
            Some((_, b)) if b >= s => best,
            _ => Some((i, s)),
        })
        .map(|(i, _)| daily.start[i])
}

/// The lowest, the 25th, 50th and 75th percentiles and the highest (linear
/// between order statistics): the whiskers show whether a zone ever fell below.
pub fn quantiles(values: &[f64]) -> Option<[f64; 5]> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let at = |p: f64| {
        let x = p * (v.len() - 1) as f64;
        let (lo, hi) = (x.floor() as usize, x.ceil() as usize);
        v[lo] + (v[hi] - v[lo]) * (x - lo as f64)
    };
    Some([v[0], at(0.25), at(0.5), at(0.75), v[v.len() - 1]])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(step: f64, rows: usize, t: impl Fn(f64) -> f64, q: f64) -> Record {
        Record {
            columns: vec!["time".into(), "T_a".into(), "Q_a".into()],
            rows: (0..rows)
                .map(|i| {
                    let time = i as f64 * step;
                    vec![time, t(time), q]
                })
                .collect(),
        }
    }

    #[test]
    fn daily_heat_is_the_held_heat_of_each_day() {
        // 2 kW held for two days of hourly rows: 48 kWh a day.
        let r = record(3600.0, 48, |_| 22.0, 2000.0);
        let d = Trace::new("x", &r, &["a".into()], &ComfortSchedule::default()).daily();
        assert_eq!(d.start, vec![0.0, 86_400.0]);
        for kwh in d.heat_kwh {
            assert!((kwh - 48.0).abs() < 1e-9, "{kwh}");
        }
    }

    #[test]
    fn discomfort_is_kelvin_hours_below_the_bound() {
        // 1 K below the night bound (17 degC by default) for all of a day.
        let comfort = ComfortSchedule::default();
        let night = comfort.night.low;
        let r = record(3600.0, 24, |_| night - 1.0, 0.0);
        let tr = Trace::new("x", &r, &["a".into()], &comfort);
        // Occupied hours have the higher day bound: at least 24 K h.
        let d = tr.daily();
        assert!(d.discomfort_kh[0] >= 24.0 - 1e-9, "{:?}", d.discomfort_kh);
        let margins = tr.occupied_margins();
        assert!(margins[0].iter().all(|m| *m < -1.0 + 1e-9));
        assert!(!margins[0].is_empty());
    }

    #[test]
    fn the_worst_week_is_found_by_its_sum() {
        let mut d = Daily::default();
        for i in 0..20 {
            d.start.push(i as f64 * 86_400.0);
            d.heat_kwh.push(0.0);
            d.discomfort_kh
                .push(if (9..12).contains(&i) { 5.0 } else { 0.1 });
        }
        // Days 5..12 and 6..13 ... all hold the three bad days; the first wins.
        assert_eq!(worst_week(&d), Some(5.0 * 86_400.0));
        assert_eq!(worst_week(&Daily::default()), None);
    }

    #[test]
    fn a_minute_record_averages_onto_hours() {
        let r = record(60.0, 120, |t| t / 60.0, 1000.0);
        let tr = Trace::new("x", &r, &["a".into()], &ComfortSchedule::default());
        let g = tr.on_grid(&[0.0, 3600.0]);
        // The mean of 0..59 and of 60..119.
        assert!((g.temps[0][0] - 29.5).abs() < 1e-9);
        assert!((g.temps[0][1] - 89.5).abs() < 1e-9);
        assert!((g.heat_kw[0][1] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn quantiles_of_a_ramp() {
        let v: Vec<f64> = (0..=100).map(f64::from).collect();
        assert_eq!(quantiles(&v), Some([0.0, 25.0, 50.0, 75.0, 100.0]));
        assert_eq!(quantiles(&[f64::NAN]), None);
    }
}
