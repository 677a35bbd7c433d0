//! Offset-free estimation (Pannocchia and Rawlings 2003; Maeder, Borrelli
//! and Morari 2009): the heat the model does not see, as states of the
//! controller's model. With [`Disturbance::Integrating`] each zone gets a
//! state `Qd_<zone>`, W: heat into its air node that no input measures
//! (people, appliances, sun the pyranometer misses, a heater nobody
//! logged), a random walk:
//!
//! ```text
//! d/dt [x]   [A  E] [x]   [B]       [w]            E[:, z] = e(Ti_z) / Ci_z
//!      [q] = [0  0] [q] + [0] u  +  [v],    y = [C 0] [x; q]
//! ```
//!
//! The observer estimates `q` with the temperatures (its Kalman filter runs
//! on this model), and the LP plans on the same model, whose `q` rows are
//! the identity over a step: the plan holds the estimate over the horizon
//! and heats for the house as the readings show it. One disturbance per
//! output and an observable augmented pair (checked: each zone's
//! disturbance reaches its own output at steady state) leave no steady
//! offset against the bound the plan keeps. This module owns the augmented
//! model; [`crate::controllers::from_model`] discretizes and wires it.

use fsid_base::signals::Kind;
use identify::controller_model::AirNode;
use identify::statespace::StateSpace;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::settings::MpcSettings;

/// The unmeasured heat the controller's model carries. With the `clap`
/// feature a `clap::ValueEnum`: `--disturbance`'s values are the names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Disturbance {
    /// None: the identified model as it is (the paper's).
    #[default]
    None,
    /// A random-walk heat per zone into its air node, `Qd_<zone>`, W.
    Integrating,
}

impl Disturbance {
    /// Its name on the command line and in `kpis.json`.
    pub fn name(self) -> &'static str {
        match self {
            Disturbance::None => "none",
            Disturbance::Integrating => "integrating",
        }
    }
}

/// The controller's model: the identified states first, then one
/// disturbance state per output (none with [`Disturbance::None`]).
#[derive(Debug, Clone)]
pub struct Augmented {
    /// Continuous, states `[x; q]`; inputs and outputs the identified model's.
    pub state_space: StateSpace,
    /// Continuous process noise, K^2/s for `x`, W^2/s for `q`'s random walk.
    pub process_covariance: DMatrix<f64>,
    /// The identified model's states.
    pub n_model: usize,
}

impl Augmented {
    /// The model of `ss` (process noise `qc`) with the disturbances of
    /// `settings`; `air_nodes` say where each zone's unmeasured heat enters.
    pub fn new(
        ss: &StateSpace,
        qc: &DMatrix<f64>,
        air_nodes: &[AirNode],
        settings: &MpcSettings,
    ) -> Result<Self, String> {
        let n = ss.n_states();
        if settings.disturbance == Disturbance::None {
            return Ok(Self {
                state_space: ss.clone(),
                process_covariance: qc.clone(),
                n_model: n,
            });
        }
        let e = entry(ss, air_nodes)?;
        let nd = e.ncols();
        let mut a = DMatrix::zeros(n + nd, n + nd);
        a.view_mut((0, 0), (n, n)).copy_from(&ss.a);
        a.view_mut((0, n), (n, nd)).copy_from(&e);
        let mut b = DMatrix::zeros(n + nd, ss.n_inputs());
        b.view_mut((0, 0), (n, ss.n_inputs())).copy_from(&ss.b);
        let mut c = DMatrix::zeros(ss.n_outputs(), n + nd);
        c.view_mut((0, 0), (ss.n_outputs(), n)).copy_from(&ss.c);
        let mut q = DMatrix::zeros(n + nd, n + nd);
        q.view_mut((0, 0), (n, n)).copy_from(qc);
        let walk = settings.disturbance_noise.powi(2) / 3600.0;
        for i in n..n + nd {
            q[(i, i)] = walk;
        }
        let mut states = ss.states.clone();
        states.extend(ss.outputs.iter().map(|o| Kind::Disturbance.of(zone_of(o))));
        reaches_its_output(ss, &e)?;
        Ok(Self {
            state_space: StateSpace {
                a,
                b,
                c,
                d: ss.d.clone(),
                states,
                inputs: ss.inputs.clone(),
                outputs: ss.outputs.clone(),
            },
            process_covariance: q,
            n_model: n,
        })
    }

    /// The number of disturbance states.
    pub fn n_disturbances(&self) -> usize {
        self.state_space.n_states() - self.n_model
    }

    /// The process noise without the disturbances' own random walk: what
    /// the chance constraints propagate, for the plan holds the estimate
    /// over the horizon (its present uncertainty, in the observer's P, still counts).
    pub fn held_covariance(&self) -> DMatrix<f64> {
        let mut q = self.process_covariance.clone();
        let n = self.n_model;
        let all = q.nrows();
        q.view_mut((n, 0), (all - n, all)).fill(0.0);
        q.view_mut((0, n), (all, all - n)).fill(0.0);
        q
    }

    /// `v` on the diagonal of the identified states, zero for the
    /// disturbances (the observer's added noise is in K, theirs in W).
    pub fn on_model_states(&self, v: f64) -> DMatrix<f64> {
        let all = self.state_space.n_states();
        DMatrix::from_fn(
            all,
            all,
            |i, j| {
                if i == j && i < self.n_model {
                    v
                } else {
                    0.0
                }
            },
        )
    }

    /// The observer's initial state: `temperature` for the identified
    /// states, no unmeasured heat.
    pub fn x0(&self, temperature: f64) -> DVector<f64> {
        DVector::from_fn(self.state_space.n_states(), |i, _| {
            if i < self.n_model {
                temperature
            } else {
                0.0
            }
        })
    }

    /// Its covariance: `p0` K^2 per identified state, `sigma0^2` W^2 per disturbance.
    pub fn p0(&self, p0: f64, sigma0: f64) -> DMatrix<f64> {
        let all = self.state_space.n_states();
        DMatrix::from_fn(all, all, |i, j| match (i == j, i < self.n_model) {
            (false, _) => 0.0,
            (true, true) => p0,
            (true, false) => sigma0 * sigma0,
        })
    }
}

/// `T_living` -> `living`.
fn zone_of(output: &str) -> &str {
    Kind::Temperature.zone(output).unwrap_or(output)
}

/// `E`: per output `T_<zone>`, heat into the zone's air node, K/s per W.
fn entry(ss: &StateSpace, air_nodes: &[AirNode]) -> Result<DMatrix<f64>, String> {
    let mut e = DMatrix::zeros(ss.n_states(), ss.n_outputs());
    for (o, output) in ss.outputs.iter().enumerate() {
        let zone = zone_of(output);
        let node = air_nodes.iter().find(|a| a.zone == zone).ok_or_else(|| {
            format!(
                "the model names no air node for zone `{zone}` (aggregate.air_nodes), which the disturbance state needs"
            )
        })?;
        let s = ss
            .states
            .iter()
            .position(|s| *s == node.state)
            .ok_or_else(|| {
                format!(
                    "zone `{zone}`'s air node {} is not a state of the model",
                    node.state
                )
            })?;
        if !(node.capacity.is_finite() && node.capacity > 0.0) {
            return Err(format!(
                "zone `{zone}`'s air node capacity is {}, expected a positive number of J/K",
                node.capacity
            ));
        }
        e[(s, o)] = 1.0 / node.capacity;
    }
    Ok(e)
}

/// The augmented pair is observable where each disturbance moves the
/// outputs at steady state: `C A^-1 E` (outputs x disturbances) nonsingular.
fn reaches_its_output(ss: &StateSpace, e: &DMatrix<f64>) -> Result<(), String> {
    let lu = ss.a.clone().lu();
    let gain = lu.solve(e).map(|x| &ss.c * x).ok_or(
        "the model has a pure integrator (A singular): no disturbance state can be told from it",
    )?;
    let sv = gain.clone().svd(false, false).singular_values;
    let (largest, smallest) = (sv.max(), sv.min());
    if smallest.is_nan() || smallest <= 1e-9 * largest {
        return Err(
            "the zones' unmeasured heats cannot be told apart by their temperatures (C A^-1 E singular)"
                .into(),
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    /// Two rooms, the first of two states: the heat enters each air node at 1/Ci.
    #[test]
    fn the_heat_enters_each_air_node_and_is_held() {
        let a =
            DMatrix::from_row_slice(3, 3, &[-2e-4, 1e-4, 0.0, 5e-6, -1e-5, 0.0, 0.0, 0.0, -3e-4]);
        let ss = StateSpace {
            a,
            b: DMatrix::from_row_slice(3, 3, &[1e-6, 0.0, 1e-4, 0.0, 0.0, 5e-6, 0.0, 2e-6, 3e-4]),
            c: DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 0.0, 0.0, 0.0, 1.0]),
            d: DMatrix::zeros(2, 3),
            states: names(&["Ti_a", "Te_a", "Ti_b"]),
            inputs: names(&["Q_a", "Q_b", "Ta"]),
            outputs: names(&["T_a", "T_b"]),
        };
        let nodes = vec![
            AirNode {
                zone: "b".into(),
                state: "Ti_b".into(),
                capacity: 5e5,
            },
            AirNode {
                zone: "a".into(),
                state: "Ti_a".into(),
                capacity: 1e6,
            },
        ];
        let s = MpcSettings {
            disturbance: Disturbance::Integrating,
            ..Default::default()
        };
        let m = Augmented::new(&ss, &DMatrix::identity(3, 3), &nodes, &s).unwrap();
        assert_eq!(m.state_space.states[3..], names(&["Qd_a", "Qd_b"]));
        assert_eq!(m.state_space.a[(0, 3)], 1e-6);
        assert_eq!(m.state_space.a[(2, 4)], 2e-6);
        assert_eq!(
            m.state_space.a.row(3).sum() + m.state_space.a.row(4).sum(),
            0.0
        );
        // Over a step the disturbance is held: its rows of exp(A T) are the identity's.
        let d = m.state_space.c2d(3600.0);
        assert!((d.a[(3, 3)] - 1.0).abs() < 1e-14 && d.a[(3, 0)].abs() < 1e-14);
        assert_eq!(
            m.process_covariance[(3, 3)],
            s.disturbance_noise.powi(2) / 3600.0
        );
        assert_eq!(m.held_covariance()[(3, 3)], 0.0);
        assert_eq!(m.held_covariance()[(1, 1)], 1.0);
        let missing = Augmented::new(&ss, &DMatrix::identity(3, 3), &nodes[..1], &s).unwrap_err();
        assert!(missing.contains("zone `a`"), "{missing}");
    }
}
