//! Scales from the data, so that bounds and initial guesses fit the building
//! at hand rather than a textbook house: a steady-state heat-loss regression
//! on daily means gives the heat-loss coefficient `H` (so `R ~ 1/H`), and a
//! one-step regression of the temperature change gives the capacity the air
//! responds with (`C = ts / (dT per joule)`).

use nalgebra::{DMatrix, DVector};

use crate::data::ZoneData;
use crate::params::{ParamSpec, Transform};

/// Used when the data cannot say (no heat input, or a regression that is not physical).
const DEFAULT_H: f64 = 150.0; // W/K, a typical dwelling
const DEFAULT_C: f64 = 1e7; // J/K
const DEFAULT_AW: f64 = 5.0; // m2
const DEFAULT_GAIN: f64 = 100.0; // W per unit of a heating signal

/// The building's orders of magnitude, from its data: what the parameters'
/// bounds and start ranges are scaled by.
#[derive(Debug, Clone, PartialEq)]
pub struct Scales {
    /// Sampling time, s.
    pub ts: f64,
    /// `1/H`, K/W.
    pub resistance: f64,
    /// J/K.
    pub capacity: f64,
    /// Solar aperture, m2.
    pub aperture: f64,
    /// The first measured temperature, degC.
    pub y0: f64,
    /// Gain of a heating signal of unknown scale `U`, W per unit of the signal.
    pub gain: f64,
}

impl Scales {
    /// The scales of one zone's data (defaults where the regressions are
    /// not physical: no heat input, a negative slope).
    pub fn from_data(data: &ZoneData) -> Scales {
        let y0 = data
            .y
            .iter()
            .copied()
            .find(|y| y.is_finite())
            .unwrap_or(20.0);
        let (h, aw) = heat_loss(data).unwrap_or((DEFAULT_H, DEFAULT_AW));
        let capacity = if data.input("Q").is_some() {
            air_capacity(data).unwrap_or(DEFAULT_C)
        } else {
            DEFAULT_C
        };
        let (resistance, gain) = match data.input("Q") {
            Some(_) => (1.0 / h, 1.0),
            None => medium_resistance(data, capacity).unwrap_or((1.0 / DEFAULT_H, DEFAULT_GAIN)),
        };
        Scales {
            ts: data.ts,
            resistance,
            capacity,
            aperture: aw.max(0.1),
            y0,
            gain,
        }
    }

    /// Bounds and start range of a network parameter, by its kind (`R`, `C`, `G` or `A`).
    pub fn network_spec(&self, name: &str) -> ParamSpec {
        if name.starts_with(crate::gains::PARAMETER_PREFIX) {
            return self.gains_spec(name);
        }
        let (lower, upper, transform, start_range) = match &name[..1] {
            "G" => (
                self.gain * 1e-3,
                self.gain * 1e3,
                Transform::Log,
                (self.gain / 10.0, self.gain * 10.0),
            ),
            "R" => (
                self.resistance * 1e-4,
                self.resistance * 1e3,
                Transform::Log,
                (self.resistance / 30.0, self.resistance * 3.0),
            ),
            // Down to 1e-6 of the scale: a node that the data merge into
            // another (a collapsed heater, `Ch Rih` << ts) must reach the
            // nested structure's likelihood from inside the bounds. At 1e-3,
            // the N2 kitchen's TiTeTh stopped 0.007 below its TiTe (`Ch` at
            // 4 kJ/K, 1.6 % of `Ci`). With `R` at least 1e-4 of its scale the
            // fastest node stays near 1e-8 of a sample, where the
            // discretization is still exact (at 1e-13 its rounding raised ln L by 1.5).
            "C" => (
                self.capacity * 1e-6,
                self.capacity * 1e4,
                Transform::Log,
                (self.capacity / 10.0, self.capacity * 100.0),
            ),
            _ => {
                let upper = (self.aperture * 20.0).max(50.0);
                (0.0, upper, Transform::Logit, (0.0, 2.0 * self.aperture))
            }
        };
        ParamSpec {
            name: name.to_string(),
            lower,
            upper,
            transform,
            start_range,
            fixed: None,
        }
    }

    /// A gains profile's coefficient, W per unit of its signal: of either
    /// sign, up to what would hold the zone 20 K above ambient (`20 H`, at
    /// least 500 W), started within a tenth of that around zero.
    fn gains_spec(&self, name: &str) -> ParamSpec {
        let bound = (20.0 / self.resistance).max(500.0);
        ParamSpec {
            name: name.to_string(),
            lower: -bound,
            upper: bound,
            transform: Transform::Logit,
            start_range: (-0.1 * bound, 0.1 * bound),
            fixed: None,
        }
    }

    /// Process-noise intensity of a state, K/sqrt(s): from 0 to 10 K of spread per sample
    /// (a heater node driven by an on/off medium needs that much).
    pub fn process_noise_spec(&self, state: &str) -> ParamSpec {
        let per_step = 1.0 / self.ts.sqrt();
        ParamSpec {
            name: format!("sigma_{state}"),
            lower: 0.0,
            upper: 10.0 * per_step,
            transform: Transform::Logit,
            start_range: (1e-3 * per_step, 0.3 * per_step),
            fixed: None,
        }
    }

    /// Measurement-noise standard deviation, K.
    pub fn measurement_noise_spec(&self) -> ParamSpec {
        ParamSpec {
            name: "sigma_y".into(),
            lower: 0.0,
            upper: 2.0,
            transform: Transform::Logit,
            start_range: (0.01, 0.5),
            fixed: None,
        }
    }

    /// Initial state, degC, started near the first measurement.
    pub fn initial_state_spec(&self, state: &str) -> ParamSpec {
        ParamSpec {
            name: format!("x0_{state}"),
            lower: -50.0,
            upper: 100.0,
            transform: Transform::None,
            start_range: (self.y0 - 1.0, self.y0 + 1.0),
            fixed: None,
        }
    }
}

/// Least squares `x = argmin |M x - v|`, or `None` if it is not well posed.
fn least_squares(rows: &[Vec<f64>], v: &[f64]) -> Option<DVector<f64>> {
    let k = rows.first()?.len();
    if rows.len() < k + 1 {
        return None;
    }
    // nalgebra's SVD can loop forever on NaN: refuse non-finite data up front.
    if rows.iter().flatten().chain(v).any(|x| !x.is_finite()) {
        return None;
    }
    let m = DMatrix::from_fn(rows.len(), k, |i, j| rows[i][j]);
    let x = m
        .svd(true, true)
        .solve(&DVector::from_column_slice(v), 1e-12)
        .ok()?;
    x.iter().all(|x| x.is_finite()).then_some(x)
}

/// `Q = H (Ti - Ta) - Aw Isol` on daily means (on samples if under three days):
/// `(H, Aw)`, if the data has a heat-flow input and `H` comes out positive.
fn heat_loss(data: &ZoneData) -> Option<(f64, f64)> {
    let (q, ta) = (data.input("Q")?, data.input("Ta")?);
    let isol = data.input("Isol");
    let per_day = ((86_400.0 / data.ts).round() as usize).max(1);
    let window = if data.len() >= 3 * per_day {
        per_day
    } else {
        1
    };
    let (mut rows, mut rhs) = (Vec::new(), Vec::new());
    for start in (0..data.len()).step_by(window) {
        let idx: Vec<usize> = (start..(start + window).min(data.len()))
            .filter(|&i| data.y[i].is_finite())
            .collect();
        if idx.is_empty() {
            continue;
        }
        let mean =
            |f: &dyn Fn(usize) -> f64| idx.iter().map(|&i| f(i)).sum::<f64>() / idx.len() as f64;
        let dt = mean(&|i| data.y[i] - ta[i]);
        let mut row = vec![dt];
        if let Some(s) = isol {
            row.push(-mean(&|i| s[i]));
        }
        rows.push(row);
        rhs.push(mean(&|i| q[i]));
    }
    let x = least_squares(&rows, &rhs)?;
    let h = x[0];
    let aw = if x.len() > 1 { x[1] } else { DEFAULT_AW };
    (h > 0.0).then_some((h, if aw > 0.0 { aw } else { DEFAULT_AW }))
}

/// `dTi = a (Ta - Ti) + b Q + c Isol` over one step: `C = ts / b`.
fn air_capacity(data: &ZoneData) -> Option<f64> {
    let beta = one_step(data, "Q")?;
    let c = data.ts / beta;
    (c.is_finite() && c > 0.0).then_some(c)
}

/// With a heating medium or a heating signal instead of a heat flow, from
/// `dTi = a (Ta - Ti) + b (Thm - Ti)` or `a (Ta - Ti) + b U` over one step:
/// `R = ts / (a C)` for the ambient coupling, and the signal's gain `b C / ts`.
fn medium_resistance(data: &ZoneData, capacity: f64) -> Option<(f64, f64)> {
    let ta = data.input("Ta")?;
    let (mut rows, mut rhs) = (Vec::new(), Vec::new());
    for k in 0..data.len().saturating_sub(1) {
        let (y, yn) = (data.y[k], data.y[k + 1]);
        if !(y.is_finite() && yn.is_finite()) {
            continue;
        }
        let heating = match (data.input("Thm"), data.input("U")) {
            (Some(t), _) => t[k] - y,
            (None, Some(u)) => u[k],
            (None, None) => 0.0,
        };
        rows.push(vec![ta[k] - y, heating]);
        rhs.push(yn - y);
    }
    let x = least_squares(&rows, &rhs)?;
    let r = data.ts / (x[0] * capacity);
    let gain = x[1] * capacity / data.ts;
    let gain = if gain.is_finite() && gain > 0.0 {
        gain
    } else {
        DEFAULT_GAIN
    };
    (r.is_finite() && r > 0.0).then_some((r, gain))
}

/// The coefficient of input `name` in the one-step regression of the temperature change.
fn one_step(data: &ZoneData, name: &str) -> Option<f64> {
    let (x, ta) = (data.input(name)?, data.input("Ta")?);
    let isol = data.input("Isol");
    let (mut rows, mut rhs) = (Vec::new(), Vec::new());
    for k in 0..data.len().saturating_sub(1) {
        let (y, yn) = (data.y[k], data.y[k + 1]);
        if !(y.is_finite() && yn.is_finite()) {
            continue;
        }
        let mut row = vec![ta[k] - y, x[k]];
        if let Some(s) = isol {
            row.push(s[k]);
        }
        rows.push(row);
        rhs.push(yn - y);
    }
    let beta = least_squares(&rows, &rhs)?[1];
    (beta > 0.0).then_some(beta)
}
