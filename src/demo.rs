//! `fsid demo`: the paper's whole example on the shipped defaults (the
//! nine-zone house, the Uccle TMY), one command: excite January, fit every
//! zone with cross-validation and aggregate, validate, then run the MPC and
//! the thermostat baseline. Writes every step's files into `--out` and one
//! `report.html`, and prints the headline figures.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Result;
use identify::Settings;

use crate::deploy;
use crate::excite::{self, ExciteArgs};
use crate::fit::{self, FitArgs};
use crate::outputs::OutDir;
use crate::report::{self, Html};
use crate::table::ReadOptions;
use crate::validate::{self, ValidateArgs};

pub struct DemoArgs {
    /// Two weeks of closed loop at 30-minute steps instead of four winter months.
    pub quick: bool,
    pub out: PathBuf,
    pub quiet: bool,
}

/// The demo into a temporary sibling of `--out` (refused there if `--out`
/// holds anything fsid did not write), put in place when done, or when it
/// stopped after the excitation data were written (its error says so).
pub fn run(args: DemoArgs) -> Result<()> {
    let staged = OutDir::begin(&args.out)?;
    let result = steps(&args, staged.path());
    if result.is_ok() || staged.path().join("january.csv").is_file() {
        staged.finish()?;
    }
    let seconds = result?;
    println!(
        "wrote {} in {seconds:.1} s",
        args.out.join("report.html").display()
    );
    Ok(())
}

/// Every step into `out`, `report.html` last; the seconds it took.
fn steps(args: &DemoArgs, out: &Path) -> Result<f64> {
    let clock = Instant::now();
    let (data, model) = (out.join("january.csv"), out.join("model.json"));
    say(
        args,
        "1/4 excite: January on the nine-zone house, the hysteresis thermostat, 15-minute samples",
    );
    excite::run(ExciteArgs {
        start_day: 1.0,
        days: 31.0,
        step: 900.0,
        seed: 0,
        noise: 0.3,
        building: None,
        plant: "emulator".into(),
        plant_map: None,
        weather: None,
        weather_hold: false,
        sensor: "living".into(),
        band: (21.0, 23.0),
        power: 3000.0,
        output: data.clone(),
        quiet: args.quiet,
    })?;
    let fitted = Instant::now();
    say(
        args,
        "2/4 fit: six structures per zone, two weeks to train, two to validate",
    );
    fit::run(FitArgs {
        data: data.clone(),
        read: ReadOptions::default(),
        time_unit: 1.0,
        zones: vec![],
        structures: vec![],
        structure_files: vec![],
        envelope_aperture: false,
        coupled: false,
        settings: Settings::default(),
        train: None,
        validate: None,
        select: None,
        alpha: 0.05,
        gain_columns: vec![],
        x0_sigma: identify::model::P0.sqrt(),
        holds: vec![],
        gains: identify::gains::Profile::None,
        truth_building: None,
        output: model.clone(),
        quiet: args.quiet,
    })?;
    let fit_seconds = fitted.elapsed().as_secs_f64();
    say(args, "3/4 validate");
    let validated = validate::run(ValidateArgs {
        model: model.clone(),
        data,
        read: ReadOptions::default(),
        time_unit: 1.0,
        from: None,
        to: None,
        in_sample: false,
        out: Some(out.join("validate")),
        report_week: None,
        quiet: args.quiet,
    })?;
    say(
        args,
        if args.quick {
            "4/4 deploy-mpc: 8 to 22 January, 30-minute steps over a day ahead, and the thermostat"
        } else {
            "4/4 deploy-mpc: 1 December to 31 March, hourly steps over a day ahead (the paper's), and the thermostat"
        },
    );
    let mut d = crate::deploy_defaults(&model, &out.join("mpc"))?;
    d.baseline = true;
    d.quiet = args.quiet;
    if args.quick {
        d.start = 7.0 * 86_400.0;
        d.days = 14.0;
        d.mpc.step = 1800.0;
        d.mpc.horizon = 48;
    }
    let deployed = crate::deploy_staged(d)?;
    let m = validate::read_model(&model)?;
    let mut html = Html::new("fsid demo: the nine-zone house from identification data to MPC");
    report::fit_section(&mut html, &m);
    validated.section(&mut html, &out.join("validate"))?;
    deployed.report.section(&mut html, &out.join("mpc"))?;
    report::fit_details(&mut html, &m);
    let report = out.join("report.html");
    html.write(&report)?;
    let states = m.aggregate.as_ref().map_or(0, |a| a.n_states);
    let chosen: Vec<String> = m
        .zones
        .iter()
        .map(|(z, v)| format!("{z} {}", v.chosen))
        .collect();
    println!(
        "structures: {} ({states} states in all), fitted in {fit_seconds:.1} s",
        chosen.join(", ")
    );
    println!("{:<10} {:>10} {:>10}", "zone", "RMSE sim", "updated");
    for (zone, r) in &validated.zones {
        println!(
            "{zone:<10} {:>10.3} {:>10.3}",
            r.rmse_sim_validation, r.rmse_kalman_updated
        );
    }
    print!("{}", deploy::summary(&deployed));
    Ok(clock.elapsed().as_secs_f64())
}

fn say(args: &DemoArgs, what: &str) {
    if !args.quiet {
        eprintln!("{what}");
    }
}
