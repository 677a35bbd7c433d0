//! `fsid-base`: what every crate of fsid shares and none owns: the names of
//! the signals that cross crates and files ([`signals`]), and the range
//! checks of every stage's settings with the error that names the field
//! ([`settings`]), and a graph's connected parts ([`graph`]). It depends on
//! nothing of fsid's.

#![warn(missing_docs)]

pub mod graph;
pub mod settings;
pub mod signals;
