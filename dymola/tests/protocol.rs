//! The Dymola protocol against the stand-in: a day of hourly steps, each a
//! dymosim run from the last dsfinal.txt, reproduces the exact solution of
//! the stand-in's two-node room (matrix exponential, inputs held per hour):
//! the states travel through the files from run to run.

use dymola::{Config, Experiment, Session};
use nalgebra::{DMatrix, DVector};

fn config(dir: &std::path::Path, model: &str) -> Config {
    Config {
        dymola: vec![env!("CARGO_BIN_EXE_dymosim-standin").into()],
        model: model.into(),
        files: vec![],
        workdir: dir.to_path_buf(),
        inputs: vec!["Q_heat".into(), "T_out".into()],
        outputs: vec!["T_zone".into(), "wall.T".into()],
        parameters: vec![("C_zone".into(), 2e6)],
    }
}

/// One held-input hour of the two-node room, exactly.
fn exact_step(x: &DVector<f64>, u: [f64; 2], h: f64) -> DVector<f64> {
    let (cz, cw, rzw, rwo) = (2e6, 1e7, 0.005, 0.01);
    let a = DMatrix::from_row_slice(
        2,
        2,
        &[
            -1.0 / (rzw * cz),
            1.0 / (rzw * cz),
            1.0 / (rzw * cw),
            -1.0 / (rzw * cw) - 1.0 / (rwo * cw),
        ],
    );
    let b = DVector::from_column_slice(&[u[0] / cz, u[1] / (rwo * cw)]);
    let e = (&a * h).exp();
    &e * x
        + a.clone()
            .lu()
            .solve(&((&e - DMatrix::identity(2, 2)) * b))
            .unwrap()
}

#[test]
fn a_day_of_dymosim_runs_follows_the_exact_solution() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = Session::start(config(dir.path(), "FsidStandIn.TwoNode"), 86_400.0).unwrap();
    assert_eq!(s.outputs(), [293.15, 293.15]);
    let mut x = DVector::from_column_slice(&[293.15, 293.15]);
    let (mut worst, mut swing): (f64, f64) = (0.0, 0.0);
    for k in 0..24 {
        let u = [
            if k % 5 < 2 { 3000.0 } else { 0.0 },
            273.15 + 5.0 * (k as f64 / 4.0).sin(),
        ];
        s.advance(3600.0, &u).unwrap();
        x = exact_step(&x, u, 3600.0);
        worst = worst
            .max((s.outputs()[0] - x[0]).abs())
            .max((s.outputs()[1] - x[1]).abs());
        swing = swing.max((x[0] - 293.15).abs());
    }
    assert!(worst < 1e-5, "max difference {worst} K");
    assert!(swing > 1.0, "the room should have moved: {swing} K at most");
    assert_eq!(s.runs(), 25);
    assert_eq!(s.time(), 86_400.0 + 24.0 * 3600.0);
    // The last dsin.txt was made from a dsfinal.txt and moved on to the last hour.
    let dsin = Experiment::read(&dir.path().join("dsin.txt")).unwrap();
    assert_eq!(
        (dsin.start(), dsin.stop()),
        (86_400.0 + 23.0 * 3600.0, 86_400.0 + 24.0 * 3600.0)
    );
    assert_eq!(
        dsin.value("C_zone"),
        Some(2e6),
        "the modifier reached the experiment"
    );
    let script = std::fs::read_to_string(dir.path().join("fsid_first_step.mos")).unwrap();
    assert!(
        script.contains(
            "simulateModel(\"FsidStandIn.TwoNode(C_zone=2e6)\", startTime=8.64e4, stopTime=8.64e4"
        ),
        "{script}"
    );
}

#[test]
fn a_failing_tool_is_one_line_with_its_own_words() {
    let dir = tempfile::tempdir().unwrap();
    let e = Session::start(config(dir.path(), "House.Zone"), 0.0)
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.ends_with("failed (exit status: 1): dymosim-standin: the stand-in knows only FsidStandIn.TwoNode, not House.Zone"),
        "{e}"
    );
    let mut c = config(dir.path(), "FsidStandIn.TwoNode");
    c.outputs.push("T_attic".into());
    let e = Session::start(c, 0.0).err().unwrap().to_string();
    assert!(
        e.ends_with("dsres.mat: no variable `T_attic` in the result"),
        "{e}"
    );
}

#[test]
fn dsu_files_round_trip() {
    let names = vec!["Q_heat".to_string(), "T_out".to_string()];
    let text = dymola::inputs_file(
        &names,
        &[0.0, 3600.0],
        &[vec![1.5, 280.0], vec![2.5, 281.0]],
    );
    let (n, t, rows) = dymola::read_inputs(&text, "dsu.txt").unwrap();
    assert_eq!((n, t), (names, vec![0.0, 3600.0]));
    assert_eq!(rows, [vec![1.5, 280.0], vec![2.5, 281.0]]);
}
