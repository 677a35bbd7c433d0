//! Real buildings from `tests/data/measured`: the Dutch house of Leprince
//! et al. (2022) and the IEA Annex 58 twin house N2.

mod common;

use common::houses::{dutch_house, dutch_house_gain, twin_house_zone, GAIN, TWIN_ZONES};

use identify::diagnostics::{cumulated_periodogram, ljung_box};
use identify::estimate::Flag;
use identify::scales::Scales;
use identify::structures::{self, Heating, Options};
use identify::{fit, nesting, selection, Estimate, Settings, ZoneData, ZoneModel};

#[test]
fn dutch_house_likelihood_rises_and_residuals_whiten_from_ti_to_titeth() {
    let data = dutch_house();
    let options = Options {
        heating: Heating::Medium,
        envelope_aperture: false,
        internal_gains: false,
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

#[test]
fn twin_house_every_structure_fits_without_failing() {
    // The living room, the first of TWIN_ZONES.
    let data = twin_house_zone(TWIN_ZONES[0]);
    assert_eq!(data.len(), 14 * 144);
    for s in structures::all() {
        let model = ZoneModel::new(s, Options::default(), &Scales::from_data(&data));
        let est = fit(&model, &data, &Settings::default()).unwrap();
        let failed: Vec<_> = est.flags.iter().filter(|f| f.is_failure()).collect();
        assert!(failed.is_empty(), "{}: {failed:?}", s.name());
        // A singular Hessian (TiTh's here: its heater node) is no failure, but
        // it must say which parameter the data leave undetermined.
        if est.flags.contains(&Flag::SingularHessian) {
            assert!(
                est.flags
                    .iter()
                    .any(|f| matches!(f, Flag::Unidentifiable { .. })),
                "{}: {:?}",
                s.name(),
                est.flags
            );
        }
        assert!(est.log_likelihood.is_finite());
    }
}

/// The six built-in structures of one zone, fitted in nesting order.
fn nested_fits(data: &ZoneData, options: Options, starts: usize) -> Vec<(ZoneModel, Estimate)> {
    let scales = Scales::from_data(data);
    let models: Vec<ZoneModel> = structures::all()
        .into_iter()
        .map(|s| ZoneModel::new(s, options, &scales))
        .collect();
    let estimates = nesting::fit_nested(&models, data, &Settings::default().starts(starts));
    models
        .into_iter()
        .zip(estimates.into_iter().map(Result::unwrap))
        .collect()
}

/// Every nesting pair holds with the default starts and nothing is flagged,
/// and four times the starts find no optimum more than 0.01 above the
/// default's (the rule, for every structure). Returns how many of
/// the structures the default brought to the best-known optimum.
fn check_nesting_guarantee(place: &str, data: &ZoneData, options: Options) -> usize {
    let default = nested_fits(data, options, Settings::default().starts);
    for (big, b) in &default {
        for (small, s) in &default {
            if nesting::nests(big, small) {
                assert!(
                    b.log_likelihood >= s.log_likelihood - nesting::TOLERANCE,
                    "{place}: {} lnL {} below nested {} at {}",
                    b.structure,
                    b.log_likelihood,
                    s.structure,
                    s.log_likelihood
                );
            }
        }
        let flagged: Vec<_> = b
            .flags
            .iter()
            .filter(|f| matches!(f, Flag::BelowNested { .. }))
            .collect();
        assert!(flagged.is_empty(), "{place}: {}: {flagged:?}", b.structure);
    }
    let more = nested_fits(data, options, 32);
    let mut reached = 0;
    for ((_, d), (_, m)) in default.iter().zip(&more) {
        println!(
            "{place} {:<7} lnL default {:.4}, 32 starts {:.4}",
            d.structure, d.log_likelihood, m.log_likelihood
        );
        if m.log_likelihood <= d.log_likelihood + 0.01 {
            reached += 1;
        }
    }
    reached
}

#[test]
fn dutch_house_nesting_holds_and_more_starts_find_nothing_better() {
    let reached = check_nesting_guarantee("blg_1", &dutch_house_gain(), GAIN);
    assert_eq!(reached, 6);
}

/// BENCHMARKS.md records the count this prints.
#[test]
fn twin_house_nesting_holds_in_every_zone() {
    let reached: usize = TWIN_ZONES
        .iter()
        .map(|&zone| check_nesting_guarantee(zone.0, &twin_house_zone(zone), Options::default()))
        .sum();
    println!("the default starts reached the best-known optimum in {reached} of 36 fits");
    assert_eq!(reached, 36);
}

/// Leprince et al. (2022) report for this house's whole-record TiTeTh fit in
/// CTSM-R a residual standard deviation of 0.3366 K and an nCPBES of 0.0099;
/// fsid's, with `Thm` as a signal of unknown gain, must be as good or better.
#[test]
fn dutch_house_whole_record_titeth_reaches_the_published_ctsmr_figures() {
    let data = dutch_house_gain();
    let model = ZoneModel::new(
        structures::by_name("TiTeTh").unwrap(),
        GAIN,
        &Scales::from_data(&data),
    );
    let est = fit(&model, &data, &Settings::default()).unwrap();
    let run = model.filter_run(&est.theta, &data).unwrap();
    let e: Vec<f64> = run
        .innovations
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    let mean = e.iter().sum::<f64>() / e.len() as f64;
    let sd = (e.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (e.len() - 1) as f64).sqrt();
    let ncpbes = cumulated_periodogram(&e).ncpbes;
    println!("blg_1 whole-record TiTeTh: residual sd {sd:.4} K, nCPBES {ncpbes:.4}");
    assert!(sd <= 0.3366, "residual sd {sd}");
    assert!(ncpbes <= 0.0099, "nCPBES {ncpbes}");
    let gain = est.names.iter().position(|n| n == "Gh").unwrap();
    let se = est.parameters[gain]
        .std_err
        .expect("a standard error for the gain");
    println!("Gh {:.4e} +- {se:.2e} W per degC of Thm", est.theta[gain]);
    assert!(
        se > 0.0 && se < est.theta[gain],
        "Gh {} +- {se}",
        est.theta[gain]
    );
}

/// Issue 29's rule: at every seed 0 to 9, the default starts bring every
/// structure of blg_1 and of the six N2 rooms within 0.01 of the best `ln L`
/// that 64 Latin-hypercube starts found (in nesting order or alone, the
/// better: `tests/fixtures/seed_reference.json`, written by
/// `cargo run --release -p fsid-identify --example reference_optima`), and the
/// likelihood-ratio forward selection chooses the same structure at every
/// seed. About a minute and a half of two cores: `.ci/run` runs it.
#[test]
#[ignore = "long: .ci/run runs it with --ignored"]
fn every_seed_reaches_the_reference_optima_and_chooses_the_same() {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/seed_reference.json"),
    )
    .unwrap();
    let reference: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut misses = Vec::new();
    for (place, data, options) in common::houses::all() {
        let mut chosen_at = Vec::new();
        for seed in 0..10 {
            let fits = nested_fits_at(&data, options, seed);
            for (_, est) in &fits {
                let best = reference[&place][&est.structure].as_f64().unwrap();
                if est.log_likelihood < best - 0.01 {
                    misses.push(format!(
                        "{place} seed {seed} {}: lnL {:.3}, reference {best:.3}",
                        est.structure, est.log_likelihood
                    ));
                }
            }
            chosen_at.push(lr_choice(&fits));
        }
        println!("{place}: chosen {:?}", chosen_at);
        assert!(
            chosen_at.iter().all(|c| c == &chosen_at[0]),
            "{place}: the choice depends on the seed: {chosen_at:?}"
        );
    }
    assert!(misses.is_empty(), "{misses:#?}");
}

/// [`nested_fits`] with the default starts at `seed`.
fn nested_fits_at(data: &ZoneData, options: Options, seed: u64) -> Vec<(ZoneModel, Estimate)> {
    let scales = Scales::from_data(data);
    let models: Vec<ZoneModel> = structures::all()
        .into_iter()
        .map(|s| ZoneModel::new(s, options, &scales))
        .collect();
    let estimates = nesting::fit_nested(&models, data, &Settings::default().seed(seed));
    models
        .into_iter()
        .zip(estimates.into_iter().map(Result::unwrap))
        .collect()
}

/// The structure `--select lr` (alpha 0.05) chooses among `fits`.
fn lr_choice(fits: &[(ZoneModel, Estimate)]) -> String {
    let candidates: Vec<selection::Candidate> = fits
        .iter()
        .map(|(m, e)| selection::Candidate {
            structure: e.structure.clone(),
            states: m.network.states().to_vec(),
            parameters: m.network.parameters().to_vec(),
            log_likelihood: e.log_likelihood,
            n_free: e.n_free,
            n_at_bound: e
                .parameters
                .iter()
                .filter(|p| p.at_bound && !p.fixed)
                .count(),
            bic: e.bic,
            failed: e.flags.iter().any(Flag::is_failure),
        })
        .collect();
    let (chosen, _) = selection::forward_lr(&candidates, 0.05);
    candidates[chosen.unwrap()].structure.clone()
}
