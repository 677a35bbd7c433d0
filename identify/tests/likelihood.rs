//! The fast likelihood against the general Kalman filter, and its exact
//! gradient against central differences, for every structure.

mod common;

use approx::assert_relative_eq;
use identify::discretize::Hold;
use identify::structures;
use identify::{ZoneData, ZoneModel};

#[test]
fn fast_likelihood_equals_the_general_kalman_filter_with_gaps() {
    for s in structures::library() {
        let (model, theta, mut data) = common::synthetic(s.name(), 600, 3);
        for k in [5, 6, 7, 100, 350] {
            data.y[k] = f64::NAN;
        }
        let u = common::input_matrix(&model, &data);
        let fast = model.negative_log_likelihood(&theta, &data, &u);
        let general = model.filter_run(&theta, &data).unwrap().neg_log_likelihood;
        assert_relative_eq!(fast, general, max_relative = 1e-10);
    }
}

#[test]
fn gradient_matches_central_differences() {
    for s in structures::library() {
        let (model, theta, data) = common::synthetic(s.name(), 500, 4);
        check_gradient(&model, &theta, data);
    }
}

/// The same under a first-order hold of `Ta` and `Isol` (the heat held zero-order),
/// and the fast likelihood against the general filter with those inputs.
#[test]
fn first_order_hold_gradient_matches_central_differences() {
    for name in ["Ti", "TiTe", "TiTeTh", "TiTmTe"] {
        let (model, theta, data) = common::synthetic(name, 500, 4);
        let model = model.held(|input| if input == "Q" { Hold::Zoh } else { Hold::Foh });
        let u = model.input_matrix(&data).unwrap();
        assert_eq!(u.nrows(), 5, "three inputs and two of them a sample ahead");
        let fast = model.negative_log_likelihood(&theta, &data, &u);
        let general = model.filter_run(&theta, &data).unwrap().neg_log_likelihood;
        assert_relative_eq!(fast, general, max_relative = 1e-10);
        let zoh = common::synthetic(name, 500, 4).0;
        let zoh_nll =
            zoh.negative_log_likelihood(&theta, &data, &common::input_matrix(&zoh, &data));
        assert!(
            (fast - zoh_nll).abs() > 1e-6,
            "{name}: the hold changes the likelihood"
        );
        check_gradient(&model, &theta, data);
    }
}

/// TiTeTh written as a user network (tests/data/networks/titeth.toml) is the
/// built-in: the same lnL to 1e-9 at the same parameters, and exact gradients.
#[test]
fn titeth_as_a_network_file_has_the_built_in_likelihood() {
    let text = std::fs::read_to_string(common::third_party("networks/titeth.toml")).unwrap();
    let mine = structures::file::parse(&text).unwrap();
    let (built_in, theta, data) = common::synthetic("TiTeTh", 600, 5);
    let (model, theta_mine, _) = common::synthetic_of(&mine, 600, 5);
    assert_eq!(model.names(), built_in.names());
    assert_eq!(theta_mine, theta);
    let nll =
        |m: &ZoneModel| m.negative_log_likelihood(&theta, &data, &common::input_matrix(m, &data));
    let (a, b) = (nll(&model), nll(&built_in));
    assert!((a - b).abs() <= 1e-9, "network {a}, built-in {b}");
    check_gradient(&model, &theta, data);
}

/// A network of the user's own with a held resistance, a held noise and an
/// estimated gain: its gradient is exact too (fixed entries are not estimated
/// but still differentiated).
#[test]
fn a_user_network_has_an_exact_gradient() {
    let text = r#"
name = "Mine"
measured = "Ti"
boundaries = ["Ta"]
[[node]]
name = "Ti"
capacity = "Ci"
[[node]]
name = "Te"
capacity = "Ce"
process_noise = 0.0
[[resistance]]
name = "Rie"
between = ["Ti", "Te"]
[[resistance]]
name = "Rea"
between = ["Te", "Ta"]
value = 0.007
[[resistance]]
name = "Ria"
between = ["Ti", "Ta"]
[[input]]
name = "Q"
node = "Ti"
[[input]]
name = "Isol"
node = "Te"
aperture = "Ae"
"#;
    let mine = structures::file::parse(text).unwrap();
    let (model, theta, data) = common::synthetic_of(&mine, 500, 6);
    assert!(!model.is_free(model.names().iter().position(|n| n == "Rea").unwrap()));
    assert!(!model.is_free(model.names().iter().position(|n| n == "sigma_Te").unwrap()));
    check_gradient(&model, &theta, data);
}

fn check_gradient(model: &ZoneModel, theta: &[f64], mut data: ZoneData) {
    data.y[40] = f64::NAN;
    let u = model.input_matrix(&data).unwrap();
    // Away from the truth, so the gradient is far from zero.
    let theta: Vec<f64> = theta
        .iter()
        .enumerate()
        .map(|(i, v)| v * (1.0 + 0.1 * ((i % 3) as f64 - 1.0)))
        .collect();
    let (_, grad) = model.with_gradient(&theta, &data, &u);
    for (i, g) in grad.iter().enumerate() {
        let h = (theta[i].abs() * 1e-5).max(1e-7);
        let (mut up, mut down) = (theta.clone(), theta.clone());
        up[i] += h;
        down[i] -= h;
        let fd = (model.negative_log_likelihood(&up, &data, &u)
            - model.negative_log_likelihood(&down, &data, &u))
            / (2.0 * h);
        // Compared as derivatives with respect to ln(theta), the optimizer's own scale.
        let (exact, diff) = (g * theta[i], fd * theta[i]);
        assert!(
            (exact - diff).abs() <= 1e-5 * exact.abs().max(1e-2),
            "{} d/d{}: exact {g}, difference {fd}",
            model.structure,
            model.names()[i]
        );
    }
}

/// The Fisher information the optimizer uses, `sum de de'/S + 0.5 dS dS'/S^2`,
/// against the same sum built from central differences of the general filter's
/// innovations and their variances.
#[test]
fn information_matches_differences_of_the_innovations() {
    for name in ["TiTe", "TiTeTh"] {
        let (model, theta, mut data) = common::synthetic(name, 300, 5);
        data.y[30] = f64::NAN;
        let u = common::input_matrix(&model, &data);
        let info = model.evaluate(&theta, &data, &u, true).information.unwrap();
        let run = |t: &[f64]| model.filter_run(t, &data).unwrap();
        let base = run(&theta);
        let p = theta.len();
        let (mut de, mut ds) = (vec![Vec::new(); p], vec![Vec::new(); p]);
        for j in 0..p {
            let h = (theta[j].abs() * 1e-6).max(1e-9);
            let (mut up, mut down) = (theta.clone(), theta.clone());
            up[j] += h;
            down[j] -= h;
            let (ru, rd) = (run(&up), run(&down));
            de[j] = (0..data.len())
                .map(|k| (ru.innovations[k] - rd.innovations[k]) / (2.0 * h))
                .collect();
            ds[j] = (0..data.len())
                .map(|k| (ru.variances[k] - rd.variances[k]) / (2.0 * h))
                .collect();
        }
        for a in 0..p {
            for b in 0..p {
                let fd: f64 = (0..data.len())
                    .filter(|&k| data.y[k].is_finite())
                    .map(|k| {
                        let s = base.variances[k];
                        de[a][k] * de[b][k] / s + 0.5 * ds[a][k] * ds[b][k] / (s * s)
                    })
                    .sum();
                // In log coordinates, as the optimizer sees them.
                let scale = theta[a] * theta[b];
                let (exact, diff) = (info[(a, b)] * scale, fd * scale);
                assert!(
                    (exact - diff).abs() <= 1e-4 * exact.abs().max(1e-2),
                    "{name} info[{}, {}]: {exact} vs {diff}",
                    model.names()[a],
                    model.names()[b]
                );
            }
        }
    }
}
