//! `fsid fit` as a user runs it: real files, bad files, and what comes out.

use std::path::{Path, PathBuf};
use std::process::Output;

use crate::common;
use common::fsid;

use identify::scales::Scales;
use identify::structures::{self, Options};
use identify::{simulate, ZoneData, ZoneModel};
use serde_json::Value;

fn read_json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

fn third_party(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(path)
}

/// A CSV of one zone `living` sampled from a TiTe model with known parameters.
fn synthetic_csv(dir: &Path, n: usize) -> PathBuf {
    let ts = 900.0;
    let inputs = simulate::winter_inputs(n, ts, 7);
    let data = ZoneData {
        ts,
        y: vec![20.0; n],
        inputs,
    };
    let model = ZoneModel::new(
        structures::by_name("TiTe").unwrap(),
        Options::default(),
        &Scales::from_data(&data),
    );
    // Ci, Ce, Rie, Rea, Aw, then noise and initial states.
    let theta = [2e6, 1.5e7, 2e-3, 7e-3, 3.0, 0.002, 0.001, 0.1, 19.0, 18.0];
    assert_eq!(model.names().len(), theta.len());
    let ss = model.state_space(&theta);
    let noise = model.noise(&theta);
    let u = data.input_matrix(model.network.inputs()).unwrap();
    let y = simulate::measurements(&ss, &noise.qc, noise.r, &noise.x0, &u, ts, 8);
    let mut csv = String::from("time,Ta,Isol,T_living,Q_living\n");
    for k in 0..n {
        let get = |name: &str| data.input(name).unwrap()[k];
        csv += &format!(
            "{},{},{},{},{}\n",
            k as f64 * ts,
            get("Ta"),
            get("Isol"),
            y[(0, k)],
            get("Q")
        );
    }
    let path = dir.join("data.csv");
    std::fs::write(&path, csv).unwrap();
    path
}

/// Rewrite line `row` (1-based data row) of a CSV with `f`.
fn edit_row(path: &Path, row: usize, f: impl Fn(&str) -> String) {
    let text = std::fs::read_to_string(path).unwrap();
    let lines: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(i, l)| if i == row { f(l) } else { l.to_string() })
        .collect();
    std::fs::write(path, lines.join("\n") + "\n").unwrap();
}

/// One error line naming what it must, a non-zero exit, and no model file.
fn fails_with(dir: &Path, args: &[&str], needles: &[&str]) {
    let out = fsid(args, dir);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.starts_with("warning:")).collect();
    assert_eq!(lines.len(), 1, "one line, got: {err}");
    assert!(lines[0].starts_with("error: "), "{err}");
    for n in needles {
        assert!(lines[0].contains(n), "`{n}` missing from: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        !dir.join("model.json").exists(),
        "a model file was left behind"
    );
    let leftovers: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

#[test]
fn fits_a_synthetic_zone_and_writes_the_documented_model_file() {
    let dir = tempfile::tempdir().unwrap();
    synthetic_csv(dir.path(), 1344);
    let out = fsid(
        &["fit", "data.csv", "--structure", "Ti,TiTe", "--starts", "4"],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("zone living"), "{table}");
    let model = read_json(&dir.path().join("model.json"));
    assert_eq!(model["sampling_time"], 900.0);
    assert_eq!(model["data"]["file"], "data.csv");
    assert_eq!(model["data"]["sha256"].as_str().unwrap().len(), 64);
    let zone = &model["zones"]["living"];
    assert_eq!(zone["chosen"], "TiTe", "the true structure wins on BIC");
    let tite = zone["attempts"]
        .as_array()
        .unwrap()
        .iter()
        .find(|a| a["structure"] == "TiTe")
        .unwrap();
    let rie = &tite["parameters"]["Rie"];
    let (v, se) = (
        rie["value"].as_f64().unwrap(),
        rie["std_err"].as_f64().unwrap(),
    );
    assert!((v - 2e-3).abs() < 3.0 * se, "Rie {v} +- {se}");
    assert_eq!(
        tite["state_space"]["states"],
        serde_json::json!(["Ti_living", "Te_living"])
    );
    assert_eq!(
        tite["state_space"]["outputs"],
        serde_json::json!(["T_living"])
    );
    assert!(tite["state_space"]["inputs"]
        .as_array()
        .unwrap()
        .contains(&"Q_living".into()));
    assert_eq!(tite["state_space"]["a"].as_array().unwrap().len(), 2);
    let rmse = tite["one_step_rmse"].as_f64().unwrap();
    assert!(rmse > 0.05 && rmse < 0.3, "one-step RMSE {rmse}");
    assert!(
        tite["log_likelihood"].as_f64().unwrap()
            > zone["attempts"][0]["log_likelihood"].as_f64().unwrap()
    );
}

#[test]
fn loads_the_dutch_house_with_flags_only() {
    let dir = tempfile::tempdir().unwrap();
    let data = third_party("measured/dutch_house_blg1/blg_1.csv");
    let out = fsid(
        &[
            "fit",
            data.to_str().unwrap(),
            "--delimiter",
            ";",
            "--time",
            "t",
            "--rename",
            "yTi=T_house",
            "--rename",
            "Thm=Thm_house",
            "--rename",
            "Ps=Isol",
            "--scale",
            "Isol=1000",
            "--train",
            "2021-11-22..2021-12-13",
            "--validate",
            "2021-12-13 00:00..",
            "--structure",
            "Ti,TiTe",
            "-q",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let model = read_json(&dir.path().join("model.json"));
    // Timestamp windows: 22 Nov 09:00 (the first row) to 13 Dec, then 13 Dec to the end.
    assert_eq!(model["train"]["from"], 1_637_571_600.0);
    assert_eq!(model["validate"]["from"], 1_639_353_600.0);
    assert_eq!(model["data"]["rows"], 4181);
    let attempts = model["zones"]["house"]["attempts"].as_array().unwrap();
    let ll: Vec<f64> = attempts
        .iter()
        .map(|a| a["log_likelihood"].as_f64().unwrap())
        .collect();
    assert!(ll[1] > ll[0], "lnL TiTe {} > Ti {}", ll[1], ll[0]);
    assert_eq!(model["zones"]["house"]["columns"]["Thm"], "Thm_house");
}

#[test]
fn gaps_in_the_temperature_are_skipped_updates() {
    let dir = tempfile::tempdir().unwrap();
    let path = synthetic_csv(dir.path(), 800);
    for row in [10, 11, 12, 400] {
        edit_row(&path, row, |l| {
            let mut cells: Vec<&str> = l.split(',').collect();
            cells[3] = "";
            cells.join(",")
        });
    }
    let out = fsid(&["fit", "data.csv", "--structure", "Ti", "-q"], dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn an_input_that_never_changes_is_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let path = synthetic_csv(dir.path(), 800);
    let text = std::fs::read_to_string(&path).unwrap();
    let flat: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            let mut c: Vec<String> = l.split(',').map(str::to_string).collect();
            if i > 0 {
                c[2] = "0".into();
            }
            c.join(",")
        })
        .collect();
    std::fs::write(&path, flat.join("\n")).unwrap();
    let out = fsid(&["fit", "data.csv", "--structure", "Ti", "-q"], dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("warning:") && err.contains("`Isol` never changes") && err.contains("Aw"),
        "{err}"
    );
}

#[test]
fn bad_files_get_one_clear_line_and_no_model() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let fit = ["fit", "data.csv", "--structure", "Ti", "--starts", "2"];

    synthetic_csv(d, 300);
    fails_with(d, &["fit", "nothere.csv"], &["nothere.csv", "no such file"]);
    // A command-line mistake (issue 14): exit 2, listing what is valid.
    let out = fsid(&["fit", "data.csv", "--structure", "TiXx"], d);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("TiXx") && err.contains("unknown structure") && err.contains("TiTeTh"));
    fails_with(
        d,
        &["fit", "data.csv", "--zone", "attic"],
        &["T_attic", "living"],
    );
    fails_with(
        d,
        &["fit", "data.csv", "--train", "1e9..2e9"],
        &["--train", "no rows"],
    );

    // A missing column.
    let path = synthetic_csv(d, 300);
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("time,Ta,", "time,Tamb,");
    std::fs::write(&path, text).unwrap();
    fails_with(d, &fit, &["data.csv", "missing column `Ta`"]);

    // A word among the numbers.
    let path = synthetic_csv(d, 300);
    edit_row(&path, 57, |l| {
        let mut c: Vec<&str> = l.split(',').collect();
        c[1] = "warm";
        c.join(",")
    });
    fails_with(d, &fit, &["data.csv", "`Ta`", "row 57", "`warm`"]);

    // Time that goes backwards, and time that repeats.
    let path = synthetic_csv(d, 300);
    edit_row(&path, 101, |l| {
        l.replacen(&l[..l.find(',').unwrap()], "0", 1)
    });
    fails_with(d, &fit, &["data.csv", "row 101", "backwards"]);
    let path = synthetic_csv(d, 300);
    edit_row(&path, 101, |l| {
        l.replacen(&l[..l.find(',').unwrap()], "89100", 1)
    });
    fails_with(d, &fit, &["data.csv", "row 101", "repeats"]);

    // Irregular sampling.
    let path = synthetic_csv(d, 300);
    edit_row(&path, 150, |l| {
        l.replacen(&l[..l.find(',').unwrap()], "134200", 1)
    });
    fails_with(
        d,
        &fit,
        &["data.csv", "row 150", "irregular sampling", "900"],
    );

    // A gap in an input.
    let path = synthetic_csv(d, 300);
    edit_row(&path, 42, |l| {
        let mut c: Vec<&str> = l.split(',').collect();
        c[4] = "";
        c.join(",")
    });
    fails_with(
        d,
        &fit,
        &[
            "data.csv",
            "`Q_living`",
            "row 42",
            "inputs must be complete",
        ],
    );

    // Too little data.
    synthetic_csv(d, 5);
    fails_with(d, &fit, &["data.csv", "too little data"]);
}

/// Three zones sampled from a 1-, a 2- and a 3-state model, four weeks at 15 minutes.
fn three_zone_csv(dir: &Path) -> PathBuf {
    let (ts, n) = (900.0, 2688);
    let truths: [(&str, &str, Vec<f64>); 3] = [
        // Ci, Ria, Aw; sigma_Ti, sigma_y; x0
        ("hall", "Ti", vec![3e6, 6e-3, 2.0, 0.002, 0.1, 19.0]),
        // Ci, Ce, Rie, Rea, Aw; sigmas, sigma_y; x0s
        (
            "bath",
            "TiTe",
            vec![2e6, 1.5e7, 2e-3, 7e-3, 3.0, 0.002, 0.001, 0.1, 19.0, 18.0],
        ),
        // Ci, Ce, Ch, Rie, Rea, Rih, Aw; sigmas, sigma_y; x0s
        (
            "living",
            "TiTeTh",
            vec![
                2e6, 1.5e7, 1e6, 2e-3, 7e-3, 4e-3, 3.0, 0.002, 0.001, 0.001, 0.1, 19.0, 18.0, 19.0,
            ],
        ),
    ];
    let shared = simulate::winter_inputs(n, ts, 21);
    let mut columns: Vec<(String, Vec<f64>)> = vec![
        ("Ta".into(), shared[0].1.clone()),
        ("Isol".into(), shared[1].1.clone()),
    ];
    for (k, (zone, structure, theta)) in truths.iter().enumerate() {
        // Each zone its own heater sequence.
        let own = simulate::winter_inputs(n, ts, 30 + k as u64);
        let inputs = vec![shared[0].clone(), shared[1].clone(), own[2].clone()];
        let data = ZoneData {
            ts,
            y: vec![20.0; n],
            inputs,
        };
        let model = ZoneModel::new(
            structures::by_name(structure).unwrap(),
            Options::default(),
            &Scales::from_data(&data),
        );
        assert_eq!(model.names().len(), theta.len(), "{structure}");
        let ss = model.state_space(theta);
        let noise = model.noise(theta);
        let u = data.input_matrix(model.network.inputs()).unwrap();
        let y = simulate::measurements(&ss, &noise.qc, noise.r, &noise.x0, &u, ts, 40 + k as u64);
        columns.push((format!("T_{zone}"), y.row(0).iter().copied().collect()));
        columns.push((format!("Q_{zone}"), own[2].1.clone()));
    }
    let mut csv = String::from("time");
    for (name, _) in &columns {
        csv += &format!(",{name}");
    }
    csv += "\n";
    for k in 0..n {
        csv += &format!("{}", k as f64 * ts);
        for (_, v) in &columns {
            csv += &format!(",{}", v[k]);
        }
        csv += "\n";
    }
    let path = dir.join("house.csv");
    std::fs::write(&path, csv).unwrap();
    path
}

#[test]
fn cross_validation_finds_the_true_number_of_states_and_aggregates() {
    let dir = tempfile::tempdir().unwrap();
    three_zone_csv(dir.path());
    if let Ok(keep) = std::env::var("FSID_KEEP") {
        std::fs::copy(dir.path().join("house.csv"), keep).unwrap();
    }
    let out = fsid(&["fit", "house.csv", "--starts", "6", "-q"], dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
    let model = read_json(&dir.path().join("model.json"));
    let mut total = 0;
    for (zone, states) in [("hall", 1), ("bath", 2), ("living", 3)] {
        let z = &model["zones"][zone];
        assert_eq!(z["criterion"], "rmse_sim_validation");
        let chosen = z["attempts"]
            .as_array()
            .unwrap()
            .iter()
            .find(|a| a["structure"] == z["chosen"])
            .unwrap();
        assert_eq!(chosen["n_states"], states, "{zone}: chose {}", z["chosen"]);
        total += states;
        // The paper's ordering: the Kalman-updated output beats the one-step prediction and the noise.
        let s = &chosen["scores"];
        let (updated, one_step) = (
            s["rmse_kalman_updated"].as_f64().unwrap(),
            s["rmse_one_step"].as_f64().unwrap(),
        );
        assert!(
            updated < one_step && updated < 0.1,
            "{zone}: updated {updated}, one-step {one_step}"
        );
    }
    let agg = &model["aggregate"];
    assert_eq!(agg["n_states"], total);
    assert_eq!(
        agg["state_space"]["inputs"],
        serde_json::json!(["Q_bath", "Q_hall", "Q_living", "Ta", "Isol"])
    );
    assert_eq!(agg["discrete"]["a"].as_array().unwrap().len(), total);
    assert_eq!(agg["controllability"]["controllable"], true);
    assert_eq!(model["train"]["to"], model["validate"]["from"]);

    // fsid validate on the same file: the figure-4 table, validate.json and the plots.
    let out = fsid(
        &["validate", "model.json", "house.csv", "--out", "report"],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let report = read_json(&dir.path().join("report/validate.json"));
    for zone in ["hall", "bath", "living"] {
        let z = &report["zones"][zone];
        let get = |k: &str| z[k].as_f64().unwrap_or_else(|| panic!("{zone}: {k}"));
        // As in the paper: Kalman-updated below one-step and below the noise (sigma 0.1 K).
        assert!(get("rmse_kalman_updated") < get("rmse_one_step"), "{zone}");
        assert!(get("rmse_kalman_updated") < 0.1, "{zone}");
        assert!(get("rmse_one_step") < get("rmse_sim_validation"), "{zone}");
        assert!(get("rmse_sim_train") > 0.0);
        // The true structure leaves white residuals.
        assert!(
            z["ljung_box"]["p_value"].as_f64().unwrap() > 0.01,
            "{zone}: {}",
            z["ljung_box"]
        );
        assert_eq!(z["acf"].as_array().unwrap().len(), 49);
        for plot in ["simulation", "acf", "cpgram"] {
            let svg = std::fs::read_to_string(dir.path().join(format!("report/{zone}_{plot}.svg")))
                .unwrap();
            assert!(
                svg.starts_with("<svg") && (svg.contains("<polyline") || svg.contains("<path")),
                "{zone} {plot}"
            );
        }
    }
    let bars = std::fs::read_to_string(dir.path().join("report/rmse.svg")).unwrap();
    assert!(bars.contains("Kalman updated") && bars.contains("living"));
}

#[test]
fn validate_refuses_a_model_from_another_data_set_and_bad_windows() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    synthetic_csv(d, 400);
    let out = fsid(
        &[
            "fit",
            "data.csv",
            "--structure",
            "Ti",
            "--starts",
            "2",
            "-o",
            "living.json",
            "-q",
        ],
        d,
    );
    assert!(out.status.success(), "{}", stderr(&out));
    // The file says its layout; one from a newer fsid is refused, one from
    // before the field (format 1) still loads.
    let mut json = read_json(&d.join("living.json"));
    assert_eq!(json["format"], 4);
    json["format"] = 99.into();
    std::fs::write(d.join("newer.json"), json.to_string()).unwrap();
    fails_with(
        d,
        &["validate", "newer.json", "data.csv"],
        &["newer.json", "format 99", "newer fsid"],
    );
    json.as_object_mut().unwrap().remove("format");
    std::fs::write(d.join("older.json"), json.to_string()).unwrap();
    let out = fsid(&["validate", "older.json", "data.csv", "-q"], d);
    assert!(out.status.success(), "{}", stderr(&out));
    // Another zone's data: the model's zone `living` has no column there.
    let text = std::fs::read_to_string(d.join("data.csv"))
        .unwrap()
        .replace("T_living,Q_living", "T_attic,Q_attic");
    std::fs::write(d.join("attic.csv"), text).unwrap();
    fails_with(
        d,
        &["validate", "living.json", "attic.csv"],
        &["attic.csv", "zone `living`", "another data set"],
    );
    fails_with(
        d,
        &["validate", "living.json", "data.csv", "--from", "1e8"],
        &["holds no rows"],
    );
    fails_with(
        d,
        &[
            "validate",
            "living.json",
            "data.csv",
            "--from",
            "0",
            "--to",
            "100000",
        ],
        &["overlaps the model's training window"],
    );
    fails_with(
        d,
        &["validate", "data.csv", "data.csv"],
        &["data.csv", "not an fsid model file"],
    );
    // A damaged model file: a measurement variance of zero, and a matrix of the wrong size.
    let text = std::fs::read_to_string(d.join("living.json")).unwrap();
    let mut model: Value = serde_json::from_str(&text).unwrap();
    model["zones"]["living"]["attempts"][0]["noise"]["measurement_variance"] = 0.0.into();
    std::fs::write(d.join("bad.json"), model.to_string()).unwrap();
    fails_with(
        d,
        &["validate", "bad.json", "data.csv"],
        &["bad.json", "zone `living`", "measurement_variance"],
    );
    let mut model: Value = serde_json::from_str(&text).unwrap();
    model["zones"]["living"]["attempts"][0]["state_space"]["a"] = serde_json::json!([[1.0, 2.0]]);
    std::fs::write(d.join("bad.json"), model.to_string()).unwrap();
    fails_with(
        d,
        &["validate", "bad.json", "data.csv"],
        &["bad.json", "matrix A"],
    );
}

#[test]
fn validation_windows_that_overlap_or_miss_the_data_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    synthetic_csv(dir.path(), 400);
    fails_with(
        dir.path(),
        &[
            "fit",
            "data.csv",
            "--structure",
            "Ti",
            "--train",
            "0..200000",
            "--validate",
            "100000..300000",
        ],
        &["overlaps the training window"],
    );
    fails_with(
        dir.path(),
        &[
            "fit",
            "data.csv",
            "--structure",
            "Ti",
            "--validate",
            "1e8..2e8",
        ],
        &["--validate", "holds no rows"],
    );
}

#[test]
fn the_coupled_variant_closes_neighbour_temperatures_in_the_aggregate() {
    let dir = tempfile::tempdir().unwrap();
    three_zone_csv(dir.path());
    let out = fsid(
        &[
            "fit",
            "house.csv",
            "--coupled",
            "--structure",
            "Ti,TiTe",
            "--starts",
            "3",
            "-q",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let model = read_json(&dir.path().join("model.json"));
    let hall = &model["zones"]["hall"]["attempts"][0];
    assert!(hall["parameters"]["R_T_living"]["value"].as_f64().unwrap() > 0.0);
    assert!(hall["state_space"]["inputs"]
        .as_array()
        .unwrap()
        .contains(&"T_bath".into()));
    let inputs = model["aggregate"]["state_space"]["inputs"]
        .as_array()
        .unwrap();
    assert!(
        inputs
            .iter()
            .all(|i| !i.as_str().unwrap().starts_with("T_")),
        "{inputs:?}"
    );
}

/// Two rooms heated by one thermostat, its heat split 2:1 (as `fsid excite`
/// splits it by floor area): their heat inputs are one signal, so a coupled
/// fit cannot tell a room's own heat from its neighbour's, and is refused.
#[test]
fn the_coupled_variant_refuses_zones_heated_as_one() {
    let dir = tempfile::tempdir().unwrap();
    let (ts, n) = (900.0, 1344);
    let shared = simulate::winter_inputs(n, ts, 21);
    let heat = simulate::winter_inputs(n, ts, 30)[2].1.clone();
    let mut csv = String::from("time,Ta,Isol,T_hall,T_bath,Q_hall,Q_bath\n");
    for (k, &q) in heat.iter().enumerate() {
        let ta = shared[0].1[k];
        // Any temperatures: the heat inputs alone decide.
        let t = 20.0 + 0.1 * (k as f64 / 50.0).sin();
        csv += &format!(
            "{},{ta},{},{t},{},{q},{}\n",
            k as f64 * ts,
            shared[1].1[k],
            t - 0.5,
            q / 2.0
        );
    }
    std::fs::write(dir.path().join("house.csv"), csv).unwrap();
    fails_with(
        dir.path(),
        &["fit", "house.csv", "--coupled", "--structure", "Ti", "-q"],
        &["--coupled", "`Q_hall`", "`Q_bath`", "one signal"],
    );
}

/// `fit`, the Dutch house and its reading options (';'-separated, solar in kW/m2), `Thm` renamed `thm`.
fn dutch_house_args(data: &Path, thm: &str) -> Vec<String> {
    [
        "fit",
        data.to_str().unwrap(),
        "--delimiter",
        ";",
        "--time",
        "t",
        "--rename",
        "yTi=T_house",
        "--rename",
        &format!("Thm={thm}"),
        "--rename",
        "Ps=Isol",
        "--scale",
        "Isol=1000",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn run(args: &[String], dir: &Path) -> Output {
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    fsid(&args, dir)
}

#[test]
fn whole_record_fit_selects_by_likelihood_ratio_and_validates_in_sample() {
    let dir = tempfile::tempdir().unwrap();
    let data = third_party("measured/dutch_house_blg1/blg_1.csv");
    let mut args = dutch_house_args(&data, "U_house");
    args.extend(["--validate", "none", "--structure", "Ti,TiTe,TiTeTh"].map(String::from));
    let out = run(&args, dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(
        table.contains("sim in") && table.contains("likelihood-ratio"),
        "{table}"
    );
    let model = read_json(&dir.path().join("model.json"));
    assert!(model["validate"].is_null());
    assert_eq!(model["train"]["from"], 1_637_571_600.0);
    assert_eq!(model["log_likelihood"]["x0_sigma"], 1.0);
    let zone = &model["zones"]["house"];
    assert_eq!(zone["criterion"], "lr (alpha 0.05)");
    assert_eq!(zone["columns"]["U"], "U_house");
    assert_eq!(zone["nesting_ok"], true);
    // Ti -> TiTe -> TiTeTh: each step gains hundreds in lnL on 4,181 samples.
    assert_eq!(zone["chosen"], "TiTeTh");
    let attempts = zone["attempts"].as_array().unwrap();
    let gain = &attempts[2]["parameters"]["Gh"];
    let (g, se) = (
        gain["value"].as_f64().unwrap(),
        gain["std_err"].as_f64().unwrap(),
    );
    assert!(se > 0.0 && se < 0.2 * g, "Gh {g} +- {se}");
    assert_eq!(attempts[2]["parameters"]["Ci"]["fixed"], true);

    // BIC picks from the same fits.
    let mut bic = args.clone();
    bic.extend(["--select", "bic", "-o", "bic.json", "-q"].map(String::from));
    let out = run(&bic, dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(
        read_json(&dir.path().join("bic.json"))["zones"]["house"]["criterion"],
        "bic"
    );

    // Validation: no window of its own, so --in-sample or --from/--to.
    let mut validate: Vec<String> = vec!["validate".into(), "model.json".into()];
    validate.extend(dutch_house_args(&data, "U_house").into_iter().skip(1));
    let out = run(&validate, dir.path());
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("--in-sample"), "{}", stderr(&out));
    validate.push("--in-sample".into());
    let out = run(&validate, dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(String::from_utf8_lossy(&out.stdout).contains("in-sample"));
}

/// On `blg_1` (default halves) TiTeThTsAe's Hessian is singular (its heater
/// node is not identified), yet its lnL is 146 above Ti's and its validation
/// simulation 25 % better: cross-validation must choose it, and flag the
/// unidentified parameters, not fall back on Ti.
#[test]
fn a_singular_hessian_flags_parameters_and_does_not_lose_the_selection() {
    let dir = tempfile::tempdir().unwrap();
    let data = third_party("measured/dutch_house_blg1/blg_1.csv");
    let mut args = dutch_house_args(&data, "U_house");
    args.extend(["--structure", "Ti,TiTeThTsAe", "--select", "cv", "-q"].map(String::from));
    let out = run(&args, dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
    let zone = &read_json(&dir.path().join("model.json"))["zones"]["house"];
    let attempts = zone["attempts"].as_array().unwrap();
    let (ti, big) = (&attempts[0], &attempts[1]);
    let kinds: Vec<&str> = big["flags"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["kind"].as_str().unwrap())
        .collect();
    // The case this test is for: without the singular Hessian it proves nothing.
    assert!(kinds.contains(&"singular_hessian"), "{kinds:?}");
    assert!(kinds.contains(&"unidentifiable"), "{kinds:?}");
    let sim = |a: &Value| a["scores"]["rmse_sim_validation"].as_f64().unwrap();
    assert!(sim(big) < 0.9 * sim(ti), "{} against {}", sim(big), sim(ti));
    assert_eq!(zone["chosen"], "TiTeThTsAe");
}

#[test]
fn select_hold_and_alpha_mistakes_are_command_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    synthetic_csv(dir.path(), 400);
    let exit2 = |args: &[&str], needles: &[&str]| {
        let out = fsid(args, dir.path());
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        for n in needles {
            assert!(
                stderr(&out).contains(n),
                "{args:?}: {n} in {}",
                stderr(&out)
            );
        }
        assert!(!dir.path().join("model.json").exists());
    };
    exit2(
        &["fit", "data.csv", "--validate", "none", "--select", "cv"],
        &["--select cv", "lr or bic"],
    );
    exit2(
        &["fit", "data.csv", "--select", "aic"],
        &["aic", "cv", "lr", "bic"],
    );
    exit2(
        &["fit", "data.csv", "--hold", "cubic"],
        &["cubic", "zoh", "foh"],
    );
    exit2(
        &["fit", "data.csv", "--hold", "Ta=linear"],
        &["linear", "zoh, foh"],
    );
    exit2(
        &["fit", "data.csv", "--alpha", "1.5"],
        &["1.5", "between 0 and 1"],
    );
    exit2(
        &["fit", "data.csv", "--time-unit", "days"],
        &["days", "min"],
    );
    // An input that no zone takes is the data's mistake: one line, exit 1.
    let out = fsid(&["fit", "data.csv", "--hold", "Tx=foh"], dir.path());
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("--hold Tx") && stderr(&out).contains("Ta"),
        "{}",
        stderr(&out)
    );
    let out = fsid(&["fit", "data.csv", "--gain", "Q_kitchen"], dir.path());
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("--gain Q_kitchen"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn first_order_hold_is_recorded_and_validate_honours_it() {
    let dir = tempfile::tempdir().unwrap();
    synthetic_csv(dir.path(), 1344);
    let out = fsid(
        &[
            "fit",
            "data.csv",
            "--structure",
            "TiTe",
            "--starts",
            "4",
            "--hold",
            "foh",
            "--hold",
            "Q=zoh",
            "-q",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let model = read_json(&dir.path().join("model.json"));
    let attempt = &model["zones"]["living"]["attempts"][0];
    assert_eq!(
        attempt["hold"],
        serde_json::json!({"Ta": "foh", "Isol": "foh", "Q_living": "zoh"})
    );
    // validate rebuilds the scores from model.json alone: the same figures only if it holds as fit did.
    let out = fsid(
        &["validate", "model.json", "data.csv", "--out", "v", "-q"],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let report = read_json(&dir.path().join("v/validate.json"));
    for key in ["rmse_sim_train", "rmse_sim_validation", "rmse_one_step"] {
        let (fit, val) = (
            attempt["scores"][key].as_f64().unwrap(),
            report["zones"]["living"][key].as_f64().unwrap(),
        );
        assert!((fit - val).abs() < 1e-9, "{key}: fit {fit}, validate {val}");
    }
    // deploy-mpc holds every input over a step: it refuses the model rather than
    // predict it under a hold it was not fitted with, and writes nothing.
    let out = fsid(
        &["deploy-mpc", "model.json", "--days", "1", "--out", "mpc"],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("first-order hold on `Isol`") && stderr(&out).contains("--hold foh"),
        "{}",
        stderr(&out)
    );
    assert!(!dir.path().join("mpc").exists());
}

#[test]
fn a_time_column_in_hours_is_named_as_the_likely_cause() {
    let dir = tempfile::tempdir().unwrap();
    let path = synthetic_csv(dir.path(), 400);
    time_in_units_of(&path, 3600.0);
    let out = fsid(&["fit", "data.csv", "--structure", "Ti", "-q"], dir.path());
    assert!(
        stderr(&out).contains("0.25 s") && stderr(&out).contains("--time-unit h"),
        "{}",
        stderr(&out)
    );
    let out = fsid(
        &[
            "fit",
            "data.csv",
            "--structure",
            "Ti",
            "--time-unit",
            "h",
            "-q",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(!stderr(&out).contains("--time-unit"), "{}", stderr(&out));
    assert_eq!(
        read_json(&dir.path().join("model.json"))["sampling_time"],
        900.0
    );
}

/// `--structure-file`: TiTeTh written as a network (tests/data/networks/)
/// fits beside the built-in to the same lnL and is recorded under its name.
#[test]
fn a_user_network_fits_as_the_built_in_it_redraws() {
    let dir = tempfile::tempdir().unwrap();
    synthetic_csv(dir.path(), 1344);
    let net = third_party("networks/titeth.toml");
    let out = fsid(
        &[
            "fit",
            "data.csv",
            "--structure",
            "TiTeTh",
            "--structure-file",
            net.to_str().unwrap(),
            "--starts",
            "4",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let model = read_json(&dir.path().join("model.json"));
    let attempts = model["zones"]["living"]["attempts"].as_array().unwrap();
    let ll = |name: &str| {
        attempts
            .iter()
            .find(|a| a["structure"] == name)
            .unwrap_or_else(|| panic!("no attempt {name}"))["log_likelihood"]
            .as_f64()
            .unwrap()
    };
    let (mine, built_in) = (ll("MyTiTeTh"), ll("TiTeTh"));
    assert!((mine - built_in).abs() < 1e-6, "{mine} against {built_in}");
}

/// A time column in units of 15 minutes looks like 1-second samples (no
/// warning about the step), but the air capacity comes out 900 times too
/// small: that warning names the probable cause.
#[test]
fn an_absurd_air_capacity_names_the_time_unit() {
    let dir = tempfile::tempdir().unwrap();
    let path = synthetic_csv(dir.path(), 600);
    time_in_units_of(&path, 900.0);
    let out = fsid(
        &["fit", "data.csv", "--structure", "Ti,TiTe", "-q"],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("fitted Ci =") && err.contains("--time-unit h"),
        "{err}"
    );
    assert!(!err.contains("samples every"), "no step warning: {err}");
}

/// The time column of the CSV at `path` rewritten in units of `seconds` (a
/// user's file in hours or quarter hours).
fn time_in_units_of(path: &std::path::Path, seconds: f64) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let mut out = lines.next().unwrap().to_string() + "\n";
    for l in lines {
        let (t, rest) = l.split_once(',').unwrap();
        out += &format!("{},{rest}\n", t.parse::<f64>().unwrap() / seconds);
    }
    std::fs::write(path, out).unwrap();
}
