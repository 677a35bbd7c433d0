//! The CLI's integration tests, each running the `fsid` binary as a user
//! does. One test binary with a module per command rather than a binary per
//! file: each binary links the dependencies it uses (polars among them), and
//! eight links of them were most of the test build (docs/benchmarks/2026-12-16.md, "The
//! README's two commands, cold"). Run one module with
//! `cargo test --test cli fit::`.

mod common;

mod deploy;
mod energyplus;
mod errors;
mod excite;
mod fit;
mod fleet;
mod fleet_excite;
mod fmu;
mod gains;
mod reference;
mod serve;
