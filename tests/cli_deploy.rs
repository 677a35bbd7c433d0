//! `fsid deploy-mpc` as a user runs it: identification data from the
//! emulator, a fitted model, then the closed loop against the emulator with
//! the thermostat baseline, and the errors that must come before the loop.

mod common;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use common::fsid;

/// January data and a model of all nine zones, made once for every test here.
fn model() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap().keep();
        let out = fsid(&["-q", "excite", "--step", "900", "-o", "jan.csv"], &dir);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let out = fsid(&["-q", "fit", "jan.csv", "-o", "model.json"], &dir);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        dir
    })
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Two weeks of January (8 to 22), every 30 minutes over a day ahead: the
/// MPC keeps comfort at least as well as the thermostat with less heat.
#[test]
fn the_mpc_beats_the_thermostat_in_january_and_its_gain_settles() {
    let dir = model();
    let args = [
        "-q",
        "deploy-mpc",
        "model.json",
        "--start",
        "01-08",
        "--days",
        "14",
        "--step",
        "1800",
        "--horizon",
        "48",
        "--baseline",
        "--out",
        "jan",
    ];
    let out = fsid(&args, dir);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let k = json(&dir.join("jan/kpis.json"));
    let (mpc, base) = (&k["mpc"], &k["baseline"]);
    let f = |v: &serde_json::Value, key: &str| v[key].as_f64().unwrap();
    assert!(f(mpc, "energy_kwh") < f(base, "energy_kwh"), "{mpc} {base}");
    assert!(f(mpc, "tdis_tot") <= f(base, "tdis_tot"), "{mpc} {base}");
    assert_eq!(f(mpc, "days"), 14.0);
    assert_eq!(mpc["fallbacks"], 0);
    // BOPTEST's tdis_tot is per zone.
    assert!((f(mpc, "tdis_tot") * 9.0 - f(mpc, "discomfort_kelvin_hours")).abs() < 1e-9);

    // Figure 6: after two days every gain element changes by less than 1 % per step.
    let text = std::fs::read_to_string(dir.join("jan/closed_loop.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|c| c.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    assert_eq!(rows.len(), 14 * 48);
    let gains: Vec<usize> = (0..header.len())
        .filter(|&i| header[i].starts_with("K_"))
        .collect();
    let mut checked = 0;
    for &i in &gains {
        let scale = rows.iter().map(|r| r[i].abs()).fold(0.0, f64::max);
        if scale < 1e-6 {
            continue;
        }
        checked += 1;
        for k in 96..rows.len() {
            let change = (rows[k][i] - rows[k - 1][i]).abs();
            assert!(
                change < 0.01 * rows[k - 1][i].abs().max(1e-3 * scale),
                "{} at step {k}",
                header[i]
            );
        }
    }
    assert!(checked >= 9, "every zone's air has a gain: {checked}");
    // P is recorded whole (its upper triangle); its diagonal is the sigma band squared.
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (p, sigma) = (col("P_Ti_living_Ti_living"), col("sigma_Ti_living"));
    assert!(rows
        .iter()
        .all(|r| (r[p] - r[sigma] * r[sigma]).abs() <= 1e-9 * r[p].abs().max(1e-12)));
    for fig in [
        "fig5_closed_loop.svg",
        "fig6_kalman_gain.svg",
        "fig7_observer.svg",
        "closed_loop.parquet",
    ] {
        assert!(dir.join("jan").join(fig).is_file(), "{fig}");
    }
}

fn fails_with(args: &[&str], dir: &Path, expected: &str) {
    let out = fsid(args, dir);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains(expected), "{err}");
}

#[test]
fn bad_input_gets_one_line_before_the_loop() {
    let dir = model();
    std::fs::write(
        dir.join("upside.toml"),
        "[night]\nlow = 22.0\nhigh = 18.0\n",
    )
    .unwrap();
    fails_with(
        &[
            "deploy-mpc",
            "model.json",
            "--comfort",
            "upside.toml",
            "--out",
            "bad",
        ],
        dir,
        "upside.toml: [night] low = 22 is above high = 18: expected low <= high, in degC",
    );
    // A model of the living room only does not drive the other eight heaters.
    let out = fsid(
        &[
            "-q",
            "fit",
            "jan.csv",
            "--zone",
            "living",
            "--structure",
            "Ti",
            "-o",
            "living.json",
        ],
        dir,
    );
    assert!(out.status.success());
    fails_with(
        &["deploy-mpc", "living.json", "--out", "bad"],
        dir,
        "living.json: the plant's input Q_kitchen is not an input of the model",
    );
    // Three days of weather cannot serve two weeks.
    let mut weather =
        String::from("#LOCATION,Uccle,,,,,50.8,4.35,1.0,100\ntime,Ta,GHI,DNI,DHI,T_sky\n");
    for h in 0..72 {
        weather += &format!("{},2.0,0,0,0,-10\n", 7 * 86_400 + h * 3600);
    }
    std::fs::write(dir.join("short.csv"), weather).unwrap();
    fails_with(
        &[
            "deploy-mpc",
            "model.json",
            "--weather",
            "short.csv",
            "--start",
            "01-08",
            "--days",
            "14",
            "--out",
            "bad",
        ],
        dir,
        "short.csv: the forecast covers",
    );
    assert!(!dir.join("bad/kpis.json").exists(), "nothing written");
}

/// The emulator exported as an FMU and driven through the importer as the
/// plant closes the same loop as the emulator in process (noise off, so
/// that the zones' order in the plant map does not change the noise draws).
#[test]
fn an_fmu_plant_closes_the_same_loop() {
    let dir = model();
    let out = fsid(&["fmu", "export-emulator", "-o", "house.fmu"], dir);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let zones = [
        "living", "kitchen", "hall", "office", "bed1", "bed2", "bed3", "bathroom", "landing",
    ];
    let mut map = String::from("floor_area = 140.0\n[outputs]\n");
    for z in zones {
        map += &format!("T_{z} = \"T_{z}\"\n");
    }
    map += "[inputs]\n";
    for z in zones {
        map += &format!("Q_{z} = \"Q_{z}\"\n");
    }
    std::fs::write(dir.join("map.toml"), &map).unwrap();
    let common = [
        "-q",
        "deploy-mpc",
        "model.json",
        "--start",
        "01-08",
        "--days",
        "2",
        "--noise",
        "0",
    ];
    let via = [
        &common[..],
        &[
            "--plant",
            "fmu:house.fmu",
            "--plant-map",
            "map.toml",
            "--out",
            "via-fmu",
        ],
    ]
    .concat();
    let out = fsid(&via, dir);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = fsid(&[&common[..], &["--out", "in-process"]].concat(), dir);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (a, b) = (
        json(&dir.join("via-fmu/kpis.json")),
        json(&dir.join("in-process/kpis.json")),
    );
    for key in ["energy_kwh", "discomfort_kelvin_hours"] {
        let (x, y) = (
            a["mpc"][key].as_f64().unwrap(),
            b["mpc"][key].as_f64().unwrap(),
        );
        assert!(
            (x - y).abs() <= 1e-6 * y.abs().max(1.0),
            "{key}: {x} through the FMU, {y} in process"
        );
    }
    // A plant map that names a variable the FMU does not have.
    std::fs::write(
        dir.join("badmap.toml"),
        map.replace("\"T_hall\"", "\"hall.T\""),
    )
    .unwrap();
    fails_with(
        &[
            "deploy-mpc",
            "model.json",
            "--plant",
            "fmu:house.fmu",
            "--plant-map",
            "badmap.toml",
            "--out",
            "bad",
        ],
        dir,
        "house.fmu: no variable `hall.T` (T_hall in the plant map)",
    );
    assert!(
        !dir.join("bad").exists(),
        "no output folder for a plant that did not start"
    );
    fails_with(
        &[
            "deploy-mpc",
            "model.json",
            "--plant",
            "fmu:house.fmu",
            "--out",
            "bad",
        ],
        dir,
        "this plant needs --plant-map",
    );
}
