//! `mpc`: the model predictive controller of the paper's figure 2 over an
//! identified model: a [`predictor::Predictor`] (weather and price over the
//! horizon), an [`observer::Observer`] (the Kalman filter of `identify`) and
//! the LP of `fsid-lp` make one controller ([`controllers::mpc::Mpc`]),
//! built from model.json's aggregate ([`controllers::from_model`]) and
//! configured by [`settings::MpcSettings`]. A [`deploy::Deployment`] is the
//! MPC and the thermostat's baseline run against a plant over a period, as
//! `deploy-mpc` and the Python package run them.
//!
//! The closed loop itself (plant, controller, simulation, comfort, price,
//! KPIs, thermostat) is `fsid-loop`'s, and the LP's solvers are `fsid-lp`'s;
//! both are re-exported here under the paths they had when they lived in
//! this crate. It depends on `identify`, never the other way round.

#![warn(missing_docs)]

pub mod controllers;
pub mod deploy;
pub mod disturbance;
pub mod margin;
pub mod observer;
pub mod predictor;
pub mod settings;

pub use closed_loop::{comfort, controller, kpi, plant, price, simulation};
pub use lp::{optimizer, riccati, simplex, zones};
