//! The project's measured houses as the real-data tests read them: blg_1 of
//! Leprince et al. (2022) with `Thm` a heating signal of unknown gain, and
//! the six rooms of the IEA Annex 58 twin house N2 over its pseudo-random
//! heating (days 15 to 28).
#![allow(dead_code)]

use identify::structures::{Heating, Options};
use identify::ZoneData;

use super::{modelica_table, third_party};

/// `blg_1.csv`: `;`-separated `index;t;Ps;Ta;yTi;Thm`, 15-minute samples,
/// solar in kW/m2 (scaled to W/m2), the boiler's column as `Thm`.
pub fn dutch_house() -> ZoneData {
    let text = std::fs::read_to_string(third_party("measured/dutch_house_blg1/blg_1.csv")).unwrap();
    let rows: Vec<Vec<&str>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(';').collect())
        .collect();
    let col = |i: usize, scale: f64| -> Vec<f64> {
        rows.iter()
            .map(|r| r[i].parse::<f64>().unwrap() * scale)
            .collect()
    };
    ZoneData {
        ts: 900.0,
        y: col(4, 1.0),
        inputs: vec![
            ("Isol".into(), col(2, 1000.0)),
            ("Ta".into(), col(3, 1.0)),
            ("Thm".into(), col(5, 1.0)),
        ],
    }
}

/// blg_1 with `Thm` as the heating signal `U` of unknown gain (Leprince et
/// al.'s mapping).
pub fn dutch_house_gain() -> ZoneData {
    let mut data = dutch_house();
    for (name, _) in data.inputs.iter_mut() {
        if name == "Thm" {
            *name = "U".into();
        }
    }
    data
}

/// blg_1's options: a heating signal of unknown gain.
pub const GAIN: Options = Options {
    heating: Heating::Gain,
    envelope_aperture: false,
    internal_gains: false,
};

/// The N2 rooms: (name, air temperature column, heating power column), 1-based
/// as in ValidationDataN2Exp1.columns.tsv (and scripts/twinhouse_csv.py).
pub const TWIN_ZONES: [(&str, usize, usize); 6] = [
    ("living", 6, 20),
    ("bath", 9, 21),
    ("child", 10, 22),
    ("kitchen", 11, 23),
    ("doorway", 12, 25),
    ("bedroom", 13, 26),
];

/// One N2 room over the pseudo-random (ROLBS) heating of days 15 to 28.
pub fn twin_house_zone(zone: (&str, usize, usize)) -> ZoneData {
    let rows = modelica_table(&third_party(
        "measured/twinhouse_n2_exp1/validationdataN2Exp1.txt",
    ));
    let t0 = rows[0][0];
    let window: Vec<&Vec<f64>> = rows
        .iter()
        .filter(|r| r[0] >= t0 + 14.0 * 86_400.0 && r[0] < t0 + 28.0 * 86_400.0)
        .collect();
    let col = |c: usize| -> Vec<f64> { window.iter().map(|r| r[c - 1]).collect() };
    ZoneData {
        ts: 600.0,
        y: col(zone.1),
        inputs: vec![
            ("Ta".into(), col(36)),
            ("Isol".into(), col(37)),
            ("Q".into(), col(zone.2)),
        ],
    }
}

/// blg_1 and the six N2 rooms, each with its name and options.
pub fn all() -> Vec<(String, ZoneData, Options)> {
    let mut out = vec![("blg_1".to_string(), dutch_house_gain(), GAIN)];
    for zone in TWIN_ZONES {
        out.push((
            zone.0.to_string(),
            twin_house_zone(zone),
            Options::default(),
        ));
    }
    out
}
