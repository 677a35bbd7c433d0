//! `boptest`: BOPTEST's REST API (IBPSA Project 1's service API) over fsid's
//! plants. [`testcase`] reads what a test case is, [`session`] runs one test
//! (plant, baseline, history, KPIs by `fsid-loop`'s calculator), [`server`] puts
//! BOPTEST's routes over them with axum, [`points`] names the points as
//! BOPTEST does and [`price`] holds the three price scenarios. The other way
//! round, [`client`] is a BOPTEST test case over HTTP as a `fsid-loop` plant.

#![warn(missing_docs)]

pub mod args;
pub mod client;
pub mod points;
pub mod price;
pub mod server;
pub mod session;
pub mod testcase;
pub mod uncertainty;

pub use server::{run, serve, ServeSettings};
pub use testcase::{Defaults, TestCase};
