//! A floor under the air node's process noise, chosen by the filter's
//! out-of-sample error. On a record whose unmeasured heat the model does not
//! see, the likelihood may put the air node's process noise near zero and
//! the measurement noise up: the filter then trusts the model, its gain
//! vanishes, and its estimate drifts from the true air with the model's
//! error (the hall of `fsid excite --days 28 --seed 3`, fitted hourly, 0.39
//! K from the truth out of sample against the sensor's 0.32). The estimate
//! is kept; the noise the filter runs with (validation, the controller) is
//! raised where a larger one predicts the validation window's readings one
//! step ahead better: the innovations are the one error a filter can be
//! scored by on measured data alone. The candidates are per-sample standard
//! deviations of the air's noise, [`CANDIDATES`]; a candidate is taken only
//! where it lowers the one-step RMSE by more than [`GAIN`] (the estimate is
//! the likelihood's: a floor has to earn its place).

use std::ops::Range;

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::discretize::Hold;
use crate::model::FilterNoise;
use crate::statespace::StateSpace;
use crate::validation;

/// The air node's process noise tried, K per sample (standard deviation).
pub const CANDIDATES: [f64; 8] = [0.005, 0.01, 0.02, 0.04, 0.08, 0.16, 0.32, 0.64];

/// The share by which the one-step RMSE must fall for a floor to be taken.
pub const GAIN: f64 = 0.01;

/// A floor taken: what the likelihood gave, what the filter runs with, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NoiseFloor {
    /// The state floored (the air node, `Ti`).
    pub state: String,
    /// Its process noise as estimated, K/sqrt(s).
    pub estimated: f64,
    /// As the filter runs it, K/sqrt(s).
    pub floor: f64,
    /// The one-step RMSE over the validation window with the estimate, K.
    pub rmse_one_step_estimated: f64,
    /// The same with the floor, K.
    pub rmse_one_step_floor: f64,
}

/// The one-step RMSE over `validation` of the filter with `noise`.
fn one_step(
    ss: &StateSpace,
    noise: &FilterNoise,
    data: &Scored,
    validate: &Range<usize>,
) -> Option<f64> {
    validation::scores(
        ss,
        noise,
        data.holds,
        data.ts,
        data.u,
        data.y,
        data.train.clone(),
        validate.clone(),
    )
    .ok()
    .map(|v| v.scores.rmse_one_step)
    .filter(|r| r.is_finite())
}

/// A zone's record as the scores take it.
pub struct Scored<'a> {
    /// How each input is held.
    pub holds: &'a [Hold],
    /// Sampling time, s.
    pub ts: f64,
    /// Inputs, one column per sample.
    pub u: &'a DMatrix<f64>,
    /// The measured output.
    pub y: &'a [f64],
    /// The training window.
    pub train: Range<usize>,
}

/// The noise the filter of `ss` runs with: `noise`, its air node's process
/// noise raised to the candidate that predicts `validate` best where that
/// earns [`GAIN`]; `None` where nothing is raised (no air node `Ti`, no
/// window out of the training one, or no candidate better).
pub fn floor(
    ss: &StateSpace,
    noise: &FilterNoise,
    data: &Scored,
    validate: Range<usize>,
) -> Option<(FilterNoise, NoiseFloor)> {
    let air = ss.states.iter().position(|s| s == "Ti")?;
    if validate == data.train || validate.is_empty() {
        return None;
    }
    let estimated = noise.qc[(air, air)].max(0.0).sqrt();
    let base = one_step(ss, noise, data, &validate)?;
    let mut best: Option<(f64, f64)> = None;
    for per_sample in CANDIDATES {
        let sigma = per_sample / data.ts.sqrt();
        if sigma <= estimated {
            continue;
        }
        let mut trial = noise.clone();
        trial.qc[(air, air)] = sigma * sigma;
        if let Some(r) = one_step(ss, &trial, data, &validate) {
            if best.is_none_or(|(_, b)| r < b) {
                best = Some((sigma, r));
            }
        }
    }
    let (sigma, rmse) = best.filter(|(_, r)| *r < base * (1.0 - GAIN))?;
    let mut floored = noise.clone();
    floored.qc[(air, air)] = sigma * sigma;
    Some((
        floored,
        NoiseFloor {
            state: ss.states[air].clone(),
            estimated,
            floor: sigma,
            rmse_one_step_estimated: base,
            rmse_one_step_floor: rmse,
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};

    /// One room, C dT/dt = (Ta - T) / R + Q + G, hourly, where G (0 or 100
    /// W, changing every few hours at random) is heat the model does not
    /// know, measured with 0.3 K of noise. With the likelihood's extreme, no
    /// process noise at all, the filter simulates its model; the floor has
    /// the estimate follow the readings, and its error against the true air
    /// (the simulation's, independent of any filter) falls below the
    /// sensor's.
    #[test]
    fn a_floor_has_the_filter_follow_the_true_air() {
        let (c, r, ts, n) = (2e6, 0.005, 3600.0, 24 * 28);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let noise = Normal::new(0.0, 0.3).unwrap();
        let ss = StateSpace {
            a: DMatrix::from_element(1, 1, -1.0 / (r * c)),
            b: DMatrix::from_row_slice(1, 2, &[1.0 / c, 1.0 / (r * c)]),
            c: DMatrix::from_element(1, 1, 1.0),
            d: DMatrix::zeros(1, 2),
            states: vec!["Ti".into()],
            inputs: vec!["Q".into(), "Ta".into()],
            outputs: vec!["T".into()],
        };
        let decay = (-ts / (r * c)).exp();
        let (mut t, mut g) = (20.0, 0.0);
        let (mut u, mut truth, mut y) = (DMatrix::zeros(2, n), vec![], vec![]);
        for k in 0..n {
            let ta = 5.0 + 3.0 * (k as f64 * std::f64::consts::TAU / 24.0).sin();
            let q = if (k / 5) % 2 == 0 { 3000.0 } else { 2000.0 };
            if k % 7 == 0 {
                g = if rand::Rng::random_bool(&mut rng, 0.5) {
                    100.0
                } else {
                    0.0
                };
            }
            truth.push(t);
            y.push(t + noise.sample(&mut rng));
            u[(0, k)] = q;
            u[(1, k)] = ta;
            let eq = ta + r * (q + g);
            t = eq + (t - eq) * decay;
        }
        let identified = FilterNoise {
            qc: DMatrix::zeros(1, 1),
            r: 0.09,
            x0: vec![20.0],
            p0: DMatrix::from_element(1, 1, 1.0),
        };
        let data = Scored {
            holds: &[],
            ts,
            u: &u,
            y: &y,
            train: 0..n / 2,
        };
        let validate = n / 2..n;
        let (floored, why) = floor(&ss, &identified, &data, validate.clone()).expect("a floor");
        assert!(why.floor > 0.0 && why.rmse_one_step_floor < why.rmse_one_step_estimated);
        let against_truth = |noise: &FilterNoise| {
            let v = validation::scores(&ss, noise, &[], ts, &u, &y, 0..n / 2, validate.clone())
                .unwrap();
            let e: Vec<f64> = v
                .updated
                .iter()
                .zip(&truth[n / 2..])
                .map(|(a, b)| a - b)
                .collect();
            validation::rms(&e)
        };
        let sensor = validation::rms(
            &y[n / 2..]
                .iter()
                .zip(&truth[n / 2..])
                .map(|(a, b)| a - b)
                .collect::<Vec<_>>(),
        );
        let (before, after) = (against_truth(&identified), against_truth(&floored));
        assert!(
            before > sensor,
            "the case is meant to drift: {before} against {sensor}"
        );
        assert!(after < sensor, "{after} K against the sensor's {sensor} K");
        // A record the model explains (no unknown heat): nothing is raised.
        let clean: Vec<f64> = {
            let mut t = 20.0;
            (0..n)
                .map(|k| {
                    let now = t;
                    let eq = u[(1, k)] + r * u[(0, k)];
                    t = eq + (t - eq) * decay;
                    now + noise.sample(&mut rng)
                })
                .collect()
        };
        let data = Scored { y: &clean, ..data };
        assert!(floor(&ss, &identified, &data, validate).is_none());
    }
}
