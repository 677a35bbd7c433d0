//! `emulator`: a detailed white-box model of a building, the plant that
//! identification and control are tested against. A building file
//! ([`building::Building`], TOML) becomes a thermal network
//! ([`network::Network`]: layered constructions in finite volumes, nonlinear
//! inside convection, long-wave exchange through a radiative star node per
//! zone and to the sky, sun on every facade and through every window), which
//! [`simulation::Emulator`] integrates in steps of at most 60 s on real weather.

#![warn(missing_docs)]

pub mod building;
pub mod ldl;
pub mod network;
pub mod simulation;

pub use building::{Building, BuildingError};
pub use simulation::{Emulator, EmulatorError};
