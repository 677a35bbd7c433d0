//! The plants, one file each.

pub mod emulator;
pub mod fmu;
