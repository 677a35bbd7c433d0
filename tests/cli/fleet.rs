//! `fsid fleet fit` as a user runs it: a folder of houses made by `fsid
//! excite` and a damaged file; every house fitted as `fsid fit` fits it (the
//! same lnL to the last bit), the damaged one an error row, a rerun skips
//! what is done, and a long-format Parquet file gives the same rows.

use crate::common;

use std::path::Path;

use common::{fsid, succeed};
use polars::prelude::*;

const FIT: [&str; 6] = [
    "--zone",
    "living",
    "--structure",
    "Ti,TiTe",
    "--starts",
    "2",
];

fn table(path: &Path) -> DataFrame {
    ParquetReader::new(std::fs::File::open(path).unwrap())
        .finish()
        .unwrap()
}

fn texts(df: &DataFrame, c: &str) -> Vec<String> {
    let col = df.column(c).unwrap();
    col.str()
        .unwrap()
        .iter()
        .map(|v| v.unwrap_or("").to_string())
        .collect()
}

fn numbers(df: &DataFrame, c: &str) -> Vec<f64> {
    let col = df.column(c).unwrap();
    col.f64()
        .unwrap()
        .iter()
        .map(|v| v.unwrap_or(f64::NAN))
        .collect()
}

/// The log-likelihood of the chosen structure of zone `living` in a model.json.
fn chosen_lnl(model: &Path) -> (String, f64) {
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(model).unwrap()).unwrap();
    let zone = &v["zones"]["living"];
    let chosen = zone["chosen"].as_str().unwrap().to_string();
    let a = zone["attempts"]
        .as_array()
        .unwrap()
        .iter()
        .find(|a| a["structure"] == chosen.as_str())
        .unwrap();
    (chosen, a["log_likelihood"].as_f64().unwrap())
}

#[test]
fn a_fleet_is_fitted_as_fit_fits_each_house_resumed_and_read_long() {
    let dir = tempfile::tempdir().unwrap();
    let houses = dir.path().join("houses");
    std::fs::create_dir(&houses).unwrap();
    for seed in ["1", "2"] {
        let out = format!("houses/house{seed}.csv");
        succeed(
            &[
                "excite", "--days", "14", "--step", "900", "--seed", seed, "-q", "-o", &out,
            ],
            dir.path(),
        );
    }
    std::fs::write(
        houses.join("broken.csv"),
        "time,Ta,Isol,T_living,Q_living\n0,1,0,20,0\n900,abc,0,20,0\n",
    )
    .unwrap();
    let args = |out: &str| -> Vec<String> {
        let mut a: Vec<String> = ["fleet", "fit", "houses"].map(String::from).to_vec();
        a.extend(FIT.map(String::from));
        a.extend(["--out".to_string(), out.to_string()]);
        a
    };
    let run = |a: &[String]| {
        succeed(
            &a.iter().map(String::as_str).collect::<Vec<_>>(),
            dir.path(),
        )
    };
    // The table inside the folder it reads: it is not taken for a building.
    let stdout = run(&args("houses/models.parquet"));
    assert!(stdout.contains("2 buildings fitted, 1 failed"), "{stdout}");
    let df = table(&houses.join("models.parquet"));
    assert_eq!(texts(&df, "building"), ["broken", "house1", "house2"]);
    let errors = texts(&df, "error");
    assert!(
        errors[0].starts_with("houses/broken.csv: ") && errors[0].contains("abc"),
        "{}",
        errors[0]
    );
    assert_eq!(errors[1..], ["", ""]);
    assert_eq!(texts(&df, "zone"), ["", "living", "living"]);
    let lnl = numbers(&df, "log_likelihood");
    let ci = numbers(&df, "Ci");
    let ci_se = numbers(&df, "Ci_se");
    for i in 1..3 {
        assert!(
            ci[i] > 0.0 && ci_se[i] > 0.0,
            "Ci {} +- {}",
            ci[i],
            ci_se[i]
        );
        assert!(numbers(&df, "ncpbes")[i] >= 0.0);
    }
    // Each house as `fsid fit` fits it alone (zones in parallel there, one thread here).
    let mut fit_args = vec!["fit", "houses/house1.csv"];
    fit_args.extend(FIT);
    fit_args.extend(["-q", "-o", "house1.json"]);
    succeed(&fit_args, dir.path());
    let (chosen, ll) = chosen_lnl(&dir.path().join("house1.json"));
    assert_eq!(texts(&df, "structure")[1], chosen);
    assert_eq!(lnl[1], ll);

    // A rerun fits only the building that failed; the others' rows stay as they were.
    let stdout = fsid(
        &args("houses/models.parquet")
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
        dir.path(),
    );
    assert!(stdout.status.success());
    let stderr = String::from_utf8_lossy(&stdout.stderr);
    assert!(
        stderr.contains("2 buildings already fitted, 1 to go"),
        "{stderr}"
    );
    let again = table(&houses.join("models.parquet"));
    assert_eq!(
        numbers(&again, "seconds")[1..],
        numbers(&df, "seconds")[1..]
    );
    // A building whose file is gone is gone from the table of the next run.
    let house2 = std::fs::read(houses.join("house2.csv")).unwrap();
    std::fs::remove_file(houses.join("house2.csv")).unwrap();
    run(&args("houses/models.parquet"));
    let fewer = table(&houses.join("models.parquet"));
    assert_eq!(texts(&fewer, "building"), ["broken", "house1"]);
    std::fs::write(houses.join("house2.csv"), house2).unwrap();

    // The two houses as one long-format file.
    let mut frames = Vec::new();
    for house in ["house1", "house2"] {
        let mut f = CsvReadOptions::default()
            .try_into_reader_with_file_path(Some(houses.join(format!("{house}.csv"))))
            .unwrap()
            .finish()
            .unwrap();
        let n = f.height();
        f.with_column(Column::new("building".into(), vec![house; n]))
            .unwrap();
        frames.push(f);
    }
    let mut long = frames[0].vstack(&frames[1]).unwrap();
    let mut bytes = Vec::new();
    ParquetWriter::new(&mut bytes).finish(&mut long).unwrap();
    std::fs::write(dir.path().join("long.parquet"), bytes).unwrap();
    let mut a: Vec<&str> = vec!["fleet", "fit", "long.parquet"];
    a.extend(FIT);
    a.extend(["-q", "--out", "long-models.parquet"]);
    succeed(&a, dir.path());
    let long = table(&dir.path().join("long-models.parquet"));
    assert_eq!(texts(&long, "building"), ["house1", "house2"]);
    assert_eq!(numbers(&long, "log_likelihood"), lnl[1..]);
}

#[test]
fn a_fleet_input_that_is_none_is_one_line() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("empty")).unwrap();
    let o = fsid(&["fleet", "fit", "empty", "--out", "m.parquet"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        e.trim(),
        "error: empty: no .csv or .parquet file in the folder"
    );
    std::fs::write(dir.path().join("a.csv"), "time\n0\n").unwrap();
    let o = fsid(&["fleet", "fit", "a.csv", "--out", "m.parquet"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(!dir.path().join("m.parquet").exists());
}
