//! The controllers, one file each (the thermostat is the closed loop's own,
//! in `fsid-loop`, and re-exported here).

pub mod from_model;
pub mod mpc;

pub use closed_loop::thermostat;
