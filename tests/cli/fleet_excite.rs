//! `fsid fleet excite`: a synthetic fleet whose truth matches its buildings
//! (the UA that `fsid emulator info` computes from each written building
//! file), reproducible by seed, house by house.

use crate::common;

use common::{fsid, succeed};
use serde_json::Value;

fn truth(dir: &std::path::Path) -> Vec<Value> {
    serde_json::from_str(&std::fs::read_to_string(dir.join("fleet_truth.json")).unwrap()).unwrap()
}

#[test]
fn a_fleet_holds_its_houses_data_buildings_and_truth() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let run = [
        "-q", "fleet", "excite", "4", "--seed", "3", "--days", "2", "--step", "1800",
    ];
    succeed(&[&run[..], &["--out", "a"]].concat(), d);
    let houses = truth(&d.join("a"));
    assert_eq!(houses.len(), 4);
    for h in &houses {
        let name = h["building"].as_str().unwrap();
        let building = d.join("a").join(format!("{name}.toml"));
        let info = succeed(
            &["emulator", "info", "--building", building.to_str().unwrap()],
            d,
        );
        let ua = h["ua"].as_f64().unwrap();
        assert!(info.contains(&format!("UA {ua:.1} W/K")), "{info} vs {ua}");
        let parts = h["ua_ambient"].as_f64().unwrap() + h["ua_ground"].as_f64().unwrap();
        assert!((parts - ua).abs() < 1e-9 * ua);
        assert!(h["ua_air"].as_f64().unwrap() < h["ua_ambient"].as_f64().unwrap());
        let (header, rows) = common::csv(&d.join("a").join(format!("{name}.csv")));
        assert_eq!(
            header,
            [
                "time",
                "Ta",
                "Isol",
                "T_house",
                "Q_house",
                "Ttrue_house",
                "Qg_house"
            ]
        );
        assert_eq!(rows.len(), 2 * 48);
        assert_eq!(
            rows[0][0],
            7.0 * 86_400.0,
            "the data begin on day 8, settled before"
        );
        // The residential schedule: 1 to 5 W/m2 of floor, by hour.
        let area = h["floor_area"].as_f64().unwrap();
        let gains: Vec<f64> = rows.iter().map(|r| r[6] / area).collect();
        assert!(
            gains.iter().all(|g| (0.999..=5.001).contains(g)),
            "{gains:?}"
        );
        assert!((gains[0] - 1.0).abs() < 1e-3 && (gains[36] - 5.0).abs() < 1e-3);
        let q: Vec<f64> = rows.iter().map(|r| r[4]).collect();
        let power = h["heater_power"].as_f64().unwrap();
        assert!(q.iter().all(|&q| (0.0..=power + 1e-6).contains(&q)));
        assert!(q.iter().any(|&q| q > 0.0), "{name}: the heater runs");
        let each: Value = serde_json::from_str(
            &std::fs::read_to_string(d.join("a").join(format!("{name}.truth.json"))).unwrap(),
        )
        .unwrap();
        assert_eq!(&each, h);
    }
    let uas: Vec<f64> = houses.iter().map(|h| h["ua"].as_f64().unwrap()).collect();
    assert!(
        uas.windows(2).all(|w| w[0] != w[1]),
        "different houses: {uas:?}"
    );

    // The same seed again: the same houses, and house 2 of a fleet of 2 is house 2 of 4.
    succeed(&[&run[..], &["--out", "b"]].concat(), d);
    let again = std::fs::read(d.join("b/house_0003.csv")).unwrap();
    assert_eq!(std::fs::read(d.join("a/house_0003.csv")).unwrap(), again);
    let two = [
        "-q", "fleet", "excite", "2", "--seed", "3", "--days", "2", "--step", "1800", "--out", "c",
    ];
    succeed(&two, d);
    assert_eq!(truth(&d.join("c"))[1], houses[1]);
    succeed(
        &[
            &run[..3],
            &[
                "4", "--seed", "4", "--days", "2", "--step", "1800", "--out", "e",
            ],
        ]
        .concat(),
        d,
    );
    assert_ne!(
        truth(&d.join("e"))[0]["ua"],
        houses[0]["ua"],
        "another seed, other houses"
    );
}

/// Each house fitted as TiTe: its `1/(Rie+Rea)` over the truth's loss to the
/// outside air, the median of three.
fn median_identified_over_true(dir: &std::path::Path, extra: &[&str]) -> f64 {
    let mut ratios: Vec<f64> = truth(&dir.join("f"))
        .iter()
        .map(|h| {
            let name = h["building"].as_str().unwrap();
            let data = format!("f/{name}.csv");
            let model = format!("{name}.json");
            let fit = [
                "-q",
                "fit",
                &data,
                "--zone",
                "house",
                "--structure",
                "TiTe",
                "--starts",
                "2",
                "-o",
                &model,
            ];
            succeed(&[&fit[..], extra].concat(), dir);
            let m: Value =
                serde_json::from_str(&std::fs::read_to_string(dir.join(&model)).unwrap()).unwrap();
            let p = &m["zones"]["house"]["attempts"][0]["parameters"];
            let ua =
                1.0 / (p["Rie"]["value"].as_f64().unwrap() + p["Rea"]["value"].as_f64().unwrap());
            ua / h["ua_ambient"].as_f64().unwrap()
        })
        .collect();
    ratios.sort_by(f64::total_cmp);
    ratios[ratios.len() / 2]
}

/// TiTe identifies the house's loss to the outside air from the fleet's two
/// weeks: the median of three houses within 5 % of the truth. The band: over
/// the 20 houses of docs/benchmarks/2026-12-16.md ("A synthetic fleet") the median is 0.99
/// and single houses range 0.94 to 1.09 (the slab's loss to the 10 degC
/// ground and the façades' sun, which TiTe has no inputs for); these three
/// are 0.97 to 1.01. With the internal gains hidden from the fit (as before
/// `Qg_house` was written) the median falls to 0.93, below the band: the
/// fit reads the unmeasured gains as a smaller loss.
#[test]
fn tite_identifies_the_true_loss_to_the_outside_air() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    succeed(
        &["-q", "fleet", "excite", "3", "--seed", "1", "--out", "f"],
        d,
    );
    let known = median_identified_over_true(d, &[]);
    assert!((0.95..=1.05).contains(&known), "with Qg_house: {known}");
    let hidden = median_identified_over_true(d, &["--rename", "Qg_house=gains_house"]);
    assert!(hidden < 0.95, "gains hidden: {hidden}");
}

#[test]
fn a_bad_count_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    for bad in ["0", "x", "-1"] {
        let out = fsid(&["fleet", "excite", bad, "--out", "f"], dir.path());
        assert_eq!(out.status.code(), Some(2), "{bad}");
    }
    assert!(!dir.path().join("f").exists());
}
