//! The controllers, one file each.

pub mod mpc;
pub mod thermostat;
