//! Learned gains profiles (`fsid fit --gains`) and the gains the MPC
//! forecasts (`deploy-mpc --gains`), against the truth that made the data:
//! the built-in house's residential schedule in datasets/house.toml, and a
//! fleet house's measured `Qg_house`.

use crate::common;

use common::{fsid, succeed};
use serde_json::Value;

/// The built-in house as its file describes it: the residential schedule
/// (W per m2, hour 0 to 23), each zone's floor area and whether it has the
/// schedule, and the convective share of the gains. Read from the TOML's
/// lines, not through fsid.
struct House {
    schedule: Vec<f64>,
    zones: Vec<(String, f64, bool)>,
    convective: f64,
}

fn house() -> House {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/datasets/house.toml"))
        .unwrap();
    let value = |line: &str| line.split('=').nth(1).unwrap().trim().to_string();
    let mut schedule = Vec::new();
    let mut zones: Vec<(String, f64, bool)> = Vec::new();
    let mut convective = f64::NAN;
    for line in text.lines().map(str::trim) {
        if line.starts_with("watts_per_m2") {
            let list = value(line);
            schedule = list
                .trim_matches(|c| c == '[' || c == ']')
                .split(',')
                .map(|v| v.trim().parse().unwrap())
                .collect();
        } else if line.starts_with("gains_convective") {
            convective = value(line).parse().unwrap();
        } else if line == "[[zones]]" {
            zones.push((String::new(), 0.0, false));
        } else if let Some(z) = zones.last_mut() {
            if line.starts_with("name") {
                z.0 = value(line).trim_matches('"').to_string();
            } else if line.starts_with("floor_area") {
                z.1 = value(line).parse().unwrap();
            } else if line.starts_with("gains") {
                z.2 = true;
            }
        }
    }
    assert_eq!(schedule.len(), 24);
    House {
        schedule,
        zones,
        convective,
    }
}

fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let cov: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let va: f64 = a.iter().map(|x| (x - ma).powi(2)).sum();
    let vb: f64 = b.iter().map(|y| (y - mb).powi(2)).sum();
    cov / (va * vb).sqrt()
}

fn spread(v: &[f64]) -> f64 {
    let max = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min = v.iter().copied().fold(f64::INFINITY, f64::min);
    max - min
}

fn json(path: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Four weeks of the built-in house, hourly, fitted as TiTm with a daily
/// profile: in three rooms with the residential schedule the learned profile
/// follows the schedule. The thresholds: the best a constant and two daily
/// harmonics can do is a correlation of 0.91 with the hourly steps of the
/// schedule (its least-squares projection), so 0.6 asks for two thirds of
/// it; the peak to peak must lie between 0.8 of the convective part (what
/// enters the air at once: `gains_convective` of it) and 1.5 of the whole
/// (the radiative part reaches the air through the surfaces, damped).
#[test]
fn a_daily_profile_recovers_the_houses_schedule() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    succeed(
        &["-q", "excite", "--days", "28", "--seed", "3", "-o", "h.csv"],
        d,
    );
    let zones = ["living", "kitchen", "bed1"];
    let mut fit = vec![
        "-q",
        "fit",
        "h.csv",
        "--structure",
        "TiTm",
        "--gains",
        "daily",
    ];
    for z in zones {
        fit.extend(["--zone", z]);
    }
    fit.extend(["-o", "m.json"]);
    succeed(&fit, d);
    let m = json(&d.join("m.json"));
    assert_eq!(m["format"], 4);
    assert_eq!(m["gains"]["profile"], "daily");
    assert_eq!(m["gains"]["calendar"]["origin"], "year_start");
    let house = house();
    for zone in zones {
        let (_, area, scheduled) = house.zones.iter().find(|z| z.0 == zone).unwrap();
        assert!(scheduled, "{zone}");
        let truth: Vec<f64> = house.schedule.iter().map(|w| w * area).collect();
        let learned: Vec<f64> = m["zones"][zone]["gains_profile"]["hourly"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert_eq!(learned.len(), 24);
        let r = correlation(&learned, &truth);
        assert!(r >= 0.6, "{zone}: correlation {r:.3}");
        let (got, all) = (spread(&learned), spread(&truth));
        assert!(
            (0.8 * house.convective * all..=1.5 * all).contains(&got),
            "{zone}: peak to peak {got:.0} W, the schedule's {all:.0} W"
        );
    }
}

/// A fleet house with its measured gains (`Qg_house`): the model takes them
/// as an input and deploy-mpc forecasts them, from the file given (whose
/// values the record then shows at every step) or, without one, from the
/// fitted regression of the column on the daily signals, which follows the
/// house's hourly schedule (the truth in the data) at better than 0.85 (a
/// constant and two harmonics reach 0.91 on the schedule's steps). A file
/// that stops before the run's end is refused with one line, before the loop.
#[test]
fn measured_gains_are_forecast_from_a_file_or_their_profile() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    succeed(
        &[
            "-q", "fleet", "excite", "1", "--seed", "1", "--days", "6", "--out", "f",
        ],
        d,
    );
    let data = d.join("f/house_0001.csv");
    succeed(
        &[
            "-q",
            "fit",
            "f/house_0001.csv",
            "--structure",
            "TiTe",
            "--starts",
            "2",
            "-o",
            "q.json",
        ],
        d,
    );
    let run = [
        "-q",
        "deploy-mpc",
        "q.json",
        "--building",
        "f/house_0001.toml",
        "--start",
        "01-09",
        "--days",
        "2",
    ];
    succeed(&[&run[..], &["--out", "profile"]].concat(), d);
    let (header, rows) = common::csv(&d.join("profile/closed_loop.csv"));
    let (_, truth_rows) = common::csv(&data);
    let col = |h: &[String], name: &str| h.iter().position(|c| c == name).unwrap();
    let (qg, t) = (col(&header, "Qg_house"), col(&header, "time"));
    // The truth: the data's Qg_house at the same time of day.
    let (data_header, _) = common::csv(&data);
    let (dq, dt) = (col(&data_header, "Qg_house"), col(&data_header, "time"));
    let truth_at = |time: f64| {
        truth_rows
            .iter()
            .find(|r| (r[dt] - time).rem_euclid(86_400.0) < 1.0)
            .map(|r| r[dq])
            .unwrap()
    };
    let steps: Vec<&Vec<f64>> = rows.iter().filter(|r| r[qg].is_finite()).collect();
    let forecast: Vec<f64> = steps.iter().map(|r| r[qg]).collect();
    let truth: Vec<f64> = steps.iter().map(|r| truth_at(r[t])).collect();
    let r = correlation(&forecast, &truth);
    assert!(
        r > 0.85,
        "the profile's forecast against the schedule: {r:.3}"
    );

    // The measured gains written out as a file cover the run: the record shows them.
    let mut file = String::from("time,Qg_house\n");
    for r in &truth_rows {
        file.push_str(&format!("{},{}\n", r[dt] + 86_400.0, r[dq]));
    }
    std::fs::write(d.join("gains.csv"), &file).unwrap();
    succeed(
        &[&run[..], &["--gains", "gains.csv", "--out", "file"]].concat(),
        d,
    );
    let (header, rows) = common::csv(&d.join("file/closed_loop.csv"));
    let (qg, t) = (col(&header, "Qg_house"), col(&header, "time"));
    // The MPC's steps, on the hour: what it planned with.
    let mut checked = 0;
    for r in rows
        .iter()
        .filter(|r| r[qg].is_finite() && r[t].rem_euclid(3600.0) == 0.0)
    {
        let want = truth_rows
            .iter()
            .find(|x| (x[dt] + 86_400.0 - r[t]).abs() < 1.0)
            .map(|x| x[dq]);
        if let Some(want) = want {
            assert!(
                (r[qg] - want).abs() < 1e-6 * want.abs().max(1.0),
                "{} s",
                r[t]
            );
            checked += 1;
        }
    }
    assert!(checked >= 47, "{checked} steps compared");

    // A file that ends inside the run: one line naming it, nothing written.
    let mut short = String::from("time,Qg_house\n");
    for r in truth_rows.iter().filter(|r| r[dt] < 9.0 * 86_400.0) {
        short.push_str(&format!("{},{}\n", r[dt] + 86_400.0, r[dq]));
    }
    std::fs::write(d.join("short.csv"), short).unwrap();
    let out = fsid(
        &[&run[..], &["--gains", "short.csv", "--out", "short"]].concat(),
        d,
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("short.csv") && err.contains("cover"), "{err}");
    assert!(!d.join("short").exists());
}
