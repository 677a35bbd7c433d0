//! Bad input as users give it: the corpus of `tests/data/bad/cases.txt`, each
//! case with the exit code and the line it must produce and nothing written;
//! and what fsid promises about its outputs (whole or not at all, inside the
//! folder asked for, Parquet when the name says so, nothing left on SIGTERM).

use std::path::{Path, PathBuf};
use std::process::Output;

use crate::common;
use common::{fsid, succeed};

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad")
}

/// A folder holding the corpus, ready to run cases in.
fn workdir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for entry in std::fs::read_dir(corpus()).unwrap() {
        let path = entry.unwrap().path();
        std::fs::copy(&path, dir.path().join(path.file_name().unwrap())).unwrap();
    }
    dir
}

/// Every name in `dir`, hidden temporaries included.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

struct Case {
    exit: i32,
    expect: String,
    args: Vec<String>,
}

fn cases() -> Vec<Case> {
    let text = std::fs::read_to_string(corpus().join("cases.txt")).unwrap();
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| {
            let parts: Vec<&str> = l.splitn(3, " | ").collect();
            assert_eq!(parts.len(), 3, "cases.txt: `{l}`");
            Case {
                exit: parts[0].parse().unwrap(),
                expect: parts[1].to_string(),
                args: parts[2]
                    .split_whitespace()
                    .map(|a| if a == "''" { String::new() } else { a.into() })
                    .collect(),
            }
        })
        .collect()
}

/// What is wrong with one run of a case, if anything.
fn check(case: &Case, out: &Output, before: &[String], after: &[String]) -> Option<String> {
    let stderr = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = stderr
        .lines()
        .filter(|l| !l.starts_with("warning:"))
        .collect();
    let first = lines.first().copied().unwrap_or_default();
    // clap lists a value enum's possible values on the line after its first.
    let listed = case.exit == 2 && lines.get(1).is_some_and(|l| l.contains(&case.expect));
    let problem = if out.status.code() != Some(case.exit) {
        format!("exit {:?}, expected {}", out.status.code(), case.exit)
    } else if !first.contains(&case.expect) && !listed {
        "does not say it".to_string()
    } else if case.exit == 1 && lines.len() != 1 {
        format!("{} lines", lines.len())
    } else if before != after {
        format!("wrote something: {after:?}")
    } else {
        return None;
    };
    Some(format!(
        "fsid {}: {problem}\n  expected: {}\n  stderr: {stderr}",
        case.args.join(" "),
        case.expect
    ))
}

/// Each bad input gives its one line and its exit code, and writes nothing.
#[test]
fn every_bad_input_of_the_corpus_gives_its_line_and_exit_code() {
    let dir = workdir();
    let cases = cases();
    assert!(cases.len() >= 68, "{} cases", cases.len());
    let mut failures = Vec::new();
    for case in &cases {
        let before = listing(dir.path());
        let args: Vec<&str> = case.args.iter().map(String::as_str).collect();
        let out = fsid(&args, dir.path());
        let after = listing(dir.path());
        failures.extend(check(case, &out, &before, &after));
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

/// A zone named like a path writes its plots inside `--out`, not where the name points.
#[test]
fn zone_names_cannot_write_outside_the_out_folder() {
    let dir = workdir();
    let d = dir.path();
    let text = std::fs::read_to_string(d.join("model.json")).unwrap();
    let mut model: serde_json::Value = serde_json::from_str(&text).unwrap();
    let zones = model["zones"].as_object_mut().unwrap();
    let living = zones.remove("living").unwrap().to_string();
    let evil: serde_json::Value =
        serde_json::from_str(&living.replace("_living", "_../../x")).unwrap();
    zones.clear();
    zones.insert("../../x".into(), evil);
    model["aggregate"] = serde_json::Value::Null;
    std::fs::write(d.join("evil.json"), model.to_string()).unwrap();
    std::fs::create_dir(d.join("deep")).unwrap();
    let before = listing(d);
    succeed(
        &[
            "validate",
            "../evil.json",
            "../data.csv",
            "--rename",
            "T_living=T_../../x",
            "--rename",
            "Q_living=Q_../../x",
            "--out",
            "rep",
            "-q",
        ],
        &d.join("deep"),
    );
    assert_eq!(listing(d), before, "wrote beside the run");
    let rep = listing(&d.join("deep/rep"));
    assert!(
        rep.contains(&"______x_simulation.svg".to_string()),
        "{rep:?}"
    );
    assert_eq!(listing(&d.join("deep")), ["rep"]);
}

/// `--out DIR` is replaced whole at the end; a run that fails leaves it as
/// it was; someone's own folder, or a file someone added to a result, is
/// never replaced.
#[test]
fn an_out_folder_is_written_whole_or_not_at_all() {
    let dir = workdir();
    let d = dir.path();
    succeed(
        &["validate", "model.json", "data.csv", "--out", "rep", "-q"],
        d,
    );
    let kitchen: Vec<String> = listing(&d.join("rep"))
        .into_iter()
        .filter(|f| f.contains("kitchen"))
        .collect();
    assert!(!kitchen.is_empty(), "{:?}", listing(&d.join("rep")));
    let report = std::fs::read(d.join("rep/validate.json")).unwrap();
    let out = fsid(
        &[
            "validate",
            "model_unstable.json",
            "data.csv",
            "--out",
            "rep",
        ],
        d,
    );
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(std::fs::read(d.join("rep/validate.json")).unwrap(), report);
    // A file of the user's in the result: the next run refuses, and keeps it.
    std::fs::write(d.join("rep/notes.txt"), "mine").unwrap();
    let out = fsid(
        &["validate", "model.json", "data.csv", "--out", "rep", "-q"],
        d,
    );
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("rep: holds notes.txt, which fsid did not write"),
        "{err}"
    );
    assert_eq!(std::fs::read(d.join("rep/notes.txt")).unwrap(), b"mine");
    std::fs::remove_file(d.join("rep/notes.txt")).unwrap();
    // What an older run wrote and this one does not (the kitchen's plots,
    // on a model of the living room alone) goes with the old folder.
    let text = std::fs::read_to_string(d.join("model.json")).unwrap();
    let mut model: serde_json::Value = serde_json::from_str(&text).unwrap();
    let zones = model["zones"].as_object_mut().unwrap();
    zones.retain(|z, _| z == "living");
    model["aggregate"] = serde_json::Value::Null;
    std::fs::write(d.join("living.json"), model.to_string()).unwrap();
    succeed(
        &["validate", "living.json", "data.csv", "--out", "rep", "-q"],
        d,
    );
    for f in &kitchen {
        assert!(!d.join("rep").join(f).exists(), "{f} of the older run kept");
    }
    std::fs::create_dir(d.join("thesis")).unwrap();
    std::fs::write(d.join("thesis/chapter1.tex"), "years of work").unwrap();
    let out = fsid(
        &["validate", "model.json", "data.csv", "--out", "thesis"],
        d,
    );
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("thesis: holds files that are not an fsid result"),
        "{err}"
    );
    assert!(d.join("thesis/chapter1.tex").exists());
    assert!(
        !listing(d).iter().any(|n| n.ends_with(".tmp")),
        "{:?}",
        listing(d)
    );
}

/// A Parquet column of a type fsid does not read is refused only when it is
/// asked for: an extra struct column beside the measurements is no matter,
/// and the scores are those of the same data as CSV.
#[test]
fn a_parquet_column_nobody_asks_for_may_hold_any_type() {
    let dir = workdir();
    let d = dir.path();
    succeed(
        &["validate", "model.json", "data.csv", "--out", "csv", "-q"],
        d,
    );
    succeed(
        &[
            "validate",
            "model.json",
            "data_note_struct.parquet",
            "--out",
            "parquet",
            "-q",
        ],
        d,
    );
    let scores = |f: &str| {
        let text = std::fs::read_to_string(d.join(f)).unwrap();
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v.as_object_mut().unwrap().remove("data");
        v
    };
    assert_eq!(scores("csv/validate.json"), scores("parquet/validate.json"));
}

/// A disk that fills while fsid writes (here a file-size limit of 40 KiB,
/// `ulimit -f`, with SIGXFSZ ignored so that a write fails as on a full
/// disk): one line naming the file as the user named it, exit 1, and no
/// temporary or half-written output left, whatever the command.
#[test]
fn a_full_disk_leaves_nothing_behind() {
    let dir = workdir();
    let d = dir.path();
    let before = listing(d);
    let runs: [(&str, &str); 3] = [
        ("excite --days 14 -o e.csv -q", "error: e.csv: cannot write"),
        ("validate model.json data.csv --out rep -q", "error: rep/"),
        ("deploy-mpc model.json --days 2 --out o -q", "error: o/"),
    ];
    for (args, expect) in runs {
        let line = format!(
            "trap '' XFSZ; ulimit -f 40; exec {} {args}",
            env!("CARGO_BIN_EXE_fsid")
        );
        let out = std::process::Command::new("sh")
            .args(["-c", &line])
            .current_dir(d)
            .output()
            .expect("sh runs");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args}: {err}");
        assert!(err.starts_with(expect), "{args}: {err}");
        assert!(err.contains("File too large"), "{args}: {err}");
        assert_eq!(err.lines().count(), 1, "{args}: {err}");
        assert_eq!(listing(d), before, "{args} left something");
    }
}

/// `fsid demo --out` takes a folder only when it is empty or a result of
/// fsid's: a user's own `model.json` and `report.html` there stay as they are.
#[test]
fn the_demo_never_writes_into_a_folder_of_the_users() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("mine")).unwrap();
    std::fs::write(d.join("mine/model.json"), "my model").unwrap();
    std::fs::write(d.join("mine/report.html"), "my report").unwrap();
    let out = fsid(&["demo", "--quick", "--out", "mine", "-q"], d);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("mine: holds files that are not an fsid result"),
        "{err}"
    );
    assert_eq!(listing(&d.join("mine")), ["model.json", "report.html"]);
    assert_eq!(
        std::fs::read(d.join("mine/model.json")).unwrap(),
        b"my model"
    );
    assert_eq!(listing(d), ["mine"]);
}

/// Writing through a symlink keeps the link and replaces what it points at.
#[test]
fn a_symlinked_output_is_written_through() {
    let dir = workdir();
    let d = dir.path();
    std::fs::write(d.join("real.json"), "old").unwrap();
    std::os::unix::fs::symlink("real.json", d.join("link.json")).unwrap();
    succeed(
        &[
            "fit",
            "data.csv",
            "--zone",
            "living",
            "--structure",
            "Ti",
            "--starts",
            "1",
            "-o",
            "link.json",
            "-q",
        ],
        d,
    );
    let meta = std::fs::symlink_metadata(d.join("link.json")).unwrap();
    assert!(meta.file_type().is_symlink());
    let text = std::fs::read_to_string(d.join("real.json")).unwrap();
    assert!(text.contains("\"zones\""), "{text}");
}

/// `-o NAME.parquet` is Parquet (its magic bytes at both ends), and reads back.
#[test]
fn excite_writes_parquet_when_asked() {
    let dir = workdir();
    let d = dir.path();
    // Five days: a second half of 60 samples, enough for the validation scores.
    succeed(&["excite", "--days", "5", "-o", "e.parquet", "-q"], d);
    let bytes = std::fs::read(d.join("e.parquet")).unwrap();
    assert_eq!(&bytes[..4], b"PAR1");
    assert_eq!(&bytes[bytes.len() - 4..], b"PAR1");
    let args = [
        "fit",
        "e.parquet",
        "--zone",
        "living",
        "--structure",
        "Ti",
        "--starts",
        "1",
    ];
    succeed(&[&args[..], &["-o", "m.json", "-q"]].concat(), d);
}

/// A 9999 code in plain-CSV weather is a gap, filled between its neighbours:
/// the house stays at house temperatures (it reached 608 degC before).
#[test]
fn a_missing_code_in_plain_csv_weather_is_no_weather() {
    let dir = workdir();
    let d = dir.path();
    succeed(
        &[
            "excite",
            "--weather",
            "weather_9999.csv",
            "--start",
            "3",
            "--days",
            "1",
            "-o",
            "e.csv",
            "-q",
        ],
        d,
    );
    let (header, rows) = common::csv(&d.join("e.csv"));
    let ta = header.iter().position(|h| h == "Ta").unwrap();
    let living = header.iter().position(|h| h == "Ttrue_living").unwrap();
    for r in &rows {
        assert!(r[ta] < 15.0, "Ta {}", r[ta]);
        assert!((5.0..35.0).contains(&r[living]), "T_living {}", r[living]);
    }
}

/// A weather file that ends before the run is refused (the corpus); with
/// `--weather-hold` its last values are held, and a warning says from when.
#[test]
fn weather_hold_runs_on_past_the_file_with_a_warning() {
    let dir = workdir();
    let d = dir.path();
    let run = [
        "excite",
        "--weather",
        "weather_short.csv",
        "--start",
        "3",
        "--days",
        "1",
        "-o",
        "e.csv",
    ];
    let out = common::fsid(&run, d);
    assert_eq!(out.status.code(), Some(1));
    assert!(!d.join("e.csv").exists());
    let out = common::fsid(&[&run[..], &["--weather-hold"]].concat(), d);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(
            "weather_short.csv: no weather from t = 172800 s on: its last values are held"
        ),
        "{err}"
    );
    let (_, rows) = common::csv(&d.join("e.csv"));
    assert_eq!(rows.len(), 24, "the whole day, hourly");
}

/// SIGTERM in the middle of a run: exit 143, no temporary and no half folder left.
#[test]
fn a_terminated_run_leaves_nothing_behind() {
    let dir = workdir();
    let d = dir.path();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_fsid"))
        .args([
            "deploy-mpc",
            "model.json",
            "--days",
            "60",
            "--out",
            "o",
            "-q",
        ])
        .current_dir(d)
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while !listing(d).iter().any(|n| n.starts_with(".o.")) {
        assert!(
            started.elapsed().as_secs() < 60,
            "no staging folder appeared"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "deploy-mpc ended early"
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let kill = std::process::Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(143));
    let names = listing(d);
    assert!(
        !names.iter().any(|n| n.starts_with(".o.") || n == "o"),
        "{names:?}"
    );
}

/// A missing weather or building file: the OS error said once, not twice.
#[test]
fn a_missing_file_is_said_once() {
    let dir = workdir();
    for flag in ["--weather", "--building"] {
        let out = fsid(&["excite", flag, "nope.txt", "-o", "e.csv"], dir.path());
        assert_eq!(out.status.code(), Some(1));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("nope.txt: cannot read"), "{err}");
        assert_eq!(err.matches("os error 2").count(), 1, "{err}");
    }
}

/// What a data path names when it is no file: a FIFO, a loop of links, a
/// link to nothing, a folder; said by name, exit 1 (issue 30: they were
/// "no such file", and a FIFO would block the reader).
#[test]
fn a_fifo_a_link_loop_and_a_dangling_link_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let made = std::process::Command::new("mkfifo")
        .arg(d.join("pipe.csv"))
        .status()
        .expect("mkfifo (coreutils) to make a FIFO: apt-get install coreutils");
    assert!(made.success());
    std::os::unix::fs::symlink("b.csv", d.join("a.csv")).unwrap();
    std::os::unix::fs::symlink("a.csv", d.join("b.csv")).unwrap();
    std::os::unix::fs::symlink("gone.csv", d.join("dangling.csv")).unwrap();
    std::fs::create_dir(d.join("folder.csv")).unwrap();
    for (file, says) in [
        (
            "pipe.csv",
            "pipe.csv: is a FIFO (a named pipe), not a data file",
        ),
        ("a.csv", "a.csv: a symbolic link that loops"),
        ("dangling.csv", "dangling.csv: a symbolic link to nothing"),
        ("folder.csv", "folder.csv: is a folder, not a data file"),
    ] {
        let out = fsid(&["fit", file], d);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{file}: {err}");
        assert!(
            err.lines().next().unwrap_or("").contains(says),
            "{file}: {err}"
        );
    }
    // A fleet of only such files: each its row, named; the run fails (exit 1).
    let out = fsid(&["fleet", "fit", ".", "--out", "t.parquet", "-q"], d);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("every one of the 5 buildings failed"), "{err}");
}
