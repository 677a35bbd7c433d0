//! The discretization against python-control's `c2d(sys, Ts, 'zoh')` and a
//! Lyapunov-based process-noise covariance from scipy, on a stiff 3-state
//! model (fixtures/make_c2d_stiff.py made the numbers).

use approx::assert_relative_eq;
use identify::discretize;
use nalgebra::DMatrix;
use serde_json::Value;

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

#[test]
fn stiff_three_state_model_matches_python_control_and_scipy() {
    let text = include_str!("fixtures/c2d_stiff.json");
    let fx: Value = serde_json::from_str(text).unwrap();
    let (a, b, qc) = (matrix(&fx["A"]), matrix(&fx["B"]), matrix(&fx["Qc"]));
    let cases = fx["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 4);
    for case in cases {
        let ts = case["ts"].as_f64().unwrap();
        let d = discretize::discretize(&a, &b, &qc, ts);
        let scale_b = matrix(&case["Bd"]).amax();
        assert_relative_eq!(
            d.ad,
            matrix(&case["Ad"]),
            epsilon = 1e-12,
            max_relative = 1e-10
        );
        assert_relative_eq!(
            d.bd,
            matrix(&case["Bd"]),
            epsilon = 1e-12 * scale_b,
            max_relative = 1e-10
        );
        let qd = matrix(&case["Qd"]);
        assert_relative_eq!(d.qd, qd, epsilon = 1e-10 * qd.amax(), max_relative = 1e-8);
    }
}

/// A day-long step of the stiff model: Van Loan's matrix alone would overflow.
#[test]
fn long_steps_of_stiff_models_stay_finite_and_their_derivative_is_right() {
    let text = include_str!("fixtures/c2d_stiff.json");
    let fx: Value = serde_json::from_str(text).unwrap();
    let (a, b, qc) = (matrix(&fx["A"]), matrix(&fx["B"]), matrix(&fx["Qc"]));
    let ts = 86_400.0;
    let mut da = DMatrix::zeros(3, 3);
    da[(2, 2)] = -1e-3;
    da[(2, 0)] = 1e-3;
    let db = DMatrix::zeros(3, 3);
    let dqc = DMatrix::from_diagonal_element(3, 3, 1e-6);
    let d = discretize::derivative(&a, &b, &qc, ts, &da, &db, &dqc);
    let h = 1e-2;
    let plus = discretize::discretize(&(&a + &da * h), &b, &(&qc + &dqc * h), ts);
    let minus = discretize::discretize(&(&a - &da * h), &b, &(&qc - &dqc * h), ts);
    let fd = (plus.qd - minus.qd) / (2.0 * h);
    assert!(d.qd.iter().all(|x| x.is_finite()));
    assert_relative_eq!(d.qd, fd, epsilon = 1e-9 * fd.amax(), max_relative = 1e-5);
}
