//! The fit pipeline as a library call (`building::fit_building`), model.json
//! through `controller_model`, and the fleet fit: data sampled from a known
//! TiTe zone; the cross-validated choice is the true structure, the
//! single-threaded fit of a fleet gives the same model to the last bit, a bad
//! building is an error row and the rest are fitted.

mod common;

use identify::building::{fit_building, BuildingData, FitError, FitOptions, Silent, Windows};
use identify::controller_model::ControllerModel;
use identify::fleet::{self, Loaded};

/// A building with one zone `living` sampled from the true TiTe model.
fn house(seed: u64) -> BuildingData {
    let n = 1344;
    let (_, _, zone) = common::synthetic("TiTe", n, seed);
    let time = (0..n).map(|k| k as f64 * common::TS).collect();
    let mut columns = vec![("T_living".to_string(), zone.y.clone())];
    for (name, v) in &zone.inputs {
        let name = if name == "Q" { "Q_living" } else { name };
        columns.push((name.to_string(), v.clone()));
    }
    BuildingData::new(time, columns).unwrap()
}

fn options() -> FitOptions {
    FitOptions::default()
        .structures(vec!["Ti".into(), "TiTe".into(), "TiTeTh".into()])
        .starts(4)
}

#[test]
fn cross_validation_chooses_the_true_structure_and_the_json_reads_back() {
    let data = house(3);
    let windows = Windows::halves(data.time.len());
    let fitted = fit_building(&data, common::TS, &windows, &options(), &Silent).unwrap();
    let zone = &fitted.model.zones["living"];
    assert_eq!(zone.chosen, "TiTe");
    assert_eq!(zone.attempts.len(), 3);
    let agg = fitted.model.aggregate.as_ref().unwrap();
    assert_eq!(agg.n_states, 2);
    assert_eq!(agg.discrete.ts, common::TS);
    let text = fitted.model.to_json();
    let back = ControllerModel::from_json(&text).unwrap();
    // serde_json parses a float to within an ulp (no `float_roundtrip`).
    close(&json(&back), &json(&fitted.model), "");
    // A single-threaded fit (as in a fleet) gives the same model.
    let serial = fit_building(
        &data,
        common::TS,
        &windows,
        &options().parallel(false),
        &Silent,
    )
    .unwrap();
    let strip = |m: &ControllerModel| {
        let mut v: serde_json::Value = serde_json::from_str(&m.to_json()).unwrap();
        for a in v["zones"]["living"]["attempts"].as_array_mut().unwrap() {
            a["seconds"] = serde_json::Value::Null;
        }
        v
    };
    assert_eq!(strip(&serial.model), strip(&fitted.model));
}

fn json(m: &ControllerModel) -> serde_json::Value {
    serde_json::from_str(&m.to_json()).unwrap()
}

/// The same JSON, numbers within 1e-15 relative.
fn close(a: &serde_json::Value, b: &serde_json::Value, at: &str) {
    use serde_json::Value::*;
    match (a, b) {
        (Number(x), Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!(
                (x - y).abs() <= 1e-15 * x.abs().max(y.abs()),
                "{at}: {x} != {y}"
            );
        }
        (Array(x), Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}");
            for (i, (x, y)) in x.iter().zip(y).enumerate() {
                close(x, y, &format!("{at}[{i}]"));
            }
        }
        (Object(x), Object(y)) => {
            assert_eq!(
                x.keys().collect::<Vec<_>>(),
                y.keys().collect::<Vec<_>>(),
                "{at}"
            );
            for (k, v) in x {
                close(v, &y[k], &format!("{at}.{k}"));
            }
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

#[test]
fn a_damaged_model_is_refused_with_a_line() {
    let data = house(4);
    let fitted = fit_building(
        &data,
        common::TS,
        &Windows::halves(data.time.len()),
        &options().structures(vec!["Ti".into()]),
        &Silent,
    )
    .unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&fitted.model.to_json()).unwrap();
    let newer = identify::controller_model::FORMAT + 1;
    v["format"] = newer.into();
    let e = ControllerModel::from_json(&v.to_string()).unwrap_err();
    assert!(e.to_string().contains(&format!("format {newer}")), "{e}");
    v["format"] = 2.into();
    v["aggregate"]["p0"] = serde_json::json!([[-1.0]]);
    let e = ControllerModel::from_json(&v.to_string()).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("aggregate: p0 is not positive semidefinite"),
        "{e}"
    );
    let e = ControllerModel::from_json("{}").unwrap_err();
    assert!(e.to_string().starts_with("not an fsid model file"), "{e}");
}

#[test]
fn time_going_backwards_names_the_row() {
    let e = BuildingData::new(vec![0.0, 900.0, 800.0], vec![]).unwrap_err();
    assert_eq!(
        e,
        FitError::Data(
            "column `time`, row 3: time 800 does not come after the previous row's 900; rows must be in time order".into()
        )
    );
    let e = BuildingData::new(vec![0.0, 1.0], vec![("Ta".into(), vec![1.0])]).unwrap_err();
    assert!(e.to_string().contains("column `Ta` has 1 rows"), "{e}");
}

#[test]
fn a_fleet_fits_every_good_building_and_reports_the_bad_one() {
    let names: Vec<String> = ["a", "broken", "b"].map(String::from).to_vec();
    let load = |name: &str| -> Result<Loaded<BuildingData>, String> {
        let mut data = house(if name == "a" { 5 } else { 6 });
        if name == "broken" {
            data.columns.retain(|(n, _)| n != "Q_living");
        }
        let windows = Windows::halves(data.time.len());
        Ok(Loaded {
            source: name.to_string(),
            data,
            ts: common::TS,
            windows,
        })
    };
    let results = fleet::fit_fleet(&names, load, &options(), &Silent);
    let rows: Vec<fleet::Row> = results.iter().flat_map(fleet::rows).collect();
    assert_eq!(rows.len(), 3);
    assert_eq!(rows[1].building, "broken");
    assert_eq!(rows[1].zone, "");
    assert!(
        rows[1]
            .error
            .starts_with("broken: zone `living` has no heating column"),
        "{}",
        rows[1].error
    );
    for r in [&rows[0], &rows[2]] {
        assert_eq!(r.error, "");
        assert_eq!(r.zone, "living");
        assert_eq!(r.structure, "TiTe");
        assert!(r.ncpbes.is_finite() && r.ncpbes >= 0.0);
        let rea = r.parameters.iter().find(|(n, _, _)| n == "Rea").unwrap();
        // Within four standard errors of the truth.
        assert!(
            (rea.1 - common::truth("Rea")).abs() < 4.0 * rea.2,
            "{rea:?}"
        );
    }
    let names = fleet::parameter_names(&rows);
    assert!(names.contains(&"Ci".to_string()) && names.contains(&"Rea".to_string()));
}

/// Every option out of its range is refused by field, before any fit:
/// counts that would outgrow memory, non-finite and absurd numbers.
#[test]
fn fit_options_are_validated_by_field() {
    use identify::building::FitOptions;
    let field = |o: FitOptions| o.validate().unwrap_err().field;
    assert_eq!(field(FitOptions::default().starts(0)), "starts");
    assert_eq!(field(FitOptions::default().starts(1_000_000_000)), "starts");
    assert_eq!(field(FitOptions::default().x0_sigma(1e308)), "x0_sigma");
    assert_eq!(field(FitOptions::default().x0_sigma(f64::NAN)), "x0_sigma");
    assert_eq!(field(FitOptions::default().alpha(1.0)), "alpha");
    assert_eq!(
        field(FitOptions::default().structures(vec!["TiXx".into()])),
        "structures"
    );
    assert!(FitOptions::default().validate().is_ok());
    // The setter keeps what it is given: no silent clamp.
    assert_eq!(identify::Settings::default().starts(0).starts, 0);
    let e = FitOptions::default().starts(0).validate().unwrap_err();
    assert_eq!(
        e.named("--starts"),
        "--starts 0: expected 1 to 10000 starts"
    );
}
