//! `fsid fmu` as a user runs it on the emulator exported as an FMU.

use crate::common;

use common::{csv, fsid, succeed};

#[test]
fn export_info_and_simulate() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    succeed(&["fmu", "export-emulator", "-o", "house.fmu"], d);
    let out = fsid(&["fmu", "info", "house.fmu"], d);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("co-simulation   fsid_emulator"), "{text}");
    assert!(
        text.lines()
            .any(|l| l.starts_with("T_living") && l.contains("output") && l.contains(" K ")),
        "{text}"
    );

    // Two hours, heat in the living room after the first: it warms faster than the hall.
    std::fs::write(d.join("in.csv"), "time,Q_living\n0,0\n3600,3000\n").unwrap();
    let args = [
        "fmu",
        "simulate",
        "house.fmu",
        "--start",
        "864000",
        "--stop",
        "871200",
        "--step",
        "600",
        "--inputs",
        "in.csv",
        // The other eight rooms' heat stays at its start value, 0 W.
        "--allow-missing-inputs",
        "--set",
        "T_start=291.15",
        "--out",
        "run.csv",
    ];
    succeed(&args, d);
    let (header, rows) = csv(&d.join("run.csv"));
    assert_eq!(rows.len(), 13, "start and 12 steps");
    assert_eq!(rows[0][1], 291.15, "T_start was set");
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    let (living, hall) = (col("T_living"), col("T_hall"));
    let rise = |c: usize| rows[12][c] - rows[6][c];
    assert!(
        rise(living) > rise(hall) + 0.5,
        "living {} hall {}",
        rise(living),
        rise(hall)
    );
    // The same run as Parquet, every value as in the CSV.
    let mut parquet = args.to_vec();
    *parquet.last_mut().unwrap() = "run.parquet";
    succeed(&parquet, d);
    use polars::prelude::{ParquetReader, SerReader};
    let df = ParquetReader::new(std::fs::File::open(d.join("run.parquet")).unwrap())
        .finish()
        .unwrap();
    let names: Vec<String> = df
        .get_column_names()
        .iter()
        .map(|n| n.to_string())
        .collect();
    assert_eq!(names, header);
    let living_column: Vec<f64> = df
        .column("T_living")
        .unwrap()
        .f64()
        .unwrap()
        .into_no_null_iter()
        .collect();
    assert_eq!(
        living_column,
        rows.iter().map(|r| r[living]).collect::<Vec<_>>()
    );

    let out = fsid(&["fmu", "info", "in.csv"], d);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("in.csv: not an FMU: not a zip archive"));
}

/// A copied (or `cargo install`ed) fsid, without the emulator's library
/// beside it, says in one line how to point it at one; with
/// `FSID_EMULATOR_LIB` it exports the same FMU.
#[test]
fn a_copied_fsid_exports_the_emulator_with_the_library_named() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let built = std::path::Path::new(env!("CARGO_BIN_EXE_fsid"));
    let copy = d.join("fsid");
    if std::fs::hard_link(built, &copy).is_err() {
        std::fs::copy(built, &copy).unwrap();
    }
    let run = |lib: Option<&std::path::Path>| {
        let mut c = std::process::Command::new(&copy);
        c.args(["fmu", "export-emulator", "-o", "house.fmu"])
            .current_dir(d)
            .env_remove("FSID_EMULATOR_LIB");
        if let Some(lib) = lib {
            c.env("FSID_EMULATOR_LIB", lib);
        }
        c.output().unwrap()
    };
    let out = run(None);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("and FSID_EMULATOR_LIB unset"), "{err}");
    assert!(!d.join("house.fmu").exists());
    let lib = [
        built.with_file_name("libfsid_emulator.so"),
        built.parent().unwrap().join("deps/libfsid_emulator.so"),
    ]
    .into_iter()
    .find(|p| p.is_file())
    .expect("cargo built libfsid_emulator.so beside fsid");
    let out = run(Some(&lib));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let info = succeed(&["fmu", "info", "house.fmu"], d);
    assert!(info.contains("T_living"), "{info}");
}

/// `fsid excite` on an FMU plant: the thermostat's heat split over the
/// map's zones (equally, or by the zones' areas), every zone logged.
#[test]
fn excite_drives_an_fmu_plant() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert!(fsid(&["fmu", "export-emulator", "-o", "house.fmu"], d)
        .status
        .success());
    let map = "floor_area = 140.0\n[outputs]\nT_living = \"T_living\"\nT_hall = \"T_hall\"\n[inputs]\nQ_living = \"Q_living\"\nQ_hall = \"Q_hall\"\n";
    std::fs::write(d.join("map.toml"), map).unwrap();
    succeed(
        &[
            "-q",
            "excite",
            "--days",
            "2",
            "--plant",
            "fmu:house.fmu",
            "--plant-map",
            "map.toml",
            "-o",
            "x.csv",
        ],
        d,
    );
    let (header, rows) = csv(&d.join("x.csv"));
    assert_eq!(
        header,
        [
            "time",
            "Ta",
            "Isol",
            "T_hall",
            "T_living",
            "Q_hall",
            "Q_living",
            "Ttrue_hall",
            "Ttrue_living"
        ]
    );
    assert_eq!(rows.len(), 48);
    assert!(
        rows.iter().all(|r| (r[5] - r[6]).abs() < 1e-9),
        "equal shares"
    );
    assert!(rows.iter().any(|r| r[6] > 0.0), "the thermostat heats");

    // With the zones' floor areas, the heat goes by area: 40 to 100 m2.
    let map = map.replace(
        "floor_area = 140.0\n",
        "floor_area = 140.0\nzone_areas = { living = 40.0, hall = 100.0 }\n",
    );
    std::fs::write(d.join("areas.toml"), &map).unwrap();
    let args = [
        "-q",
        "excite",
        "--days",
        "1",
        "--plant",
        "fmu:house.fmu",
        "--plant-map",
        "areas.toml",
        "-o",
        "a.csv",
    ];
    succeed(&args, d);
    let (_, rows) = csv(&d.join("a.csv"));
    assert!(rows.iter().any(|r| r[6] > 0.0), "the thermostat heats");
    assert!(
        // The CSV keeps heat to 0.01 W.
        rows.iter().all(|r| (r[5] - 2.5 * r[6]).abs() < 0.03),
        "shares by area"
    );
    std::fs::write(
        d.join("bad.toml"),
        map.replace("hall = 100.0", "hall = 10.0"),
    )
    .unwrap();
    let out = fsid(
        &[
            "excite",
            "--plant",
            "fmu:house.fmu",
            "--plant-map",
            "bad.toml",
        ],
        d,
    );
    assert!(
        String::from_utf8_lossy(&out.stderr).contains(
            "bad.toml: zone_areas add up to 50 m2, floor_area is 140: expected the same total"
        ),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );

    let out = fsid(&["excite", "--plant", "fmu:house.fmu", "-o", "y.csv"], d);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("this plant needs --plant-map"));
}

#[path = "../../fmi/tests/common/mod.rs"]
mod fmus;

#[test]
fn a_model_exchange_fmu_is_integrated_by_fsid() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fmus::build("thermostat", d);
    let out = fsid(&["fmu", "info", "thermostat.fmu"], d);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("model exchange  thermostat (1 continuous state, 2 event indicators)"),
        "{text}"
    );
    // Model exchange only: simulate takes it without being told.
    succeed(
        &[
            "fmu",
            "simulate",
            "thermostat.fmu",
            "--stop",
            "1200",
            "--step",
            "60",
            "--out",
            "t.csv",
        ],
        d,
    );
    let (header, rows) = csv(&d.join("t.csv"));
    assert_eq!(header, ["time", "Q", "step_events", "T_out"]);
    // The room falls from 21 degC towards 5 (tau = 10 000 s) and the heater
    // comes on at 20 degC, at 10 000 ln(16/15) = 645.4 s.
    for r in &rows {
        let heating = r[0] > 645.4;
        assert_eq!(r[1], if heating { 2500.0 } else { 0.0 }, "{r:?}");
    }
    let t600 = rows.iter().find(|r| r[0] == 600.0).unwrap()[3];
    let exact = 5.0 + 16.0 * (-600.0f64 / 1e4).exp();
    assert!((t600 - exact).abs() < 1e-4, "{t600} vs {exact}");

    let out = fsid(
        &[
            "fmu",
            "simulate",
            "thermostat.fmu",
            "--interface",
            "co-simulation",
        ],
        d,
    );
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        e.contains("the FMU has no co-simulation interface (model exchange only)"),
        "{e}"
    );
}

#[test]
fn an_fmu_that_crashes_ends_its_worker_not_fsid() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fmus::build("crash", d);
    let out = fsid(
        &[
            "fmu",
            "simulate",
            "crash.fmu",
            "--stop",
            "200",
            "--step",
            "10",
            "--out",
            "c.csv",
        ],
        d,
    );
    assert_eq!(out.status.code(), Some(1));
    let e = String::from_utf8_lossy(&out.stderr);
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(
        e.contains("crash.fmu: at t = 100: the FMU crashed during a step (its worker process died of signal 11 (SIGSEGV, a segmentation fault)); the 11 rows before it are in c.csv"),
        "{e}"
    );
    // What it had: 20 degC cooling with a time constant of 1000 s, to t = 100 s.
    let (_, rows) = csv(&d.join("c.csv"));
    let last = rows.last().unwrap();
    assert_eq!(last[0], 100.0);
    assert!((last[1] - 20.0 * (-0.1f64).exp()).abs() < 1e-4, "{last:?}");
}

#[test]
fn in_process_and_in_a_worker_the_trajectory_is_the_same() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fmus::build("thermostat", d);
    let run = |extra: &[&str], out: &str| {
        let mut args = vec![
            "fmu",
            "simulate",
            "thermostat.fmu",
            "--stop",
            "7200",
            "--out",
            out,
        ];
        args.extend_from_slice(extra);
        let o = fsid(&args, d);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read_to_string(d.join(out)).unwrap()
    };
    assert_eq!(run(&[], "worker.csv"), run(&["--in-process"], "inside.csv"));
}

/// A model-exchange FMU with an input, as a plant: `fmu simulate --inputs`
/// against the exact solution, and `excite` closing the thermostat's loop
/// through it (the inputs set in continuous time, the integration restarted).
#[test]
fn a_model_exchange_fmu_takes_inputs_and_serves_as_a_plant() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fmus::build("room", d);
    // 2 kW from t = 1 h: from 20 degC towards 5, then towards 25 (tau = 10 000 s).
    std::fs::write(d.join("in.csv"), "time,Q\n0,0\n3600,2000\n").unwrap();
    succeed(
        &[
            "fmu", "simulate", "room.fmu", "--stop", "7200", "--step", "600", "--inputs", "in.csv",
            "--set", "C=1e6", "--out", "r.csv",
        ],
        d,
    );
    let last = csv(&d.join("r.csv")).1.last().unwrap()[1];
    let at_1h = 278.15 + 15.0 * (-0.36f64).exp();
    let exact = 298.15 + (at_1h - 298.15) * (-0.36f64).exp();
    assert!((last - exact).abs() < 1e-4, "{last} vs {exact}");

    let map = "floor_area = 20.0\ninterface = \"model-exchange\"\n[outputs]\nT_room = \"T\"\n[inputs]\nQ_room = \"Q\"\n[parameters]\nC = 5e5\n";
    std::fs::write(d.join("map.toml"), map).unwrap();
    let truth = one_day_of_the_room("fmu:room.fmu", d);
    assert_eq!(truth.len(), 24);
    // The thermostat's band, 21..23 degC, held by 3 kW against 5 degC outside through 10 mK/W.
    assert!(truth.iter().all(|t| (20.8..23.2).contains(t)), "{truth:?}");
}

/// After fmi2Fatal nothing may be called, not even fmi2FreeInstance: the
/// test FMU aborts if it is, so a clean exit shows the importer obeys.
#[test]
fn after_fmi2fatal_the_fmu_is_not_called_again() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fmus::build("fatal", d);
    for isolation in [&[][..], &["--in-process"][..]] {
        let mut args = vec![
            "fmu",
            "simulate",
            "fatal.fmu",
            "--stop",
            "100",
            "--step",
            "10",
        ];
        args.extend_from_slice(isolation);
        let out = fsid(&args, d);
        assert_eq!(out.status.code(), Some(1), "{isolation:?}");
        let e = String::from_utf8_lossy(&out.stderr);
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(
            e.contains("at t = 50: fmi2GetDerivatives returned fmi2Fatal (the FMU's log: [fsid fmi2Fatal fatal] the model's state is corrupt at t = 5"),
            "{e}"
        );
    }
}

/// `fmus/switch.c`: a fan that switches only at an event once its input
/// passes 0.5, integrated by fsid in a worker. Held, the fan starts at the
/// input's step at 1 h; linear (FMPy's reading of the same rows), when the
/// line from 0 to 1 passes 0.5, at 30 min. Both against the exact solution.
#[test]
fn model_exchange_follows_an_input_step_held_or_interpolated() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fmus::build("switch", d);
    std::fs::write(d.join("in.csv"), "time,u,Ta\n0,0,5\n3600,1,5\n7200,1,5\n").unwrap();
    let room = |temp: f64, on: bool, s: f64| {
        let target = if on { 25.0 } else { 5.0 };
        target + (temp - target) * (-s / 1e4f64).exp()
    };
    for (mode, switch) in [("hold", 3600.0), ("linear", 1800.0)] {
        let out = format!("{mode}.csv");
        succeed(
            &[
                "fmu",
                "simulate",
                "switch.fmu",
                "--stop",
                "7200",
                "--step",
                "600",
                "--inputs",
                "in.csv",
                "--inputs-interpolation",
                mode,
                "--out",
                &out,
            ],
            d,
        );
        let (header, rows) = csv(&d.join(&out));
        assert_eq!(header, ["time", "T", "Ta_out"]);
        assert_eq!(rows.len(), 13);
        for r in &rows {
            let exact = if r[0] <= switch {
                room(15.0, false, r[0])
            } else {
                room(room(15.0, false, switch), true, r[0] - switch)
            };
            assert!((r[1] - exact).abs() < 1e-4, "{mode}: {r:?} vs {exact}");
        }
    }
}

/// `fmus/clock.c` accepts only communication points that are exactly
/// t0 + n h, as a fixed-step (Simulink) FMU does: ten seconds of 0.01 s
/// steps (a sum of steps drifts from 0.03 s on), a negative start, and a
/// last step shortened to land on the stop.
#[test]
fn communication_points_are_t0_plus_n_h_and_the_last_is_the_stop() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fmus::build("clock", d);
    let run = |start: &str, stop: &str, step: &str, extra: &[&str]| {
        let mut args = vec![
            "fmu",
            "simulate",
            "clock.fmu",
            "--start",
            start,
            "--stop",
            stop,
            "--step",
            step,
            "--out",
            "c.csv",
        ];
        args.extend_from_slice(extra);
        succeed(&args, d);
        csv(&d.join("c.csv"))
    };
    for extra in [&[][..], &["--in-process"][..]] {
        let (header, rows) = run("0", "10", "0.01", extra);
        assert_eq!(header, ["time", "steps", "last", "u_seen"]);
        assert_eq!(rows.len(), 1001);
        for (k, r) in rows.iter().enumerate() {
            assert_eq!(r[0], k as f64 * 0.01, "row {k}");
            assert_eq!(r[1], k as f64, "the FMU took every step");
        }
        assert_eq!(rows[1000][0], 10.0);
        assert_eq!(rows[1000][2], 999.0 * 0.01);
    }
    // `--start -86400` as well as `--start=-86400`.
    let (_, rows) = run("-86400", "-86399.9", "0.01", &[]);
    assert_eq!(rows.len(), 11);
    assert_eq!(rows[10][0], -86399.9);
    assert_eq!(rows[10][1], 10.0);
    // 0.3 s steps to 1 s: n 0.3 for n = 0..3 (3 x 0.3 is 0.8999999999999999
    // in binary, as it should be) and a last step of about 0.1 s to 1.
    let (_, rows) = run("0", "1", "0.3", &["--set", "h=0.3"]);
    let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(times, [0.0, 0.3, 2.0 * 0.3, 3.0 * 0.3, 1.0]);
}

/// What a user gets wrong in `--inputs` and the step: one line naming the file, column and row.
#[test]
fn bad_inputs_and_steps_are_refused_with_what_was_expected() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fmus::build("switch", d);
    let refused = |csv: &str, step: &str| {
        std::fs::write(d.join("in.csv"), csv).unwrap();
        let args = [
            "fmu",
            "simulate",
            "switch.fmu",
            "--stop",
            "7200",
            "--step",
            step,
            "--inputs",
            "in.csv",
            "--out",
            "never.csv",
        ];
        let out = fsid(&args, d);
        assert_eq!(
            out.status.code(),
            Some(1),
            "{csv}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(!d.join("never.csv").exists(), "no output for a refused run");
        let e = String::from_utf8_lossy(&out.stderr).into_owned();
        assert_eq!(e.lines().count(), 1, "{e}");
        e
    };
    let e = refused("time,u,Ta\n0,0,5\n3600,NaN,5\n", "600");
    assert!(
        e.contains("in.csv: column `u`, row 2: missing or not a finite number"),
        "{e}"
    );
    let e = refused("time,u,Ta\n0,0,5\n3600,1,\n", "600");
    assert!(e.contains("in.csv: column `Ta`, row 2:"), "{e}");
    let e = refused("time,u\n0,0\n3600,1\n", "600");
    assert!(
        e.contains("in.csv: no column for the FMU's input `Ta`: expected a column per input (--allow-missing-inputs keeps their start values)"),
        "{e}"
    );
    let e = refused("time,u,Ta\n0,0,5\n", "9000");
    assert!(
        e.contains("--step 9000: longer than the interval from --start 0 to --stop 7200"),
        "{e}"
    );
    // Asked for, a missing input keeps its start value (5 degC here, as the file had).
    std::fs::write(d.join("in.csv"), "time,u\n0,0\n3600,1\n").unwrap();
    succeed(
        &[
            "fmu",
            "simulate",
            "switch.fmu",
            "--stop",
            "7200",
            "--step",
            "600",
            "--inputs",
            "in.csv",
            "--allow-missing-inputs",
            "--out",
            "ok.csv",
        ],
        d,
    );
    assert_eq!(csv(&d.join("ok.csv")).1.len(), 13);
}

/// `[weather]` in the plant map: the weather file's outdoor air into the
/// FMU's input, in the FMU's unit (here K), from the same weather that
/// excite writes as `Ta`. The test FMU echoes it as an output, mapped as
/// the zone's temperature, so the log's truth column must be its Ta column.
#[test]
fn weather_reaches_an_fmu_plant_through_the_map() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fmus::build_edited("switch", d, "kelvin", |xml| {
        xml.replace(
            r#"<Real unit="degC" start="5"/>"#,
            r#"<Real unit="K" start="278.15"/>"#,
        )
        .replace(r#"<Real unit="degC"/>"#, r#"<Real unit="K"/>"#)
    });
    let map = "floor_area = 20.0\ninterface = \"model-exchange\"\n[outputs]\nT_room = \"Ta_out\"\n[inputs]\nQ_room = \"u\"\n[weather]\nTa = \"Ta\"\n";
    std::fs::write(d.join("map.toml"), map).unwrap();
    let excite = |map: &str| {
        fsid(
            &[
                "-q",
                "excite",
                "--days",
                "1",
                "--plant",
                "fmu:kelvin.fmu",
                "--plant-map",
                map,
                "--sensor",
                "room",
                "-o",
                "x.csv",
            ],
            d,
        )
    };
    let out = excite("map.toml");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (header, rows) = csv(&d.join("x.csv"));
    assert_eq!(
        header,
        ["time", "Ta", "Isol", "T_room", "Q_room", "Ttrue_room"]
    );
    assert_eq!(rows.len(), 24);
    let span = rows.iter().map(|r| r[1]).fold(f64::NEG_INFINITY, f64::max)
        - rows.iter().map(|r| r[1]).fold(f64::INFINITY, f64::min);
    assert!(span > 1.0, "a day of weather moves: {span} K");
    for r in &rows {
        assert!(
            (r[5] - r[1]).abs() < 1e-3,
            "the FMU saw {} degC, excite wrote Ta {}",
            r[5],
            r[1]
        );
    }
    // A weather signal fsid does not have, and an FMU input in a unit it cannot convert.
    std::fs::write(
        d.join("bad.toml"),
        map.replace("Ta = \"Ta\"", "Ta = \"Tb\""),
    )
    .unwrap();
    let e = String::from_utf8_lossy(&excite("bad.toml").stderr).into_owned();
    assert!(e.contains("bad.toml:") && e.contains("Tb"), "{e}");
    std::fs::write(
        d.join("unit.toml"),
        map.replace("Ta = \"Ta\"", "Ta = \"Isol\""),
    )
    .unwrap();
    let e = String::from_utf8_lossy(&excite("unit.toml").stderr).into_owned();
    assert!(
        e.contains("kelvin.fmu: `Ta` is in K: expected W/m2 for the weather's Isol"),
        "{e}"
    );
}

/// `fmus/switch.c` as a plant in model exchange: excite's thermostat turns
/// its fan input on and off, each change an event the FMU sees, so the room
/// (5 degC outside, 25 degC with the fan on) stays in the band, 21..23 degC.
/// Without input events the fan never starts and the room falls to 5 degC.
#[test]
fn a_plant_whose_fan_switches_at_events_follows_the_thermostat() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fmus::build("switch", d);
    let map = "floor_area = 20.0\ninterface = \"model-exchange\"\n[outputs]\nT_room = \"T\"\n[inputs]\nQ_room = \"u\"\n";
    std::fs::write(d.join("map.toml"), map).unwrap();
    let truth = one_day_of_the_room("fmu:switch.fmu", d);
    assert_eq!(truth.len(), 24);
    assert!(truth.iter().all(|t| (20.8..23.2).contains(t)), "{truth:?}");
}

/// `fmu info` as `fmpy info` has it: description, platforms, variability,
/// units through declared types, columns aligned whatever the names' length;
/// and a wrong model identifier names the FMU once.
#[test]
fn fmu_info_shows_units_platforms_and_variability_aligned() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fmus::build_edited("clock", d, "clock", |xml| {
        xml.replace(
            r#"<ScalarVariable name="u" "#,
            r#"<ScalarVariable name="a.rather.long.modelica.name.of.an.input" "#,
        )
    });
    let text = succeed(&["fmu", "info", "clock.fmu"], d);
    assert!(
        text.contains(
            "description     A fixed-step clock that refuses a drifting communication point"
        ),
        "{text}"
    );
    assert!(text.contains("platforms       linux64\n"), "{text}");
    let table: Vec<&str> = text
        .lines()
        .skip_while(|l| !l.starts_with("variable "))
        .collect();
    assert_eq!(table.len(), 6, "{text}");
    // Every column starts where its header does.
    for header in ["causality", "variability", "type"] {
        let at = table[0].find(header).unwrap();
        for line in &table[1..] {
            let (before, cell) = (&line[at - 1..at], &line[at..at + 1]);
            assert!(before == " " && cell != " ", "{header}: {line}\n{text}");
        }
    }
    let last = table.iter().find(|l| l.starts_with("last ")).unwrap();
    assert_eq!(last.find(" s (h) ").map(|i| i + 1), table[0].find("unit"));
    assert!(
        last.contains(" output ") && last.contains(" discrete "),
        "{last}"
    );
    // Its unit from the declared type Modelica.SIunits.Time, shown in hours.
    assert!(last.contains(" s (h) "), "{last}");
    assert!(!text.contains("Modelica.SIunits"), "{text}");

    fmus::build_edited("clock", d, "wrong", |xml| {
        xml.replace(r#"modelIdentifier="clock""#, r#"modelIdentifier="nope""#)
    });
    let out = fsid(&["fmu", "simulate", "wrong.fmu"], d);
    let e = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(e.matches("wrong.fmu").count(), 1, "{e}");
    assert!(
        e.contains(
            "no Linux binary binaries/linux64/nope.so: binaries/linux64/ holds clock.so instead"
        ),
        "{e}"
    );
}

/// `fsid excite` for a day on a one-room FMU plant through `map.toml`, the
/// room's sensor named: the true air temperatures it logged, hourly.
fn one_day_of_the_room(plant: &str, d: &std::path::Path) -> Vec<f64> {
    common::a_day_of_the_room(plant, d)
        .1
        .iter()
        .map(|r| *r.last().unwrap())
        .collect()
}

/// `fmus/overflow.c` recurses without end in a step: the worker's stack
/// overflows, and fsid says so in its one line (the runtime's own report
/// is not passed on), keeping the rows before it.
#[test]
fn a_stack_overflow_in_the_fmu_is_the_workers_crash_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fmus::build("overflow", d);
    let args = [
        "fmu",
        "simulate",
        "overflow.fmu",
        "--stop",
        "200",
        "--step",
        "10",
        "--out",
        "o.csv",
    ];
    let out = fsid(&args, d);
    assert_eq!(out.status.code(), Some(1));
    let e = String::from_utf8_lossy(&out.stderr);
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(
        e.contains("overflow.fmu: at t = 100: the FMU crashed during a step (its worker process died of signal 6 (SIGABRT, an abort): its stack overflowed)"),
        "{e}"
    );
}

/// The processes whose parent is `pid`.
fn children(pid: u32) -> Vec<u32> {
    let mut found = vec![];
    for entry in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(stat) = std::fs::read_to_string(entry.path().join("stat")) else {
            continue;
        };
        // pid (comm) state ppid ...: comm may hold spaces, so from its closing paren.
        let Some(rest) = stat.rsplit_once(") ").map(|(_, r)| r) else {
            continue;
        };
        let ppid: Option<u32> = rest.split_whitespace().nth(1).and_then(|p| p.parse().ok());
        if ppid == Some(pid) {
            found.extend(
                entry
                    .file_name()
                    .to_str()
                    .and_then(|p| p.parse::<u32>().ok()),
            );
        }
    }
    found
}

/// Whether process `pid` still runs (a zombie does not).
fn running(pid: u32) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat")).is_ok_and(|s| {
        s.rsplit_once(") ")
            .is_some_and(|(_, r)| !r.starts_with('Z'))
    })
}

/// `fsid fmu simulate` on `fmus/hang.c`, which never returns from a step
/// past t = 100, interrupted with `signal` once its worker hangs: the worker
/// is gone within two seconds, and no temporary is left.
fn hang_and_send(signal: &str) -> Option<i32> {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fmus::build("hang", d);
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_fsid"))
        .args([
            "fmu", "simulate", "hang.fmu", "--stop", "200", "--step", "10", "--out", "h.csv",
        ])
        .current_dir(d)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    let worker = loop {
        if let Some(&w) = children(child.id()).first() {
            break w;
        }
        assert!(started.elapsed().as_secs() < 60, "no FMU worker started");
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    // Let it reach the hang (t = 100 s of the FMU is a few steps).
    std::thread::sleep(std::time::Duration::from_millis(500));
    assert!(running(worker), "the worker hangs, it has not ended");
    let sent = std::process::Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let status = child.wait().unwrap();
    let gone = std::time::Instant::now();
    while running(worker) && gone.elapsed().as_secs() < 2 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert!(
        !running(worker),
        "{signal}: the FMU worker {worker} outlived fsid"
    );
    let left: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(left.is_empty(), "{signal}: left {left:?}");
    status.code()
}

#[test]
fn sigterm_or_sigint_of_fsid_ends_a_hanging_fmu_worker() {
    assert_eq!(hang_and_send("-TERM"), Some(143));
    assert_eq!(hang_and_send("-INT"), Some(130));
}

#[test]
fn sigkill_of_fsid_ends_a_hanging_fmu_worker() {
    assert_eq!(hang_and_send("-KILL"), None);
}

/// A test FMU's name, the edit of its modelDescription.xml that breaks a
/// rule, and the line fsid answers.
type BrokenDescription = (&'static str, fn(String) -> String, &'static str);

/// FMUs whose modelDescription.xml breaks FMI 2.0's rules: `fmu info`
/// and `fmu simulate` refuse each with one line naming the FMU's file and
/// what in it is wrong (the FMU's default step, not the user's `--step`).
#[test]
fn fmus_that_break_fmi_2_rules_are_refused_naming_the_fmu() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases: [BrokenDescription; 5] = [
        (
            "duplicate",
            |x| x.replace(r#"name="t_crash""#, r#"name="T""#),
            "duplicate.fmu: modelDescription.xml: ScalarVariable 3 (`T`): a second variable of this name",
        ),
        (
            "start",
            |x| x.replace(r#"start="100""#, r#"start="soon""#),
            "start.fmu: modelDescription.xml: ScalarVariable 3 (`t_crash`): start=\"soon\" is not a Real value",
        ),
        (
            "step",
            |x| x.replace("<ModelVariables>", r#"<DefaultExperiment stepSize="-1"/><ModelVariables>"#),
            "step.fmu: modelDescription.xml: <DefaultExperiment> stepSize=\"-1\": expected a positive number",
        ),
        (
            "nointerface",
            |x| x.replace(r#"<ModelExchange modelIdentifier="crash"/>"#, ""),
            "nointerface.fmu: modelDescription.xml: neither <CoSimulation> nor <ModelExchange>",
        ),
        (
            "path",
            |x| x.replace(r#"modelIdentifier="crash""#, r#"modelIdentifier="../crash""#),
            "path.fmu: modelDescription.xml: <ModelExchange> modelIdentifier=\"../crash\": expected a C identifier",
        ),
    ];
    for (file, edit, says) in cases {
        fmus::build_edited("crash", d, file, edit);
        for command in ["info", "simulate"] {
            let fmu = format!("{file}.fmu");
            let out = fsid(
                &["fmu", command, &fmu, "--out", "o.csv"][..if command == "info" { 3 } else { 5 }],
                d,
            );
            let e = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(1), "{file} {command}: {e}");
            assert_eq!(e.lines().count(), 1, "{file} {command}: {e}");
            assert!(
                e.contains(says),
                "{file} {command}: `{e}` should say `{says}`"
            );
            assert!(
                !e.contains("--step"),
                "{file} {command}: the FMU's, not the user's: {e}"
            );
        }
    }
    assert!(!d.join("o.csv").exists());
}

/// An FMU with a Windows binary only: `fmu info` reads it, `fmu simulate`
/// says it has binaries for win64 only; a modelDescription.xml whose
/// header claims 1 GiB is refused before it is inflated.
#[test]
fn a_win64_only_fmu_and_a_huge_description_are_said_as_such() {
    use std::io::Write;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let xml = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fmi/tests/fmus/crash.xml"),
    )
    .unwrap();
    let mut z = zip::ZipWriter::new(std::fs::File::create(d.join("win.fmu")).unwrap());
    let stored =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    z.start_file("modelDescription.xml", stored).unwrap();
    z.write_all(xml.as_bytes()).unwrap();
    z.start_file("binaries/win64/crash.dll", stored).unwrap();
    z.write_all(b"MZ").unwrap();
    z.finish().unwrap();
    succeed(&["fmu", "info", "win.fmu"], d);
    let out = fsid(&["fmu", "simulate", "win.fmu", "--out", "o.csv"], d);
    let e = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{e}");
    assert!(
        e.contains("win.fmu: no Linux binary binaries/linux64/crash.so: the FMU has binaries for win64 only"),
        "{e}"
    );
    // The same archive with the description's size in its central directory set to 1 GiB.
    let mut bytes = std::fs::read(d.join("win.fmu")).unwrap();
    let central = bytes
        .windows(4)
        .position(|w| w == [0x50, 0x4b, 0x01, 0x02])
        .unwrap();
    bytes[central + 24..central + 28].copy_from_slice(&(1u32 << 30).to_le_bytes());
    std::fs::write(d.join("bomb.fmu"), bytes).unwrap();
    let out = fsid(&["fmu", "info", "bomb.fmu"], d);
    let e = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{e}");
    assert!(
        e.contains("bomb.fmu: modelDescription.xml inflates to 1073741824 bytes or more, over the 268435456 bytes fsid reads of it"),
        "{e}"
    );
}
