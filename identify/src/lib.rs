//! `identify`: from building measurements to grey-box RC zone models.
//!
//! The pieces, in the order data flows through them:
//! - [`rc::RcNetwork`] draws a thermal network and yields a [`StateSpace`];
//!   [`structures`] holds the zone structures of 1 to 3 states.
//! - [`discretize`] makes it discrete (zero-order hold, Van Loan noise).
//! - [`kalman::KalmanFilter`] filters any linear model; [`likelihood`] is the
//!   fast single-output negative log-likelihood with its exact gradient.
//! - [`model::ZoneModel`] puts network and noise under one parameter vector;
//!   [`estimate::fit`] finds its maximum-likelihood estimate.
//!
//! - [`controller_model`] is model.json's types and checks; [`building`] fits
//!   every zone of a building, chooses and aggregates; [`fleet`] fits many.
//!
//! This crate knows nothing of files or of the MPC: it takes plain vectors.

#![warn(missing_docs)]

pub mod building;
pub mod controller_model;
pub mod data;
pub mod diagnostics;
pub mod discretize;
pub mod estimate;
pub mod fleet;
pub mod floor;
pub mod gains;
pub mod kalman;
pub mod likelihood;
pub mod model;
pub mod nesting;
pub mod params;
pub mod rc;
pub mod rows;
pub mod scales;
pub mod selection;
pub mod simulate;
pub mod statespace;
pub mod structures;
pub mod validation;

pub use data::ZoneData;
pub use estimate::{fit, Estimate, Settings};
/// The settings' range checks, fsid-base's (here under the path they first had).
pub use fsid_base::settings;
pub use model::ZoneModel;
pub use settings::SettingsError;
pub use statespace::{DiscreteStateSpace, StateSpace};
