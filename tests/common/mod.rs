//! Running the binary as a user does, for the CLI tests.
#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output};

pub fn fsid(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fsid"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("fsid runs")
}
