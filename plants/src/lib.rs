//! `plants`: the buildings `fsid-loop`'s closed loop drives, one file each, each an
//! [`closed_loop::plant::Plant`]: fsid's emulator in process ([`emulator`]), an FMI
//! 2.0 FMU ([`fmu`], with the plant map that names its variables) and Dymola
//! ([`dymola`], the same map plus a `[dymola]` table). It depends on `fsid-loop`,
//! never the other way round: the MPC core knows only the trait. The
//! BOPTEST plant (a test case over HTTP) lives in the `boptest` crate.
//! Besides the plants: the shipped house and weather ([`defaults`]) and the
//! identification data made on a plant ([`excite`]), which `fsid excite` and
//! the Python package share.

#![warn(missing_docs)]

pub mod defaults;
pub mod dymola;
pub mod emulator;
pub mod excite;
pub mod fmu;
