//! `fsid deploy-mpc --comfort-probability P1,P2,...`: the discomfort/energy
//! trade-off of the chance constraints. One closed loop per probability
//! (side by side over the cores where the plant is in process and memory
//! allows), the thermostat baseline once; each run's own outputs in
//! `p<P>/` (as a single run writes them, the baseline's KPIs beside its
//! own), `tradeoff.csv` with a row per probability and the thermostat, and
//! a report that opens with the trade-off figure and then shows the run
//! nearest the default probability in full.

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{anyhow, Context, Result};
use mpc::kpi::Kpis;
use mpc::settings::MpcSettings;
use mpc::simulation::Record;

use crate::deploy::{close_loop, report_week, DeployArgs, Looped, Setup};
use crate::report::number as f;

/// What a sweep leaves for the summary.
pub struct Swept {
    /// Per probability, ascending: the probability and its MPC's KPIs.
    pub runs: Vec<(f64, Kpis)>,
    pub baseline: Option<Kpis>,
    pub seconds: f64,
}

/// One job of the pool: a probability's MPC, or the thermostat.
enum Job {
    Mpc(f64),
    Baseline,
}

/// What a job hands back.
enum Done {
    Mpc(Box<Looped>),
    Baseline(Box<(Record, Kpis)>),
}

use fsid_app::sweep::featured;
pub use fsid_app::sweep::folder;

/// Runs the sweep over `probabilities` (ascending, distinct: the command line checks).
pub fn run(args: DeployArgs, probabilities: &[f64]) -> Result<Swept> {
    let clock = Instant::now();
    let week = report_week(&args)?;
    let setup = Setup::new(&args)?;
    let mut jobs: Vec<Job> = probabilities.iter().map(|&p| Job::Mpc(p)).collect();
    if args.baseline {
        jobs.push(Job::Baseline);
    }
    let threads = threads(&setup, &args, jobs.len());
    tracing::debug!(threads, jobs = jobs.len(), "the sweep's pool");
    let total = probabilities.len() * setup.steps(&args)
        + if args.baseline {
            (args.days * 1440.0) as usize
        } else {
            0
        };
    let bar = crate::progress::bar(total, "MPC per probability", args.quiet);
    let done = pool(&jobs, threads, &|job| {
        let tick = &mut || bar.inc(1);
        match job {
            Job::Mpc(p) => {
                let sim = setup.mpc_simulation(&with_probability(&args, *p))?;
                Ok(Done::Mpc(Box::new(close_loop(sim, tick))))
            }
            Job::Baseline => Ok(Done::Baseline(Box::new(setup.run_baseline(&args, tick)?))),
        }
    })?;
    bar.finish_and_clear();
    let mut looped = Vec::new();
    let mut baseline = None;
    for d in done {
        match d {
            Done::Mpc(l) => looped.push(*l),
            Done::Baseline(b) => baseline = Some(*b),
        }
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("{}: cannot create the folder", args.out.display()))?;
    let featured = featured(probabilities);
    let mut runs = Vec::new();
    let mut shown = None;
    for (&p, l) in probabilities.iter().zip(looped) {
        let a = DeployArgs {
            out: args.out.join(folder(p)),
            ..with_probability(&args, p)
        };
        std::fs::create_dir_all(&a.out)
            .with_context(|| format!("{}: cannot create the folder", a.out.display()))?;
        let d = setup
            .finish(&a, l, baseline.clone(), week)
            .with_context(|| format!("--comfort-probability {p}"))?;
        runs.push((p, d.mpc.clone()));
        if p == featured {
            shown = Some(d.report);
        }
    }
    let baseline = baseline.map(|(_, k)| k);
    write_tradeoff(&args.out.join("tradeoff.csv"), &runs, baseline.as_ref())?;
    figure(&args.out, &runs, baseline.as_ref())?;
    if let Some(report) = shown {
        page(&args, &runs, baseline.as_ref(), featured, &report)?;
    }
    Ok(Swept {
        runs,
        baseline,
        seconds: clock.elapsed().as_secs_f64(),
    })
}

fn with_probability(args: &DeployArgs, p: f64) -> DeployArgs {
    DeployArgs {
        mpc: MpcSettings {
            comfort_probability: p,
            ..args.mpc.clone()
        },
        quiet: true,
        ..args.clone()
    }
}

/// Threads for the pool (`fsid_app::sweep::threads`): the cores, the jobs
/// and the memory the runs take together bound them.
fn threads(setup: &Setup, args: &DeployArgs, jobs: usize) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    fsid_app::sweep::threads(setup.in_process(), setup.memory(args), jobs, cores)
}

/// Runs every job on `threads` threads; the results in the jobs' order,
/// or the first job's error.
fn pool(
    jobs: &[Job],
    threads: usize,
    work: &(dyn Fn(&Job) -> Result<Done> + Sync),
) -> Result<Vec<Done>> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<Done>>>> =
        Mutex::new((0..jobs.len()).map(|_| None).collect());
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(job) = jobs.get(i) else { break };
                let r = work(job);
                results.lock().expect("no worker panics holding it")[i] = Some(r);
            });
        }
    });
    results
        .into_inner()
        .expect("no worker panics holding it")
        .into_iter()
        .map(|r| r.unwrap_or_else(|| Err(anyhow!("a run of the sweep did not finish"))))
        .collect()
}

/// `tradeoff.csv`: a row per probability, then the thermostat's (no probability).
fn write_tradeoff(path: &Path, runs: &[(f64, Kpis)], baseline: Option<&Kpis>) -> Result<()> {
    let text = fsid_app::sweep::tradeoff_csv(runs, baseline);
    crate::outputs::write_file_atomic(path, text.as_bytes())
}

fn figure(out: &Path, runs: &[(f64, Kpis)], baseline: Option<&Kpis>) -> Result<()> {
    let curve: Vec<(String, f64, f64)> = runs
        .iter()
        .map(|(p, k)| (format!("P = {p}"), k.energy_kwh, k.discomfort_kelvin_hours))
        .collect();
    crate::plots::tradeoff(
        &out.join("tradeoff.svg"),
        "Discomfort against heat, one MPC run per comfort probability",
        ("heat [kWh]", "discomfort [K h]"),
        (&curve, plotters::style::RGBColor(31, 119, 180)),
        baseline.map(|k| {
            (
                "thermostat",
                k.energy_kwh,
                k.discomfort_kelvin_hours,
                plotters::style::RGBColor(255, 127, 14),
            )
        }),
    )
}

/// The page: the trade-off, then the featured run's section.
fn page(
    args: &DeployArgs,
    runs: &[(f64, Kpis)],
    baseline: Option<&Kpis>,
    featured: f64,
    report: &crate::report::deploy::ClosedLoop,
) -> Result<()> {
    let mut html = crate::report::Html::new(&format!(
        "fsid deploy-mpc: {}, over the comfort probability",
        args.model.display()
    ));
    html.heading("The trade-off: discomfort against heat over --comfort-probability");
    html.figure(
        &args.out.join("tradeoff.svg"),
        "Discomfort against heat over the whole run, one MPC run per comfort probability (the chance constraints' P), the thermostat baseline as the reference (triangle)",
    )?;
    let relative = |v: f64, of: Option<f64>| of.map_or("-".into(), |b| f(v / b, 3));
    let mut rows: Vec<Vec<String>> = runs
        .iter()
        .map(|(p, k)| {
            vec![
                format!("MPC, P = {p}"),
                f(k.discomfort_kelvin_hours, 1),
                f(k.energy_kwh, 1),
                relative(
                    k.discomfort_kelvin_hours,
                    baseline.map(|b| b.discomfort_kelvin_hours),
                ),
                relative(k.energy_kwh, baseline.map(|b| b.energy_kwh)),
                f(k.cost, 2),
                k.fallbacks.to_string(),
                format!("{}/report.html", folder(*p)),
            ]
        })
        .collect();
    if let Some(b) = baseline {
        rows.push(vec![
            "thermostat".into(),
            f(b.discomfort_kelvin_hours, 1),
            f(b.energy_kwh, 1),
            "1".into(),
            "1".into(),
            f(b.cost, 2),
            b.fallbacks.to_string(),
            "-".into(),
        ]);
    }
    html.table(
        &[
            "controller",
            "discomfort [K h]",
            "heat [kWh]",
            "discomfort / thermostat's",
            "heat / thermostat's",
            "cost",
            "fallbacks",
            "its report",
        ],
        &rows,
    );
    html.paragraph(&format!(
        "The numbers are in tradeoff.csv; each run's record, KPIs and report are in its folder. Below, the run at P = {featured} in full."
    ));
    report.section(&mut html, &args.out.join(folder(featured)))?;
    html.write(&args.out.join("report.html"))
}

/// The headline figures of a sweep, as the terminal shows them.
pub fn summary(s: &Swept) -> String {
    let row = |name: &str, k: &Kpis| {
        format!(
            "{name:<14} {:>12.1} {:>10.1} {:>10.2} {:>9}\n",
            k.discomfort_kelvin_hours, k.energy_kwh, k.cost, k.fallbacks
        )
    };
    let mut text = format!(
        "{:<14} {:>12} {:>10} {:>10} {:>9}\n{:<14} {:>12} {:>10} {:>10} {:>9}\n",
        "", "discomfort", "energy", "cost", "fallbacks", "", "[K h]", "[kWh]", "", ""
    );
    for (p, k) in &s.runs {
        text += &row(&format!("MPC, P = {p}"), k);
    }
    if let Some(b) = &s.baseline {
        text += &row("thermostat", b);
    }
    text
}
