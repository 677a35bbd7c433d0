//! `fsid deploy-mpc` as a user runs it: identification data from the
//! emulator, a fitted model, then the closed loop against the emulator with
//! the thermostat baseline, and the errors that must come before the loop.

use crate::common;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use common::fsid;

/// January data and a model of all nine zones, made once for every test here.
fn model() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap().keep();
        let out = fsid(&["-q", "excite", "--step", "900", "-o", "jan.csv"], &dir);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let out = fsid(&["-q", "fit", "jan.csv", "-o", "model.json"], &dir);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        dir
    })
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Two weeks of January (8 to 22) at the paper's hourly default over a day
/// ahead: the MPC has less discomfort than the thermostat, with less heat.
#[test]
fn the_mpc_beats_the_thermostat_in_january_and_its_gain_settles() {
    let dir = model();
    let args = [
        "-q",
        "deploy-mpc",
        "model.json",
        "--start",
        "01-08",
        "--days",
        "14",
        "--baseline",
        "--report-week",
        "01-10",
        "--out",
        "jan",
    ];
    let out = fsid(&args, dir);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let k = json(&dir.join("jan/kpis.json"));
    let (mpc, base) = (&k["mpc"], &k["baseline"]);
    let f = |v: &serde_json::Value, key: &str| v[key].as_f64().unwrap();
    assert!(f(mpc, "energy_kwh") < f(base, "energy_kwh"), "{mpc} {base}");
    assert!(f(mpc, "tdis_tot") < f(base, "tdis_tot"), "{mpc} {base}");
    assert_eq!(f(mpc, "days"), 14.0);
    assert_eq!(mpc["fallbacks"], 0);
    // BOPTEST's tdis_tot is per zone.
    assert!((f(mpc, "tdis_tot") * 9.0 - f(mpc, "discomfort_kelvin_hours")).abs() < 1e-9);

    // Figure 6: after two days every gain element changes by less than 1 % per step.
    let text = std::fs::read_to_string(dir.join("jan/closed_loop.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|c| c.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    assert_eq!(rows.len(), 14 * 24);
    let gains: Vec<usize> = (0..header.len())
        .filter(|&i| header[i].starts_with("K_"))
        .collect();
    let mut checked = 0;
    for &i in &gains {
        let scale = rows.iter().map(|r| r[i].abs()).fold(0.0, f64::max);
        if scale < 1e-6 {
            continue;
        }
        checked += 1;
        for k in 48..rows.len() {
            let change = (rows[k][i] - rows[k - 1][i]).abs();
            assert!(
                change < 0.01 * rows[k - 1][i].abs().max(1e-3 * scale),
                "{} at step {k}",
                header[i]
            );
        }
    }
    assert!(checked >= 9, "every zone's air has a gain: {checked}");
    // P is recorded whole (its upper triangle); its diagonal is the sigma band squared.
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (p, sigma) = (col("P_Ti_living_Ti_living"), col("sigma_Ti_living"));
    assert!(rows
        .iter()
        .all(|r| (r[p] - r[sigma] * r[sigma]).abs() <= 1e-9 * r[p].abs().max(1e-12)));
    // The chance constraints' margin over the first step, z_0.9 sigma of the
    // air an hour ahead: never below z_0.9 times the 0.1 K of process noise
    // an hour adds, widest at the start (P0 = 4 K^2), and each zone its own.
    let (living, bathroom) = (col("T_living_margin"), col("T_bathroom_margin"));
    assert!(rows
        .iter()
        .all(|r| r[living] >= 1.2815 * 0.1 && r[bathroom] >= 1.2815 * 0.1));
    assert!(rows[0][living] > 2.0 * rows[24][living]);
    assert!((rows[24][living] - rows[24][bathroom]).abs() > 0.02);
    for fig in [
        "fig5_closed_loop.svg",
        "fig6_kalman_gain.svg",
        "fig7_observer.svg",
        "closed_loop.parquet",
        "week_temperatures.svg",
        "week_heat.svg",
        "daily_heat.svg",
        "comfort_energy.svg",
        "occupied_temperatures.svg",
    ] {
        assert!(dir.join("jan").join(fig).is_file(), "{fig}");
    }
    the_report_reads_in_dates_and_days(&dir.join("jan"), &k);
}

/// The report's daily heat adds up to the KPI's energy (both controllers
/// hold their heat over each recorded row); the thermostat, recorded every
/// minute, also to its discomfort. Its axes and settings name dates.
fn the_report_reads_in_dates_and_days(dir: &Path, k: &serde_json::Value) {
    let text = std::fs::read_to_string(dir.join("daily.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 14, "one row a day");
    assert_eq!(rows[0][0], 7.0 * 86_400.0, "8 January");
    let sum = |name: &str| {
        let i = header.iter().position(|h| *h == name).unwrap();
        rows.iter().map(|r| r[i]).sum::<f64>()
    };
    let kpi = |who: &str, key: &str| k[who][key].as_f64().unwrap();
    for (who, name) in [("mpc", "MPC"), ("baseline", "thermostat")] {
        let heat = sum(&format!("heat_kwh_{name}"));
        assert!(
            (heat - kpi(who, "energy_kwh")).abs() < 1e-3 * heat,
            "{who}: {heat}"
        );
    }
    let discomfort = sum("discomfort_kelvin_hours_thermostat");
    let expected = kpi("baseline", "discomfort_kelvin_hours");
    assert!(
        (discomfort - expected).abs() < 0.05 * expected,
        "{discomfort} {expected}"
    );
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(html.contains("the week from Wed 10 Jan"), "--report-week");
    assert!(html.contains("8 Jan 00:00 (UTC+1)"), "the start as a date");
    assert!(html.contains("uPlot"), "the charts' library is inlined");
    assert!(!html.contains("src=\"http"), "nothing fetched");
    let svg = std::fs::read_to_string(dir.join("week_temperatures.svg")).unwrap();
    assert!(svg.contains("Thu 11 Jan"), "calendar ticks");
}

fn fails_with(args: &[&str], dir: &Path, expected: &str) {
    fails_with_code(args, dir, expected, 1)
}

/// One line of error (clap adds its pointer to --help after a command-line mistake).
fn fails_with_code(args: &[&str], dir: &Path, expected: &str, code: i32) {
    let out = fsid(args, dir);
    assert_eq!(out.status.code(), Some(code));
    let err = String::from_utf8_lossy(&out.stderr);
    if code == 1 {
        assert_eq!(err.lines().count(), 1, "{err}");
    }
    assert!(err.lines().next().unwrap().contains(expected), "{err}");
}

#[test]
fn bad_input_gets_one_line_before_the_loop() {
    let dir = model();
    std::fs::write(
        dir.join("upside.toml"),
        "[night]\nlow = 22.0\nhigh = 18.0\n",
    )
    .unwrap();
    fails_with_code(
        &["deploy-mpc", "model.json", "--report-week", "02-30"],
        dir,
        "--report-week",
        2,
    );
    fails_with_code(
        &[
            "deploy-mpc",
            "model.json",
            "--report-week",
            "06-01",
            "--out",
            "bad",
        ],
        dir,
        "--report-week 1 Jun: outside the run, which goes from 1 Dec to 31 Mar",
        2,
    );
    fails_with(
        &[
            "deploy-mpc",
            "model.json",
            "--comfort",
            "upside.toml",
            "--out",
            "bad",
        ],
        dir,
        "upside.toml: [night] low = 22 is above high = 18: expected low <= high, in degC",
    );
    // A model of the living room only does not drive the other eight heaters.
    let out = fsid(
        &[
            "-q",
            "fit",
            "jan.csv",
            "--zone",
            "living",
            "--structure",
            "Ti",
            "-o",
            "living.json",
        ],
        dir,
    );
    assert!(out.status.success());
    fails_with(
        &["deploy-mpc", "living.json", "--out", "bad"],
        dir,
        "living.json: the plant's input Q_kitchen is not an input of the model",
    );
    // Three days of weather cannot serve two weeks.
    let mut weather =
        String::from("#LOCATION,Uccle,,,,,50.8,4.35,1.0,100\ntime,Ta,GHI,DNI,DHI,T_sky\n");
    for h in 0..72 {
        weather += &format!("{},2.0,0,0,0,-10\n", 7 * 86_400 + h * 3600);
    }
    std::fs::write(dir.join("short.csv"), weather).unwrap();
    fails_with(
        &[
            "deploy-mpc",
            "model.json",
            "--weather",
            "short.csv",
            "--start",
            "01-08",
            "--days",
            "14",
            "--out",
            "bad",
        ],
        dir,
        "short.csv: the forecast covers",
    );
    // Command-line mistakes: exit 2, with the valid values.
    fails_with_code(
        &["deploy-mpc", "model.json", "--comfort-probability", "1.2"],
        dir,
        "expected a probability in (0.5, 1)",
        2,
    );
    fails_with_code(
        &["deploy-mpc", "model.json", "--price", "hourly"],
        dir,
        "no price scenario `hourly`: expected constant, dynamic, highly_dynamic or a CSV file",
        2,
    );
    // A price file that ends before the run and its horizon do.
    let mut prices = String::from("time,price\n");
    for h in 0..(7 * 24 + 14 * 24) {
        prices += &format!("{},0.25\n", h * 3600);
    }
    std::fs::write(dir.join("short_prices.csv"), prices).unwrap();
    fails_with(
        &[
            "deploy-mpc",
            "model.json",
            "--price",
            "short_prices.csv",
            "--start",
            "01-08",
            "--days",
            "14",
            "--out",
            "bad",
        ],
        dir,
        "short_prices.csv: the prices end at t = 1810800 s, but the run and its horizon need them to t = 1897200 s: nothing after t = 1810800 s",
    );
    assert!(!dir.join("bad/kpis.json").exists(), "nothing written");
}

/// Bounds no heater reaches (80 degC all day) make every step's plan use the
/// slack: the loop runs on to the end and says so once.
#[test]
fn out_of_reach_comfort_runs_on_the_slack_and_says_so_once() {
    let dir = model();
    std::fs::write(
        dir.join("hot.toml"),
        "[weekday]\nfrom = 0.0\nto = 24.0\nlow = 80.0\nhigh = 90.0\n\
         [weekend]\nfrom = 0.0\nto = 24.0\nlow = 80.0\nhigh = 90.0\n\
         [night]\nlow = 80.0\nhigh = 90.0\n",
    )
    .unwrap();
    let out = fsid(
        &[
            "-q",
            "deploy-mpc",
            "model.json",
            "--comfort",
            "hot.toml",
            "--start",
            "01-08",
            "--days",
            "1",
            "--out",
            "hot",
        ],
        dir,
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert_eq!(
        err.matches("the plan cannot keep the comfort bounds")
            .count(),
        1,
        "{err}"
    );
    let k = json(&dir.join("hot/kpis.json"));
    assert_eq!(k["mpc"]["fallbacks"], 0);
    assert_eq!(k["mpc"]["days"], 1.0);
    // Every step's plan leans on the slack.
    let text = std::fs::read_to_string(dir.join("hot/closed_loop.csv")).unwrap();
    let mut lines = text.lines();
    let slack = lines
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == "slack")
        .unwrap();
    let steps: Vec<f64> = lines
        .map(|l| l.split(',').nth(slack).unwrap().parse().unwrap())
        .collect();
    assert_eq!(steps.len(), 24);
    assert!(steps.iter().all(|s| *s > 1.0), "{steps:?}");
}

/// BOPTEST's day/night tariff over the same two weeks: the MPC buys its heat
/// cheaper per kWh than the thermostat does, and keeps comfort better.
#[test]
fn the_mpc_shifts_heat_into_cheap_hours_under_the_dynamic_tariffs() {
    let dir = model();
    // Each scenario's cheapest and dearest hour, EUR/kWh.
    for (scenario, cheapest, dearest) in [
        ("dynamic", 0.2383, 0.2666),
        ("highly_dynamic", 0.243, 0.312),
    ] {
        let folder = format!("tariff-{scenario}");
        let out = fsid(
            &[
                "-q",
                "deploy-mpc",
                "model.json",
                "--start",
                "01-08",
                "--days",
                "14",
                "--price",
                scenario,
                "--baseline",
                "--out",
                &folder,
            ],
            dir,
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let k = json(&dir.join(&folder).join("kpis.json"));
        let (mpc, base) = (&k["mpc"], &k["baseline"]);
        let f = |v: &serde_json::Value, key: &str| v[key].as_f64().unwrap();
        let per_kwh = |v: &serde_json::Value| f(v, "cost") / f(v, "energy_kwh");
        assert!(per_kwh(mpc) < per_kwh(base), "{scenario}: {mpc} {base}");
        // Without giving up comfort: at most a quarter of the thermostat's discomfort.
        assert!(
            f(mpc, "tdis_tot") <= 0.25 * f(base, "tdis_tot"),
            "{scenario}: {mpc} {base}"
        );
        // cost_tot is BOPTEST's: the cost per m2 of floor, between the
        // cheapest and dearest hour's price times ener_tot.
        let ratio = f(mpc, "cost_tot") / f(mpc, "ener_tot");
        assert!((cheapest..=dearest).contains(&ratio), "{scenario}: {ratio}");
        assert_eq!(k["settings"]["price"], scenario);
    }
}

/// The emulator exported as an FMU and driven through the importer as the
/// plant closes the same loop as the emulator in process (noise off, so
/// that the zones' order in the plant map does not change the noise draws).
#[test]
fn an_fmu_plant_closes_the_same_loop() {
    let dir = model();
    let out = fsid(&["fmu", "export-emulator", "-o", "house.fmu"], dir);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let zones = [
        "living", "kitchen", "hall", "office", "bed1", "bed2", "bed3", "bathroom", "landing",
    ];
    let mut map = String::from("floor_area = 140.0\n[outputs]\n");
    for z in zones {
        map += &format!("T_{z} = \"T_{z}\"\n");
    }
    map += "[inputs]\n";
    for z in zones {
        map += &format!("Q_{z} = \"Q_{z}\"\n");
    }
    std::fs::write(dir.join("map.toml"), &map).unwrap();
    let common = [
        "-q",
        "deploy-mpc",
        "model.json",
        "--start",
        "01-08",
        "--days",
        "2",
        "--noise",
        "0",
    ];
    let via = [
        &common[..],
        &[
            "--plant",
            "fmu:house.fmu",
            "--plant-map",
            "map.toml",
            "--out",
            "via-fmu",
        ],
    ]
    .concat();
    let out = fsid(&via, dir);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = fsid(&[&common[..], &["--out", "in-process"]].concat(), dir);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (a, b) = (
        json(&dir.join("via-fmu/kpis.json")),
        json(&dir.join("in-process/kpis.json")),
    );
    for key in ["energy_kwh", "discomfort_kelvin_hours"] {
        let (x, y) = (
            a["mpc"][key].as_f64().unwrap(),
            b["mpc"][key].as_f64().unwrap(),
        );
        assert!(
            (x - y).abs() <= 1e-6 * y.abs().max(1.0),
            "{key}: {x} through the FMU, {y} in process"
        );
    }
    // A plant map that names a variable the FMU does not have.
    std::fs::write(
        dir.join("badmap.toml"),
        map.replace("\"T_hall\"", "\"hall.T\""),
    )
    .unwrap();
    fails_with(
        &[
            "deploy-mpc",
            "model.json",
            "--plant",
            "fmu:house.fmu",
            "--plant-map",
            "badmap.toml",
            "--out",
            "bad",
        ],
        dir,
        "house.fmu: no variable `hall.T` (T_hall in the plant map)",
    );
    assert!(
        !dir.join("bad").exists(),
        "no output folder for a plant that did not start"
    );
    fails_with(
        &[
            "deploy-mpc",
            "model.json",
            "--plant",
            "fmu:house.fmu",
            "--out",
            "bad",
        ],
        dir,
        "this plant needs --plant-map",
    );
}

/// `--comfort-probability` with several values: one closed loop per
/// probability over two weeks of January and the thermostat once. The
/// curve goes the way the chance constraints push it: a higher probability
/// widens every margin (z_alpha sigma, with the same sigma: the filter's
/// covariance does not depend on the readings), so the plan keeps the zones
/// warmer, with less or equal discomfort for more or equal heat. The runs
/// are separate closed loops (each its own states and plans under the same
/// noise), so neighbours may cross by a little: up to 0.1 K h of discomfort
/// (under a third of a percent of the thermostat's 29.6 K h, a single
/// zone's dip of an hour) and 0.1 % of the heat. `tradeoff.csv` holds each
/// run's own KPIs, and the sweep's run at the default 0.9 is the single
/// run's, digit for digit (the runs side by side share nothing).
#[test]
fn the_probability_sweep_trades_discomfort_for_heat_one_run_per_probability() {
    let dir = model();
    let two_weeks = ["--start", "01-08", "--days", "14", "--baseline"];
    let sweep = [
        &["-q", "deploy-mpc", "model.json"][..],
        &two_weeks,
        &["--comfort-probability", "0.99,0.6,0.9", "--out", "sweep"],
    ]
    .concat();
    common::succeed(&sweep, dir);
    let single = [
        &["-q", "deploy-mpc", "model.json"][..],
        &two_weeks,
        &["--out", "sweep-single"],
    ]
    .concat();
    common::succeed(&single, dir);

    let text = std::fs::read_to_string(dir.join("sweep/tradeoff.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let num = |r: &[&str], name: &str| r[col(name)].parse::<f64>().unwrap();
    let names: Vec<(&str, &str)> = rows
        .iter()
        .map(|r| (r[col("controller")], r[col("comfort_probability")]))
        .collect();
    assert_eq!(
        names,
        [
            ("MPC", "0.6"),
            ("MPC", "0.9"),
            ("MPC", "0.99"),
            ("thermostat", "")
        ]
    );
    // Each row is its run's kpis.json; the thermostat's is every run's baseline.
    let keys = [
        "discomfort_kelvin_hours",
        "energy_kwh",
        "tdis_tot",
        "ener_tot",
        "cost",
        "cost_tot",
    ];
    for r in &rows[..3] {
        let k = json(&dir.join("sweep").join(r[col("folder")]).join("kpis.json"));
        let p: f64 = r[col("comfort_probability")].parse().unwrap();
        assert_eq!(k["settings"]["comfort_probability"].as_f64(), Some(p));
        for key in keys {
            assert_eq!(num(r, key), k["mpc"][key].as_f64().unwrap(), "{key} {r:?}");
            assert_eq!(
                num(&rows[3], key),
                k["baseline"][key].as_f64().unwrap(),
                "{key}"
            );
        }
        assert_eq!(num(r, "fallbacks"), 0.0);
    }
    // All but time_rat, the wall time.
    let kpis = |p: &str| {
        let mut k = json(&dir.join(p));
        for who in ["mpc", "baseline"] {
            k[who].as_object_mut().unwrap().remove("time_rat");
        }
        k
    };
    let (one, at_09) = (kpis("sweep-single/kpis.json"), kpis("sweep/p0.9/kpis.json"));
    assert_eq!(
        one["mpc"], at_09["mpc"],
        "the sweep's 0.9 is the single run"
    );
    assert_eq!(one["baseline"], at_09["baseline"]);

    let (discomfort, heat): (Vec<f64>, Vec<f64>) = rows[..3]
        .iter()
        .map(|r| (num(r, "discomfort_kelvin_hours"), num(r, "energy_kwh")))
        .unzip();
    for i in 0..2 {
        assert!(
            discomfort[i + 1] <= discomfort[i] + 0.1,
            "discomfort {discomfort:?}"
        );
        assert!(heat[i + 1] >= heat[i] * (1.0 - 1e-3), "heat {heat:?}");
    }
    // The ends of the curve differ plainly: the sweep measures something.
    assert!(discomfort[0] > discomfort[2] + 1.0, "{discomfort:?}");
    assert!(heat[2] > heat[0] * 1.005, "{heat:?}");
    // Below the thermostat on both at the default.
    assert!(discomfort[1] < num(&rows[3], "discomfort_kelvin_hours"));
    assert!(heat[1] < num(&rows[3], "energy_kwh"));

    let report = std::fs::read_to_string(dir.join("sweep/report.html")).unwrap();
    assert!(report.contains("Discomfort against heat, one MPC run per comfort probability"));
    assert!(report.contains("P = 0.99") && report.contains("thermostat: "));
    assert!(
        report.contains("p0.6/report.html"),
        "links each run's report"
    );
    assert!(dir.join("sweep/p0.6/report.html").is_file());
    assert!(dir.join("sweep/tradeoff.svg").is_file());

    // A probability outside (0.5, 1), or one given twice: command-line mistakes.
    fails_with_code(
        &["deploy-mpc", "model.json", "--comfort-probability", "0.6,1"],
        dir,
        "expected a probability in (0.5, 1)",
        2,
    );
    fails_with_code(
        &[
            "deploy-mpc",
            "model.json",
            "--comfort-probability",
            "0.9,0.6,0.9",
        ],
        dir,
        "--comfort-probability: 0.9 is given twice",
        2,
    );
}

/// `--disturbance integrating`: the controller's model carries a state
/// `Qd_<zone>` per zone, which the record shows with its sigma, and
/// kpis.json echoes the setting; an unknown value is refused before the loop.
#[test]
fn the_disturbance_state_is_recorded_per_zone() {
    let dir = model();
    let out = fsid(
        &[
            "-q",
            "deploy-mpc",
            "model.json",
            "--disturbance",
            "integrating",
            "--start",
            "01-08",
            "--days",
            "2",
            "--out",
            "disturbance",
        ],
        dir,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let k = json(&dir.join("disturbance/kpis.json"));
    assert_eq!(k["settings"]["disturbance"], "integrating");
    assert_eq!(k["mpc"]["fallbacks"], 0);
    let (header, rows) = common::csv(&dir.join("disturbance/closed_loop.csv"));
    let states: Vec<&String> = header.iter().filter(|c| c.starts_with("x_Qd_")).collect();
    assert_eq!(states.len(), 9, "{header:?}");
    assert!(header.iter().any(|c| c == "sigma_Qd_living"));
    let i = header.iter().position(|c| c == "x_Qd_living").unwrap();
    assert!(rows.iter().all(|r| r[i].is_finite()));
    let out = fsid(
        &[
            "deploy-mpc",
            "model.json",
            "--disturbance",
            "bias",
            "--out",
            "x",
        ],
        dir,
    );
    assert!(!out.status.success());
    assert!(!dir.join("x").exists());
}
