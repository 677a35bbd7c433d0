//! `mpc`: the closed loop of the paper's figure 2. A [`simulation::Simulation`]
//! owns a [`plant::Plant`] and a [`controller::Controller`] and runs them; the
//! model predictive controller ([`controllers::mpc::Mpc`]) is a
//! [`predictor::Predictor`], an [`observer::Observer`] (the Kalman filter of
//! `identify`) and an [`optimizer::Optimizer`] (the paper's LP, by Clarabel).
//! KPIs follow BOPTEST ([`kpi`]). A [`deploy::Deployment`] is the MPC and
//! the thermostat's baseline run against a plant over a period, as
//! `deploy-mpc` and the Python package run them. It depends on `identify`, never the other
//! way round; the plants themselves (emulator, FMU, Dymola) live in the
//! `plants` crate, which depends on this one.

#![warn(missing_docs)]

pub mod comfort;
pub mod controller;
pub mod controllers;
pub mod deploy;
pub mod disturbance;
pub mod kpi;
pub mod margin;
pub mod observer;
pub mod optimizer;
pub mod plant;
pub mod predictor;
pub mod price;
pub mod riccati;
pub mod settings;
pub mod simplex;
pub mod simulation;
pub mod zones;
