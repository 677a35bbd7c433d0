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

/// Runs fsid, which must succeed (else its stderr is the failure); its stdout.
pub fn succeed(args: &[&str], dir: &Path) -> String {
    let out = fsid(args, dir);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// A numeric CSV that fsid wrote: its header and rows.
pub fn csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap_or("")
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}
