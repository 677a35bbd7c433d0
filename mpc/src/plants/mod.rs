//! The plants, one file each.

pub mod dymola;
pub mod emulator;
pub mod fmu;
