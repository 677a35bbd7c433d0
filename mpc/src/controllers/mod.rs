//! The controllers, one file each.

pub mod from_model;
pub mod mpc;
pub mod thermostat;
