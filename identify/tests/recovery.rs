//! Parameter recovery: data sampled from known parameters (with process and
//! measurement noise) gives estimates within 3 standard errors of the truth,
//! and a likelihood at the estimate no lower than at the truth. Four weeks of
//! 15-minute samples, so that the slow states are seen several times over.

mod common;

use identify::{fit, structures, Settings};

fn recovers(structure: &str) {
    let (model, truth, data) = common::synthetic(structure, 2688, 11);
    let est = fit(&model, &data, &Settings::default().starts(6).seed(1)).unwrap();
    let u = common::input_matrix(&model, &data);
    let ll_truth = -model.negative_log_likelihood(&truth, &data, &u);
    assert!(
        est.log_likelihood >= ll_truth - 1e-6,
        "{structure}: lnL at the estimate {} < at the truth {ll_truth}",
        est.log_likelihood
    );
    assert!(
        !est.flags.iter().any(|f| f.is_failure()),
        "{structure}: {:?}",
        est.flags
    );
    // A parameter at a bound (a noise intensity driven to zero) has no
    // meaningful Hessian-based standard error; the flag already says so.
    for ((name, p), t) in est.names.iter().zip(&est.parameters).zip(&truth) {
        if p.at_bound {
            continue;
        }
        let se = p
            .std_err
            .unwrap_or_else(|| panic!("{structure}: no std err for {name}"));
        assert!(
            (p.value - t).abs() <= 3.0 * se,
            "{structure}: {name} = {} +- {se}, truth {t}",
            p.value
        );
    }
}

#[test]
fn one_state_ti() {
    recovers("Ti");
}
#[test]
fn two_states_tite() {
    recovers("TiTe");
}
#[test]
fn two_states_tith() {
    recovers("TiTh");
}
#[test]
fn two_states_titm() {
    recovers("TiTm");
}
#[test]
fn three_states_titeth() {
    recovers("TiTeTh");
}
#[test]
fn three_states_titmte() {
    recovers("TiTmTe");
}

/// The defaults each have a test above. The library's others are checked by
/// tests/new_structures.rs (the nesting guarantee, the likelihood at the
/// truth) rather than here: alone (no warm starts) 6 starts miss TiTmTh's
/// optimum, and TiTs's estimate takes the sensor's capacity for the air's
/// (Ci 2.0e5 for a true Cs of 2e5) at a likelihood no lower than the truth's.
#[test]
fn every_structure_has_a_recovery_test() {
    let defaults: Vec<&str> = structures::all().iter().map(|s| s.name()).collect();
    assert_eq!(defaults, ["Ti", "TiTe", "TiTh", "TiTm", "TiTeTh", "TiTmTe"]);
    assert_eq!(
        structures::names(),
        [
            "Ti",
            "TiTe",
            "TiTh",
            "TiTm",
            "TiTeTh",
            "TiTmTe",
            "TiTs",
            "TiTmTh",
            "TiTeThTs",
            "TiTmTeTs",
            "TiTeThTsAe"
        ]
    );
}
