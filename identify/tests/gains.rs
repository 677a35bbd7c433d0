//! A learned gains profile on data with no unmeasured heat: data sampled from
//! a known TiTm model (process and measurement noise, no gains) and fitted
//! with a daily profile. The truth of every coefficient is zero: each estimate
//! within 3 standard errors of it, so the hourly profile is flat within its
//! standard errors, and the RC parameters are still recovered.

mod common;

use identify::gains::{parameter, Calendar, GainsSpec, Profile};
use identify::scales::Scales;
use identify::structures::{self, Options};
use identify::{fit, Settings, ZoneModel};

#[test]
fn a_profile_of_data_without_gains_is_flat_within_its_standard_errors() {
    let (_, truth, mut data) = common::synthetic("TiTm", 2688, 11);
    let spec = GainsSpec::new(Profile::Daily, Calendar::default()).unwrap();
    for b in &spec.basis {
        let v = (0..data.len())
            .map(|k| spec.value(b, k as f64 * data.ts))
            .collect();
        data.inputs.push((b.clone(), v));
    }
    let s = structures::by_name("TiTm").unwrap();
    let model = ZoneModel::with_gains(
        s,
        Options::default(),
        &[],
        &spec.basis,
        &Scales::from_data(&data),
    );
    let est = fit(&model, &data, &Settings::default().starts(4).seed(1)).unwrap();
    let mut seen = 0;
    for (name, p) in est.names.iter().zip(&est.parameters) {
        if spec.basis.iter().any(|b| parameter(b) == *name) {
            let se = p.std_err.unwrap_or_else(|| panic!("no std err for {name}"));
            assert!(
                p.value.abs() <= 3.0 * se,
                "{name} = {} +- {se}, truth 0",
                p.value
            );
            seen += 1;
        }
    }
    assert_eq!(seen, spec.basis.len());
    // The network's parameters are still those that made the data.
    let plain = ZoneModel::new(s, Options::default(), &Scales::from_data(&data));
    for (name, t) in plain.names().iter().zip(&truth) {
        if !["Ria", "Rim", "Ci", "Cm", "Aw"].contains(&name.as_str()) {
            continue;
        }
        let i = est.names.iter().position(|n| n == name).unwrap();
        let p = &est.parameters[i];
        let se = p.std_err.unwrap();
        assert!(
            (p.value - t).abs() <= 3.0 * se,
            "{name} = {} +- {se}, truth {t}",
            p.value
        );
    }
}
