//! The aggregate of zone models behaves exactly as the zone models run one by one.

mod common;

use approx::assert_relative_eq;
use identify::validation::{aggregate, controllability};
use identify::StateSpace;
use nalgebra::DMatrix;

/// A zone model with its inputs named for zone `zone`.
fn zone(structure: &str, zone: &str, seed: u64) -> (StateSpace, identify::model::FilterNoise) {
    let (model, theta, _) = common::synthetic(structure, 10, seed);
    let mut ss = model.state_space(&theta);
    ss.states = ss.states.iter().map(|s| format!("{s}_{zone}")).collect();
    ss.inputs = ss
        .inputs
        .iter()
        .map(|i| {
            if i == "Q" {
                format!("Q_{zone}")
            } else {
                i.clone()
            }
        })
        .collect();
    ss.outputs = vec![format!("T_{zone}")];
    (ss, model.noise(&theta))
}

#[test]
fn aggregate_simulates_as_its_zones() {
    let zones = [
        zone("Ti", "hall", 1),
        zone("TiTeTh", "living", 2),
        zone("TiTm", "bath", 3),
    ];
    let parts: Vec<_> = zones.iter().map(|(s, n)| (s, n)).collect();
    let agg = aggregate(&parts);
    let ss = &agg.state_space;
    assert_eq!(ss.n_states(), 6);
    assert_eq!(ss.inputs, ["Q_hall", "Q_living", "Q_bath", "Ta", "Isol"]);
    assert_eq!(ss.outputs, ["T_hall", "T_living", "T_bath"]);
    let n = 400;
    let inputs = identify::simulate::winter_inputs(n, common::TS, 9);
    let column = |name: &str| -> &Vec<f64> {
        let generic = if name.starts_with("Q_") { "Q" } else { name };
        &inputs.iter().find(|(n, _)| n == generic).unwrap().1
    };
    // Each zone heated differently: the hall at half power.
    let signal = |name: &str| -> Vec<f64> {
        let v = column(name);
        match name {
            "Q_hall" => v.iter().map(|q| q * 0.5).collect(),
            "Q_bath" => v.iter().rev().copied().collect(),
            _ => v.clone(),
        }
    };
    let u_of = |names: &[String]| DMatrix::from_fn(names.len(), n, |i, k| signal(&names[i])[k]);
    let y_all = ss.c2d(common::TS).simulate(&agg.x0, &u_of(&ss.inputs));
    let mut x_offset = 0;
    for (row, (zs, noise)) in zones.iter().enumerate() {
        let y = zs.c2d(common::TS).simulate(&noise.x0, &u_of(&zs.inputs));
        assert_relative_eq!(
            y_all.row(row).into_owned(),
            y.row(0).into_owned(),
            max_relative = 1e-10
        );
        x_offset += zs.n_states();
    }
    assert_eq!(x_offset, agg.x0.len());
    assert!(controllability(&ss.a, &ss.b).controllable);
}
