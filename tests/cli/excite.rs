//! `fsid excite` and `fsid emulator info` as a user runs them, and the
//! pipeline they start: excite, fit, validate.

use std::process::Output;

use crate::common;
use common::fsid;

fn ok(o: Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).to_string()
}

#[test]
fn emulator_info_describes_the_default_house() {
    let dir = tempfile::tempdir().unwrap();
    let out = ok(fsid(&["emulator", "info"], dir.path()));
    assert!(
        out.contains("living") && out.contains("landing") && out.contains("UA"),
        "{out}"
    );
    let states: usize = out
        .lines()
        .find_map(|l| l.strip_suffix(" states"))
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no `N states` line: {out}"));
    assert!(states >= 400, "{states} states");
}

/// The hysteresis run: four January weeks, the thermostat in the living room;
/// then the identification and validation of all nine zones on it.
#[test]
fn excite_then_fit_then_validate() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(fsid(
        &[
            "excite", "--days", "28", "--seed", "3", "--band", "21..23", "--power", "3000", "-q",
        ],
        d,
    ));
    let text = std::fs::read_to_string(d.join("data.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(&header[..3], ["time", "Ta", "Isol"]);
    assert_eq!(header.iter().filter(|h| h.starts_with("T_")).count(), 9);
    assert_eq!(header.iter().filter(|h| h.starts_with("Q_")).count(), 9);
    assert_eq!(header.iter().filter(|h| h.starts_with("Ttrue_")).count(), 9);
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 28 * 24);
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (living, truth) = (col("T_living"), col("Ttrue_living"));
    let noise: Vec<f64> = rows.iter().map(|r| r[living] - r[truth]).collect();
    let sigma = (noise.iter().map(|e| e * e).sum::<f64>() / noise.len() as f64).sqrt();
    assert!((sigma - 0.3).abs() < 0.03, "noise sigma {sigma}");
    for r in &rows {
        assert!(
            (20.5..24.0).contains(&r[truth]),
            "living room at {}",
            r[truth]
        );
        let total: f64 = header
            .iter()
            .zip(r)
            .filter(|(h, _)| h.starts_with("Q_"))
            .map(|(_, q)| q)
            .sum();
        assert!(
            (-0.05..=3000.05).contains(&total),
            "heat {total} (shares rounded to 0.01 W)"
        );
    }
    ok(fsid(&["fit", "data.csv", "--starts", "4", "-q"], d));
    // The filter's update never makes the output worse than its prediction. (That it
    // beats the 0.3 K noise in every zone holds on synthetic zones with known noise,
    // tests/cli/fit.rs; on this emulator data some zones come out at 0.3 to 0.5 K:
    // a zone whose estimated process noise is zero has a blind observer.)
    let zones = validated_zones(d, "data.csv");
    assert_eq!(zones.len(), 9);
    for (zone, z) in zones {
        let (updated, one_step) = (
            z["rmse_kalman_updated"].as_f64().unwrap(),
            z["rmse_one_step"].as_f64().unwrap(),
        );
        assert!(
            updated <= one_step,
            "{zone}: updated {updated}, one-step {one_step}"
        );
    }
}

#[test]
fn excite_refuses_an_unknown_sensor_and_a_bad_building() {
    let dir = tempfile::tempdir().unwrap();
    let o = fsid(&["excite", "--sensor", "attic", "--days", "1"], dir.path());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        err.contains("--sensor attic") && err.contains("living"),
        "{err}"
    );
    // A command-line mistake (issue 14): exit 2, saying what is valid.
    let o = fsid(&["excite", "--band", "23..21", "--days", "1"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--band") && err.contains("LOW below HIGH"),
        "{err}"
    );
    std::fs::write(dir.path().join("b.toml"), "name = \"x\"\n").unwrap();
    let o = fsid(
        &["excite", "--building", "b.toml", "--days", "1"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("b.toml"));
    assert!(!dir.path().join("data.csv").exists());
}

/// Dymola's protocol as a plant, against the stand-in for Dymola (built
/// beside fsid by `cargo test --workspace`): the thermostat holds its band
/// only if each dymosim run starts from the last run's final state.
#[test]
fn excite_drives_a_dymola_plant() {
    let standin =
        std::path::Path::new(env!("CARGO_BIN_EXE_fsid")).with_file_name("dymosim-standin");
    assert!(
        standin.is_file(),
        "{} is missing: build it with `cargo build -p fsid-dymola` (cargo test --workspace does)",
        standin.display()
    );
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let map = format!(
        "floor_area = 40.0\n[dymola]\ncommand = [\"{}\"]\nmodel = \"FsidStandIn.TwoNode\"\nworkdir = \"run\"\n[outputs]\nT_room = \"T_zone\"\n[inputs]\nQ_room = \"Q_heat\"\n",
        standin.display()
    );
    std::fs::write(d.join("map.toml"), map).unwrap();
    let (header, rows) = common::a_day_of_the_room("dymola", d);
    assert_eq!(
        header,
        ["time", "Ta", "Isol", "T_room", "Q_room", "Ttrue_room"]
    );
    assert_eq!(rows.len(), 24);
    // From 20 degC at the start of the warm-up day, held in 21..23 since.
    for r in &rows {
        assert!((20.5..23.5).contains(&r[5]), "{r:?}");
    }
    assert!(rows.iter().any(|r| r[4] > 0.0) && rows.iter().any(|r| r[4] < 3000.0));
    // One dymosim run per minute, the warm-up day before t = 0: the last from a day less a minute.
    let dsin = std::fs::read_to_string(d.join("run/dsin.txt")).unwrap();
    let start = dsin
        .lines()
        .skip_while(|l| !l.starts_with("double experiment"))
        .nth(1)
        .unwrap();
    let start: f64 = start.split_whitespace().next().unwrap().parse().unwrap();
    assert_eq!(start, 86_400.0 - 60.0);
}

/// On the emulator's 15-minute January (the paper's set-up), the observer
/// tracks the true temperature: in every zone the Kalman-updated output is
/// nearer `Ttrue_<zone>` than the 0.3 K noise, and nearer than the sensor
/// itself, whose own distance to it is the noise excite draws.
#[test]
fn the_updated_output_tracks_the_true_temperature_in_every_zone() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for file in ["jan.csv", "model.json"] {
        std::fs::copy(common::january_model().join(file), d.join(file)).unwrap();
    }
    let zones = validated_zones(d, "jan.csv");
    assert_eq!(zones.len(), 9);
    for (zone, z) in zones {
        let t = &z["against_truth"];
        assert_eq!(t["column"], format!("Ttrue_{zone}"));
        let (updated, measured) = (
            t["rmse_kalman_updated"].as_f64().unwrap(),
            t["rmse_measured"].as_f64().unwrap(),
        );
        assert!((0.25..0.35).contains(&measured), "{zone}: noise {measured}");
        assert!(
            updated < 0.3 && updated < measured,
            "{zone}: updated {updated} K from the truth, the sensor {measured} K"
        );
    }
}

/// `fsid validate model.json DATA --out report` in `d`: validate.json's zones.
fn validated_zones(d: &std::path::Path, data: &str) -> serde_json::Map<String, serde_json::Value> {
    ok(fsid(
        &["validate", "model.json", data, "--out", "report", "-q"],
        d,
    ));
    let text = std::fs::read_to_string(d.join("report/validate.json")).unwrap();
    let report: serde_json::Value = serde_json::from_str(&text).unwrap();
    report["zones"].as_object().unwrap().clone()
}

/// The hourly record on which the likelihood gives the hall's TiTe no
/// process noise (`excite --days 28 --seed 3`): without a floor its filter
/// drifts 0.39 K from the truth out of sample against the sensor's 0.32 K
/// (the fit before the floor, BENCHMARKS.md). With it the filter runs with
/// a floor on the air's noise (recorded in model.json) and follows the
/// readings: below the sensor against `Ttrue_hall`. The living room, whose
/// likelihood gives its air noise, is left as estimated.
#[test]
fn the_hall_s_filter_corrects_on_an_hourly_record() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(fsid(
        &["-q", "excite", "--days", "28", "--seed", "3", "-o", "h.csv"],
        d,
    ));
    ok(fsid(
        &[
            "-q",
            "fit",
            "h.csv",
            "--starts",
            "4",
            "--zone",
            "hall",
            "--zone",
            "living",
            "-o",
            "model.json",
        ],
        d,
    ));
    let model: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("model.json")).unwrap()).unwrap();
    let chosen = |zone: &str| {
        let z = &model["zones"][zone];
        z["attempts"]
            .as_array()
            .unwrap()
            .iter()
            .find(|a| a["structure"] == z["chosen"])
            .unwrap()
            .clone()
    };
    let hall = chosen("hall");
    let floor = &hall["noise"]["floor"];
    assert_eq!(floor["state"], "Ti", "{hall}");
    assert!(floor["floor"].as_f64().unwrap() > 100.0 * floor["estimated"].as_f64().unwrap());
    assert!(chosen("living")["noise"].get("floor").is_none());
    let zones = validated_zones(d, "h.csv");
    let t = &zones["hall"]["against_truth"];
    let (updated, measured) = (
        t["rmse_kalman_updated"].as_f64().unwrap(),
        t["rmse_measured"].as_f64().unwrap(),
    );
    assert!(
        updated < 0.8 * measured,
        "hall: {updated} K against the sensor's {measured} K"
    );
    // The living room's filter is the estimate's, as before the floor (0.199 K there).
    let t = &zones["living"]["against_truth"];
    let (updated, measured) = (
        t["rmse_kalman_updated"].as_f64().unwrap(),
        t["rmse_measured"].as_f64().unwrap(),
    );
    assert!(
        updated < measured,
        "living: {updated} K against the sensor's {measured} K"
    );
}
