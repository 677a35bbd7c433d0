//! `fsid-loop`: the closed loop of the paper's figure 2, apart from any one
//! controller. A [`simulation::Simulation`] owns a [`plant::Plant`] and a
//! [`controller::Controller`] and runs them; comfort bounds ([`comfort`]),
//! energy prices ([`price`]) and BOPTEST's KPIs ([`kpi`]) score the run; the
//! hysteresis [`thermostat`] is the baseline every controller is measured
//! against. It knows no model and no optimizer: the plants (`plants`, the
//! BOPTEST server) depend on this crate alone, and the MPC (`mpc`) is one
//! controller among others.

#![warn(missing_docs)]

pub mod comfort;
pub mod controller;
pub mod kpi;
pub mod plant;
pub mod price;
pub mod simulation;
pub mod thermostat;
