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
            ["time", "Ta", "Isol", "T_house", "Q_house", "Ttrue_house"]
        );
        assert_eq!(rows.len(), 2 * 48);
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

#[test]
fn a_bad_count_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    for bad in ["0", "x", "-1"] {
        let out = fsid(&["fleet", "excite", bad, "--out", "f"], dir.path());
        assert_eq!(out.status.code(), Some(2), "{bad}");
    }
    assert!(!dir.path().join("f").exists());
}
