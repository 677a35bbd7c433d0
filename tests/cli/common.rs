//! Running the binary as a user does, for the CLI tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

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

/// Two weeks of January from the built-in house at 15 minutes and a model of
/// its nine zones (`fit --starts 2`), made once for every test of the binary
/// that deploys it on a served test case: a folder holding `jan.csv` and
/// `model.json`; copy what a test changes.
pub fn january_model() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap().keep();
        succeed(
            &[
                "-q", "excite", "--step", "900", "--days", "14", "-o", "jan.csv",
            ],
            &dir,
        );
        succeed(
            &["-q", "fit", "jan.csv", "--starts", "2", "-o", "model.json"],
            &dir,
        );
        dir
    })
}

/// A day of `fsid excite` on the one-room plant `plant` (`fmu`, `dymola`, ...)
/// that `map.toml` in `d` maps, its sensor the room: `x.csv`'s header and rows.
pub fn a_day_of_the_room(plant: &str, d: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    succeed(
        &[
            "-q",
            "excite",
            "--days",
            "1",
            "--plant",
            plant,
            "--plant-map",
            "map.toml",
            "--sensor",
            "room",
            "-o",
            "x.csv",
        ],
        d,
    );
    csv(&d.join("x.csv"))
}
