//! How good is a zone model, and the controller model made of all of them:
//! the four RMSEs of the paper's figure 4, aggregation of the zone models into
//! one block-diagonal state space, and its controllability.

use std::ops::Range;

use fsid_base::graph::{components, groups};
use nalgebra::{Complex, DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::discretize::{held_inputs, Hold};
use crate::kalman::{KalmanError, KalmanFilter};
use crate::model::FilterNoise;
use crate::statespace::{DiscreteStateSpace, StateSpace};

/// The paper's figure 4 for one zone, in K.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Scores {
    /// Pure simulation over the training window from the estimated initial state.
    pub rmse_sim_train: f64,
    /// Pure simulation over the validation window: from the estimated initial
    /// state where it begins where the training window does (`--in-sample`:
    /// then it equals [`Scores::rmse_sim_train`]), else from the Kalman estimate at its first sample.
    pub rmse_sim_validation: f64,
    /// One-step-ahead predictions over the validation window.
    pub rmse_one_step: f64,
    /// The Kalman-updated output over the validation window.
    pub rmse_kalman_updated: f64,
}

/// The scores with the series behind them, for diagnostics and plots.
#[derive(Debug, Clone, PartialEq)]
pub struct Validation {
    /// The RMSEs of the paper's figure 4.
    pub scores: Scores,
    /// `y - C x[k|k-1]` over the validation window.
    pub one_step_residuals: Vec<f64>,
    /// The pure simulation of the validation window.
    pub simulated: Vec<f64>,
    /// The Kalman-updated output `C x[k|k]` over the validation window.
    pub updated: Vec<f64>,
}

/// The initial covariance of a filter started from the first measurement on every state, K^2.
const COLD_START_P0: f64 = 10.0;

/// Score a model on measurements `y` with inputs `u` (ordered as `ss.inputs`,
/// one column per sample). The filter for the validation scores runs from the
/// first sample of the record with every state at the first measurement, so
/// the validation window may lie before or after the training one. Each pure
/// simulation starts from the fit's best estimate of the state at its
/// window's first sample: the estimated initial state `noise.x0` where the
/// window begins where the training window does, else that filter's `x[k|k]`
/// (a window scores the same whichever role it has: on one `--in-sample`
/// house "sim train" was 0.819 K from the estimate, "sim val" 1.367 K from
/// the filter's first update).
#[allow(clippy::too_many_arguments)] // the model, its data and its two windows: one call, no state
pub fn scores(
    ss: &StateSpace,
    noise: &FilterNoise,
    holds: &[Hold],
    ts: f64,
    u: &DMatrix<f64>,
    y: &[f64],
    train: Range<usize>,
    validation: Range<usize>,
) -> Result<Validation, KalmanError> {
    let model = ss.c2d_held(&noise.qc, ts, holds);
    let u = &held_inputs(u, holds);
    let sim_train = simulate(&model.0, &noise.x0, u, train.clone());
    let mut filter = cold_filter(&model, noise, y);
    let (mut one_step, mut updated) = (Vec::new(), Vec::new());
    let mut updated_output = Vec::new();
    let mut x_validation = None;
    for (k, &measured) in y[..validation.end].iter().enumerate() {
        let uk = u.column(k).into_owned();
        let yk = DVector::from_element(1, measured);
        let predicted = filter.output(&uk)[0];
        filter.update(&yk, &uk)?;
        if k == validation.start {
            x_validation = Some(filter.x.clone());
        }
        if k >= validation.start {
            let output = filter.output(&uk)[0];
            one_step.push(measured - predicted);
            updated.push(measured - output);
            updated_output.push(output);
        }
        filter.predict(&uk);
    }
    let x0 = match validation.start == train.start {
        true => DVector::from_column_slice(&noise.x0),
        false => x_validation.expect("validation window inside the record"),
    };
    let sim_validation = simulate(&model.0, x0.as_slice(), u, validation.clone());
    Ok(Validation {
        scores: Scores {
            rmse_sim_train: rmse_against(&sim_train, &y[train]),
            rmse_sim_validation: rmse_against(&sim_validation, &y[validation]),
            rmse_one_step: rms(&one_step),
            rmse_kalman_updated: rms(&updated),
        },
        one_step_residuals: one_step,
        simulated: sim_validation,
        updated: updated_output,
    })
}

/// The Kalman-updated output and the measurement over the validation window
/// against the zone's noise-free temperature there (an emulator's, `Ttrue_<zone>`
/// of `fsid excite`), in K: how well the observer knows the true temperature,
/// beside the sensor's own error. Against the measurement alone, an observer
/// that copies the sensor would score 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AgainstTruth {
    /// RMSE of the Kalman-updated output.
    pub rmse_kalman_updated: f64,
    /// RMSE of the measurement (the noise drawn).
    pub rmse_measured: f64,
}

/// [`AgainstTruth`] of `v` with `measured` and `truth` over its validation window.
pub fn against_truth(v: &Validation, measured: &[f64], truth: &[f64]) -> AgainstTruth {
    let off =
        |series: &[f64]| -> Vec<f64> { series.iter().zip(truth).map(|(s, t)| s - t).collect() };
    AgainstTruth {
        rmse_kalman_updated: rms(&off(&v.updated)),
        rmse_measured: rms(&off(measured)),
    }
}

fn cold_filter(
    model: &(DiscreteStateSpace, DMatrix<f64>),
    noise: &FilterNoise,
    y: &[f64],
) -> KalmanFilter {
    let n = model.0.a.nrows();
    let first = y.iter().copied().find(|v| v.is_finite()).unwrap_or(20.0);
    KalmanFilter::new(
        model.0.clone(),
        model.1.clone(),
        DMatrix::from_element(1, 1, noise.r),
        DVector::from_element(n, first),
        DMatrix::identity(n, n) * COLD_START_P0,
    )
}

/// The output of a pure simulation over `window` from state `x0`.
pub fn simulate(
    model: &DiscreteStateSpace,
    x0: &[f64],
    u: &DMatrix<f64>,
    window: Range<usize>,
) -> Vec<f64> {
    let u = u.columns(window.start, window.len()).into_owned();
    model.simulate(x0, &u).row(0).iter().copied().collect()
}

fn rmse_against(sim: &[f64], y: &[f64]) -> f64 {
    let e: Vec<f64> = sim.iter().zip(y).map(|(s, y)| y - s).collect();
    rms(&e)
}

/// Root mean square over the finite entries.
pub fn rms(e: &[f64]) -> f64 {
    let finite: Vec<f64> = e.iter().copied().filter(|v| v.is_finite()).collect();
    (finite.iter().map(|v| v * v).sum::<f64>() / finite.len().max(1) as f64).sqrt()
}

/// The zone models side by side in continuous time, with their noise: what
/// [`crate::controller_model::Aggregate`] (the controller model) is made
/// from before it is discretized and tested for controllability.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContinuousAggregate {
    /// The zones' continuous models block-diagonal, couplings between
    /// zones closed through the states.
    pub state_space: StateSpace,
    /// Continuous process-noise covariance, K^2/s.
    #[serde(with = "crate::rows")]
    pub process_covariance: DMatrix<f64>,
    /// Measurement-noise covariance of the outputs, K^2.
    #[serde(with = "crate::rows")]
    pub measurement_covariance: DMatrix<f64>,
    /// Every zone's initial state, degC, in state order.
    pub x0: Vec<f64>,
    /// Their covariance, K^2, block diagonal.
    #[serde(with = "crate::rows")]
    pub p0: DMatrix<f64>,
}

/// Put zone models (with named inputs) into one block-diagonal state space.
/// Inputs that only some zones take (their own heating) come first, in zone
/// order; then the inputs every zone shares (`Ta`, `Isol`). An input that is
/// another zone's output (a coupled model's neighbour temperature) is closed
/// through that zone's states: `B u` becomes part of `A x`.
pub fn aggregate(zones: &[(&StateSpace, &FilterNoise)]) -> ContinuousAggregate {
    let mut agg = side_by_side(zones);
    close_couplings(&mut agg.state_space);
    agg
}

/// Fold every input named as an output into `A` (and `C` for `D`), and drop it.
fn close_couplings(ss: &mut StateSpace) {
    while let Some(i) = ss.inputs.iter().position(|name| ss.outputs.contains(name)) {
        let o = ss
            .outputs
            .iter()
            .position(|n| *n == ss.inputs[i])
            .expect("found above");
        let c_row = ss.c.row(o).into_owned();
        ss.a += ss.b.column(i) * &c_row;
        ss.c += ss.d.column(i) * &c_row;
        ss.b = ss.b.clone().remove_column(i);
        ss.d = ss.d.clone().remove_column(i);
        ss.inputs.remove(i);
    }
}

fn side_by_side(zones: &[(&StateSpace, &FilterNoise)]) -> ContinuousAggregate {
    let shared: Vec<String> = zones[0]
        .0
        .inputs
        .iter()
        .filter(|i| zones.iter().all(|(ss, _)| ss.inputs.contains(i)))
        .cloned()
        .collect();
    let mut inputs: Vec<String> = Vec::new();
    for (ss, _) in zones {
        for i in &ss.inputs {
            if !shared.contains(i) && !inputs.contains(i) {
                inputs.push(i.clone());
            }
        }
    }
    inputs.extend(shared);
    let n: usize = zones.iter().map(|(ss, _)| ss.n_states()).sum();
    let p: usize = zones.iter().map(|(ss, _)| ss.n_outputs()).sum();
    let m = inputs.len();
    let mut agg = ContinuousAggregate {
        state_space: StateSpace {
            a: DMatrix::zeros(n, n),
            b: DMatrix::zeros(n, m),
            c: DMatrix::zeros(p, n),
            d: DMatrix::zeros(p, m),
            states: Vec::new(),
            inputs: inputs.clone(),
            outputs: Vec::new(),
        },
        process_covariance: DMatrix::zeros(n, n),
        measurement_covariance: DMatrix::zeros(p, p),
        x0: Vec::new(),
        p0: DMatrix::zeros(n, n),
    };
    let (mut row, mut out) = (0, 0);
    for (ss, noise) in zones {
        let (ni, pi) = (ss.n_states(), ss.n_outputs());
        let s = &mut agg.state_space;
        s.a.view_mut((row, row), (ni, ni)).copy_from(&ss.a);
        s.c.view_mut((out, row), (pi, ni)).copy_from(&ss.c);
        for (j, name) in ss.inputs.iter().enumerate() {
            let col = inputs
                .iter()
                .position(|i| i == name)
                .expect("collected above");
            s.b.view_mut((row, col), (ni, 1)).copy_from(&ss.b.column(j));
            s.d.view_mut((out, col), (pi, 1)).copy_from(&ss.d.column(j));
        }
        s.states.extend(ss.states.iter().cloned());
        s.outputs.extend(ss.outputs.iter().cloned());
        agg.process_covariance
            .view_mut((row, row), (ni, ni))
            .copy_from(&noise.qc);
        agg.p0.view_mut((row, row), (ni, ni)).copy_from(&noise.p0);
        for o in 0..pi {
            agg.measurement_covariance[(out + o, out + o)] = noise.r;
        }
        agg.x0.extend(noise.x0.iter().copied());
        row += ni;
        out += pi;
    }
    agg
}

/// The Popov-Belevitch-Hautus test: `(A, B)` is controllable when
/// `[A - lambda I, B]` has full row rank for every eigenvalue `lambda` of `A`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Controllability {
    /// Whether `margin` is above `tolerance`: the heat reaches every mode.
    pub controllable: bool,
    /// The smallest over all eigenvalues of `sigma_min / sigma_max` of
    /// `[A - lambda I, B]`, with `A` scaled to unit norm and every column of `B` too.
    pub margin: f64,
    /// The margin below which a mode counts as unreachable ([`CONTROLLABILITY_TOLERANCE`]).
    pub tolerance: f64,
    /// The eigenvalue (1/s, real part) whose mode is hardest to reach.
    pub weakest_mode: f64,
}

/// Below this relative singular value a mode counts as unreachable.
pub const CONTROLLABILITY_TOLERANCE: f64 = 1e-8;

/// The PBH test of `(A, B)`, block by block: the aggregate of decoupled
/// zones is block-diagonal, and one test of the whole (an SVD of
/// `n x (n + m)` for each of `n` eigenvalues) grows with `n^4`: 300 zones
/// took 71 s. A left null vector `w` of `[A - lambda I, B]` is zero on every
/// block of which `lambda` is not an eigenvalue, so the blocks are tested
/// apart, except those that share an eigenvalue and an input, which are
/// tested together ([`blocks`]). The margin is the smallest of the blocks',
/// each on its own `A` and `B` scaled as [`pbh`] says.
pub fn controllability(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Controllability {
    let mut worst = (f64::INFINITY, 0.0);
    for states in blocks(a, b) {
        let sub_a = a.select_rows(&states).select_columns(&states);
        let sub_b = b.select_rows(&states);
        let (margin, mode) = pbh(&sub_a, &sub_b);
        if margin < worst.0 {
            worst = (margin, mode);
        }
    }
    Controllability {
        controllable: worst.0 > CONTROLLABILITY_TOLERANCE,
        margin: worst.0,
        tolerance: CONTROLLABILITY_TOLERANCE,
        weakest_mode: worst.1,
    }
}

/// The states in groups to test apart: those `A` couples, joined where two
/// groups have an eigenvalue in common (to a millionth of `A`'s norm) and an
/// input that reaches both.
fn blocks(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Vec<Vec<usize>> {
    let n = a.nrows();
    let mut edges: Vec<(usize, usize)> = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .filter(|&(i, j)| a[(i, j)] != 0.0)
        .collect();
    let coupled = groups(&components(n, edges.iter().copied()));
    let inputs: Vec<Vec<bool>> = coupled
        .iter()
        .map(|g| {
            b.column_iter()
                .map(|c| g.iter().any(|&i| c[i] != 0.0))
                .collect()
        })
        .collect();
    let tolerance = 1e-6 * a.norm();
    let mut modes: Vec<(f64, f64, usize)> = Vec::new();
    for (k, g) in coupled.iter().enumerate() {
        let sub = a.select_rows(g).select_columns(g);
        modes.extend(sub.complex_eigenvalues().iter().map(|l| (l.re, l.im, k)));
    }
    modes.sort_by(|x, y| x.0.total_cmp(&y.0));
    for (i, &(re, im, k)) in modes.iter().enumerate() {
        for &(_, im2, k2) in modes[i + 1..].iter().take_while(|m| m.0 - re <= tolerance) {
            let shared = inputs[k].iter().zip(&inputs[k2]).any(|(p, q)| *p && *q);
            if k != k2 && (im - im2).abs() <= tolerance && shared {
                edges.push((coupled[k][0], coupled[k2][0]));
            }
        }
    }
    groups(&components(n, edges))
}

/// `sigma_min / sigma_max` of `[A - lambda I, B]` at `A`'s eigenvalue where
/// it is smallest, with `A` scaled to unit norm and every column of `B` too,
/// and that eigenvalue's real part (1/s).
fn pbh(a: &DMatrix<f64>, b: &DMatrix<f64>) -> (f64, f64) {
    let n = a.nrows();
    let scale = a.norm().max(f64::MIN_POSITIVE);
    let a = a / scale;
    let columns: Vec<DVector<f64>> = b
        .column_iter()
        .filter(|c| c.norm() > 0.0)
        .map(|c| c.normalize())
        .collect();
    let m = columns.len();
    let mut worst = (f64::INFINITY, 0.0);
    for lambda in a.complex_eigenvalues().iter() {
        let mut pbh = DMatrix::from_element(n, n + m, Complex::new(0.0, 0.0));
        for i in 0..n {
            for j in 0..n {
                pbh[(i, j)] = Complex::new(a[(i, j)], 0.0);
            }
            pbh[(i, i)] -= lambda;
            for (k, c) in columns.iter().enumerate() {
                pbh[(i, n + k)] = Complex::new(c[i], 0.0);
            }
        }
        let sv = pbh.singular_values();
        let ratio = sv.min() / sv.max().max(f64::MIN_POSITIVE);
        if ratio < worst.0 {
            worst = (ratio, lambda.re * scale);
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rc::RcNetwork;

    /// Two one-state zones coupled through `R_T_b` and `R_T_a`: the aggregate
    /// holds the coupling in `A` and no temperature among its inputs.
    #[test]
    fn coupled_zones_are_closed_through_their_states() {
        let zone = |me: &str, other: &str, c: f64, r: f64| {
            let net = RcNetwork::new()
                .node("Ti", "Ci")
                .boundary("Ti", "Ta", "Ria")
                .boundary("Ti", &format!("T_{other}"), "Rn")
                .measure("Ti");
            let mut ss = net.state_space(&[c, 0.01, r]);
            ss.states = vec![format!("Ti_{me}")];
            ss.outputs = vec![format!("T_{me}")];
            ss
        };
        let (a, b) = (zone("a", "b", 2e6, 4e-3), zone("b", "a", 3e6, 5e-3));
        let noise = FilterNoise {
            qc: DMatrix::zeros(1, 1),
            r: 0.01,
            x0: vec![20.0],
            p0: DMatrix::identity(1, 1),
        };
        let agg = aggregate(&[(&a, &noise), (&b, &noise)]);
        let ss = agg.state_space;
        assert_eq!(ss.inputs, ["Ta"]);
        assert!((ss.a[(0, 1)] - 1.0 / (4e-3 * 2e6)).abs() < 1e-18);
        assert!((ss.a[(1, 0)] - 1.0 / (5e-3 * 3e6)).abs() < 1e-18);
        assert!((ss.a[(0, 0)] - a.a[(0, 0)]).abs() < 1e-18);
    }

    #[test]
    fn a_mode_no_input_reaches_is_uncontrollable() {
        let a =
            DMatrix::from_row_slice(3, 3, &[-2e-4, 1e-4, 0.0, 1e-4, -3e-4, 0.0, 0.0, 0.0, -1e-5]);
        let b = DMatrix::from_row_slice(3, 2, &[1e-6, 2e-5, 0.0, 0.0, 0.0, 0.0]);
        let c = controllability(&a, &b);
        assert!(!c.controllable, "{c:?}");
        assert!((c.weakest_mode + 1e-5).abs() < 1e-12);
        // Coupling the third state to the first makes it reachable.
        let mut a2 = a.clone();
        a2[(2, 0)] = 5e-6;
        a2[(2, 2)] = -1.5e-5;
        assert!(controllability(&a2, &b).controllable);
    }

    /// Two equal one-state zones that only one input reaches cannot be
    /// steered apart (their difference is no input's), though each alone can:
    /// the blocks that share an eigenvalue and an input are tested together.
    #[test]
    fn equal_blocks_behind_one_input_are_tested_together() {
        let a = DMatrix::from_row_slice(2, 2, &[-1e-4, 0.0, 0.0, -1e-4]);
        let shared = DMatrix::from_row_slice(2, 1, &[1e-6, 1e-6]);
        assert!(!controllability(&a, &shared).controllable);
        let own = DMatrix::from_row_slice(2, 2, &[1e-6, 0.0, 0.0, 1e-6]);
        assert!(controllability(&a, &own).controllable);
        let unequal = DMatrix::from_row_slice(2, 2, &[-1e-4, 0.0, 0.0, -2e-4]);
        assert!(controllability(&unequal, &shared).controllable);
    }

    /// A block-diagonal aggregate gives the margin of its worst block, and
    /// a thousand decoupled zones (each its own heat input and the shared
    /// ambient) are tested block by block.
    #[test]
    fn decoupled_zones_are_tested_block_by_block() {
        let n = 1000;
        let a = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                -1e-4 * (1.0 + i as f64 / n as f64)
            } else {
                0.0
            }
        });
        let b = DMatrix::from_fn(n, n + 1, |i, j| {
            if j == n {
                5e-5
            } else if j == i {
                1e-6
            } else {
                0.0
            }
        });
        assert_eq!(blocks(&a, &b).len(), n);
        let c = controllability(&a, &b);
        assert!(c.controllable, "{c:?}");
        let mut b0 = b.clone();
        b0[(7, 7)] = 0.0;
        b0[(7, n)] = 0.0;
        let c = controllability(&a, &b0);
        assert!(!c.controllable);
        assert!((c.weakest_mode - a[(7, 7)]).abs() < 1e-12, "{c:?}");
    }
}
