//! Real buildings from `tests/data/measured`: the Dutch house of Leprince
//! et al. (2022) and the IEA Annex 58 twin house N2.

mod common;

use identify::diagnostics::ljung_box;
use identify::scales::Scales;
use identify::structures::{self, Heating, Options};
use identify::{fit, Settings, ZoneData, ZoneModel};

/// `blg_1.csv`: `;`-separated `index;t;Ps;Ta;yTi;Thm`, 15-minute samples, solar in kW/m2.
fn dutch_house() -> ZoneData {
    let path = common::third_party("measured/dutch_house_blg1/blg_1.csv");
    let text = std::fs::read_to_string(&path).unwrap();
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

#[test]
fn dutch_house_likelihood_rises_and_residuals_whiten_from_ti_to_titeth() {
    let data = dutch_house();
    let options = Options {
        heating: Heating::Medium,
        envelope_aperture: false,
    };
    let mut last: Option<(f64, f64)> = None;
    for name in ["Ti", "TiTe", "TiTeTh"] {
        let model = ZoneModel::new(
            structures::by_name(name).unwrap(),
            options,
            &Scales::from_data(&data),
        );
        let est = fit(&model, &data, &Settings::default()).unwrap();
        let run = model.filter_run(&est.theta, &data).unwrap();
        let standardized: Vec<f64> = run
            .innovations
            .iter()
            .zip(run.variances.iter())
            .map(|(e, s)| e / s.sqrt())
            .collect();
        let q = ljung_box(&standardized, 24);
        if let Some((ll, q_prev)) = last {
            assert!(
                est.log_likelihood > ll + 10.0,
                "{name}: lnL {} not above {ll}",
                est.log_likelihood
            );
            assert!(q < q_prev, "{name}: Ljung-Box {q} not below {q_prev}");
        }
        last = Some((est.log_likelihood, q));
    }
}

/// Twin house N2, living room, the pseudo-random (ROLBS) heating of days 15 to 28.
fn twin_house_living_room() -> ZoneData {
    let rows = common::modelica_table(&common::third_party(
        "measured/twinhouse_n2_exp1/validationdataN2Exp1.txt",
    ));
    let t0 = rows[0][0];
    let window: Vec<&Vec<f64>> = rows
        .iter()
        .filter(|r| r[0] >= t0 + 14.0 * 86_400.0 && r[0] < t0 + 28.0 * 86_400.0)
        .collect();
    // 1-based file columns (ValidationDataN2Exp1.columns.tsv): 6 living room air at 125 cm,
    // 20 living room heating power, 36 ambient, 37 global horizontal irradiance.
    let col = |c: usize| -> Vec<f64> { window.iter().map(|r| r[c - 1]).collect() };
    ZoneData {
        ts: 600.0,
        y: col(6),
        inputs: vec![
            ("Ta".into(), col(36)),
            ("Isol".into(), col(37)),
            ("Q".into(), col(20)),
        ],
    }
}

#[test]
fn twin_house_every_structure_fits_without_failing() {
    let data = twin_house_living_room();
    assert_eq!(data.len(), 14 * 144);
    for s in structures::all() {
        let model = ZoneModel::new(s, Options::default(), &Scales::from_data(&data));
        let est = fit(&model, &data, &Settings::default()).unwrap();
        let failed: Vec<_> = est.flags.iter().filter(|f| f.is_failure()).collect();
        assert!(failed.is_empty(), "{}: {failed:?}", s.name());
        assert!(est.log_likelihood.is_finite());
    }
}
