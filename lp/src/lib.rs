//! `fsid-lp`: the MPC's linear program (the paper's comfort-constrained
//! energy minimisation over a horizon) and the solvers behind one interface
//! ([`optimizer::Optimizer`]): fsid's dense simplex ([`simplex`]), a
//! Riccati-recursion interior point for coupled models ([`riccati`]), the
//! split of a decoupled model into one small LP per zone ([`zones`]) and
//! Clarabel. It knows state-space matrices and bounds, not buildings,
//! plants or model files: the MPC (`mpc`) builds the problem, this crate
//! solves it.

#![warn(missing_docs)]

pub mod optimizer;
pub mod riccati;
pub mod simplex;
pub mod zones;
