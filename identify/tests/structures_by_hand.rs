//! A built-in structure against its matrices derived on paper: the other
//! network tests compare a TOML network with the built-ins, which are read
//! from TOML by the same parser, so a mistake in the parser or the RC builder
//! would pass them. Here the truth is the heat balance written out by hand.

mod common;

use identify::scales::Scales;
use identify::structures::{self, Options};
use identify::{ZoneData, ZoneModel};
use nalgebra::{DMatrix, Matrix2};

/// TiTe: the air `Ti` (capacity `Ci`) behind `Rie` from the envelope `Te`
/// (capacity `Ce`), which is behind `Rea` from the outside air `Ta`; the sun
/// through the aperture `Aw` and the heat `Q` (gain 1) into the air.
///
/// The heat balances:
///
/// ```text
/// Ci dTi/dt = (Te - Ti)/Rie + Aw Isol + Q
/// Ce dTe/dt = (Ti - Te)/Rie + (Ta - Te)/Rea
/// ```
///
/// so with the capacity matrix `C` and the conductance matrix `G` between the
/// nodes (a conductance to a boundary on the diagonal only),
///
/// ```text
/// C = | Ci  0  |      G = |  1/Rie         -1/Rie      |
///     | 0   Ce |          | -1/Rie   1/Rie + 1/Rea     |
/// ```
///
/// `A = -C^-1 G`, and `B = C^-1 E` with `E`'s columns the inputs' ways in:
/// `Ta` enters `Te` through `1/Rea` (`E = [0, 1/Rea]'`), `Isol` the air with
/// `Aw` (`[Aw, 0]'`), `Q` the air with 1 (`[1, 0]'`). Numbers: Ci = 2e6 J/K,
/// Ce = 1.5e7 J/K, Rie = 2e-3 K/W, Rea = 7e-3 K/W, Aw = 3 m2, so
///
/// ```text
/// A = | -1/(2e-3 2e6)     1/(2e-3 2e6)                    |   | -2.5e-4       2.5e-4      |
///     |  1/(2e-3 1.5e7)  -(1/2e-3 + 1/7e-3)/1.5e7         | = |  3.3333e-5   -4.2857e-5   |
/// B (Ta, Isol, Q) = | 0                  3/2e6   1/2e6 |   | 0          1.5e-6   5e-7 |
///                   | 1/(7e-3 1.5e7)     0       0     | = | 9.5238e-6  0        0    |
/// ```
#[test]
fn tite_has_the_matrices_of_its_heat_balance() {
    let (ci, ce, rie, rea, aw) = (2.0e6, 1.5e7, 2.0e-3, 7.0e-3, 3.0);
    let model = tite();
    let theta: Vec<f64> = model
        .names()
        .iter()
        .map(|name| match name.as_str() {
            "Ci" => ci,
            "Ce" => ce,
            "Rie" => rie,
            "Rea" => rea,
            "Aw" => aw,
            _ => 0.1, // noise and initial states: not in A or B
        })
        .collect();
    let ss = model.state_space(&theta);

    let c = Matrix2::new(ci, 0.0, 0.0, ce);
    let g = Matrix2::new(1.0 / rie, -1.0 / rie, -1.0 / rie, 1.0 / rie + 1.0 / rea);
    let c_inv = c.try_inverse().unwrap();
    let a = -c_inv * g;
    let ways_in = |input: &str| match input {
        "Ta" => [0.0, 1.0 / rea],
        "Isol" => [aw, 0.0],
        "Q" => [1.0, 0.0],
        other => panic!("TiTe has no input {other}"),
    };
    // The hand-written numbers of the comment, so that the derivation itself is checked.
    assert!((a[(0, 0)] + 2.5e-4).abs() < 1e-12 && (a[(1, 1)] + 4.285714e-5).abs() < 1e-10);

    let states = ss.states.clone();
    let at = |name: &str| {
        states
            .iter()
            .position(|s| s == name)
            .unwrap_or_else(|| panic!("no state {name} in {states:?}"))
    };
    let (i, e) = (at("Ti"), at("Te"));
    assert_eq!(ss.a.shape(), (2, 2));
    for (row, r) in [(i, 0), (e, 1)] {
        for (col, s) in [(i, 0), (e, 1)] {
            close(ss.a[(row, col)], a[(r, s)], &format!("A[{r}, {s}]"));
        }
    }
    assert_eq!(ss.b.ncols(), 3, "inputs {:?}", ss.inputs);
    for (col, input) in ss.inputs.iter().enumerate() {
        let b = c_inv * nalgebra::Vector2::from(ways_in(input));
        close(ss.b[(i, col)], b[0], &format!("B[Ti, {input}]"));
        close(ss.b[(e, col)], b[1], &format!("B[Te, {input}]"));
    }
    assert_eq!(ss.c, DMatrix::from_fn(1, 2, |_, j| f64::from(j == i)));
}

fn tite() -> ZoneModel {
    let inputs = identify::simulate::winter_inputs(200, common::TS, 1);
    let data = ZoneData {
        ts: common::TS,
        y: vec![20.0; 200],
        inputs,
    };
    let tite = structures::by_name("TiTe").unwrap();
    ZoneModel::new(tite, Options::default(), &Scales::from_data(&data))
}

fn close(got: f64, want: f64, what: &str) {
    assert!(
        (got - want).abs() <= 1e-12 * want.abs().max(1e-9),
        "{what}: {got}, by hand {want}"
    );
}
