//! The reference studies' structures (TiTs, TiTmTh, TiTeThTs, TiTmTeTs,
//! TiTeThTsAe) in the nesting-ordered fit: on data from TiTeThTs, every one
//! reaches at least the likelihood of each structure it nests (the sensor and
//! `Ae` embeddings), and the truth's structure is no worse than at its truth.

mod common;

use identify::estimate::Flag;
use identify::scales::Scales;
use identify::structures::{self, Options};
use identify::{nesting, Settings, ZoneModel};

#[test]
fn the_new_structures_keep_the_nesting_guarantee() {
    let (truth_model, truth, data) = common::synthetic("TiTeThTs", 1344, 21);
    let scales = Scales::from_data(&data);
    let names = [
        "Ti",
        "TiTs",
        "TiTh",
        "TiTeTh",
        "TiTmTh",
        "TiTeThTs",
        "TiTeThTsAe",
    ];
    let models: Vec<ZoneModel> = names
        .iter()
        .map(|n| ZoneModel::new(structures::by_name(n).unwrap(), Options::default(), &scales))
        .collect();
    let results = nesting::fit_nested(&models, &data, &Settings::default().seed(3));
    let est: Vec<_> = results.into_iter().map(|r| r.unwrap()).collect();
    for (i, e) in est.iter().enumerate() {
        assert!(
            !e.flags
                .iter()
                .any(|f| matches!(f, Flag::BelowNested { .. })),
            "{}: {:?}",
            names[i],
            e.flags
        );
        for (j, small) in est.iter().enumerate() {
            if nesting::nests(&models[i], &models[j]) {
                assert!(
                    e.log_likelihood >= small.log_likelihood - nesting::TOLERANCE,
                    "{} {} below nested {} {}",
                    names[i],
                    e.log_likelihood,
                    names[j],
                    small.log_likelihood
                );
            }
        }
    }
    assert!(
        nesting::nests(&models[6], &models[5]),
        "Ae nests by parameters"
    );
    assert!(
        nesting::nests(&models[5], &models[3]),
        "the sensor over TiTeTh"
    );
    let u = common::input_matrix(&truth_model, &data);
    let at_truth = -truth_model.negative_log_likelihood(&truth, &data, &u);
    assert!(
        est[5].log_likelihood >= at_truth - 1e-3,
        "TiTeThTs {} below its truth {at_truth}",
        est[5].log_likelihood
    );
}
