//! BOPTEST's three electricity price scenarios for one test case: `mpc`'s
//! price module ([`mpc::price`]) is the one place they are defined; the
//! server names them as it does.

pub use mpc::price::{Prices, Scenario};
