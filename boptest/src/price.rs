//! BOPTEST's three electricity price scenarios for one test case: `fsid-loop`'s
//! price module ([`closed_loop::price`]) is the one place they are defined; the
//! server names them as it does.

pub use closed_loop::price::{Prices, Scenario};
