//! The HTML report: one self-contained file per run of `demo`, `validate`
//! and `deploy-mpc`, with the plots inlined (the SVGs the run wrote), the
//! tables, and the settings and versions that made them. No script, no
//! external resource: it opens anywhere, offline, and survives being mailed.

use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

use anyhow::{Context, Result};
use mpc::kpi::Kpis;

use crate::modelfile::{write_file_atomic, ModelFile};
use crate::validate::ZoneReport;

pub struct Html {
    title: String,
    body: String,
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

impl Html {
    pub fn new(title: &str) -> Self {
        Self {
            title: title.to_string(),
            body: String::new(),
        }
    }

    pub fn heading(&mut self, text: &str) {
        let _ = writeln!(self.body, "<h2>{}</h2>", escape(text));
    }

    pub fn paragraph(&mut self, text: &str) {
        let _ = writeln!(self.body, "<p>{}</p>", escape(text));
    }

    pub fn table(&mut self, header: &[&str], rows: &[Vec<String>]) {
        self.body += "<table>\n<tr>";
        for h in header {
            let _ = write!(self.body, "<th>{}</th>", escape(h));
        }
        self.body += "</tr>\n";
        for r in rows {
            self.body += "<tr>";
            for c in r {
                let _ = write!(self.body, "<td>{}</td>", escape(c));
            }
            self.body += "</tr>\n";
        }
        self.body += "</table>\n";
    }

    /// Inlines an SVG the run wrote; a plot that was skipped (nothing to draw) is said so.
    pub fn figure(&mut self, svg: &Path, caption: &str) -> Result<()> {
        if !svg.exists() {
            self.paragraph(&format!("{caption}: not drawn (nothing finite to draw)."));
            return Ok(());
        }
        let text = std::fs::read_to_string(svg)
            .with_context(|| format!("{}: cannot read the plot", svg.display()))?;
        let _ = writeln!(
            self.body,
            "<figure>{text}<figcaption>{}</figcaption></figure>",
            escape(caption)
        );
        Ok(())
    }

    /// Writes the page, with the version and command line that made it.
    pub fn write(self, path: &Path) -> Result<()> {
        let command: Vec<String> = std::env::args().collect();
        let page = format!(
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{title}</title>\n<style>{STYLE}</style></head>\n<body><h1>{title}</h1>\n{body}<footer>fsid {version}; <code>{command}</code></footer></body></html>\n",
            title = escape(&self.title),
            body = self.body,
            version = env!("CARGO_PKG_VERSION"),
            command = escape(&command.join(" ")),
        );
        write_file_atomic(path, page.as_bytes())
    }
}

const STYLE: &str = "body{font-family:sans-serif;max-width:1040px;margin:2em auto;color:#222}\
table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}\
th{background:#eee}td:first-child{text-align:left}figure{margin:1em 0}svg{max-width:100%;height:auto}\
figcaption{color:#555;font-size:90%}footer{margin-top:3em;color:#777;font-size:85%}";

fn f(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        "-".into()
    }
}

/// The chosen structure of every zone and its validation scores.
pub fn fit_section(html: &mut Html, model: &ModelFile) {
    html.heading("Identification: the structure chosen per zone");
    let rows: Vec<Vec<String>> = model
        .zones
        .iter()
        .map(|(zone, z)| {
            let a = z.chosen_attempt();
            vec![
                zone.clone(),
                a.structure.clone(),
                a.n_states.to_string(),
                f(a.scores.rmse_sim_validation, 3),
                f(a.seconds, 2),
            ]
        })
        .collect();
    html.table(
        &[
            "zone",
            "structure",
            "states",
            "RMSE sim. validation [K]",
            "fit [s]",
        ],
        &rows,
    );
    if let Some(agg) = &model.aggregate {
        html.paragraph(&format!(
            "The aggregate controller model has {} states; controllable (PBH test): {}.",
            agg.n_states, agg.controllability.controllable
        ));
    }
}

/// The paper's figure 4 and the residual diagnostics, from `fsid validate --out DIR`.
pub fn validate_section(
    html: &mut Html,
    dir: &Path,
    reports: &BTreeMap<String, ZoneReport>,
) -> Result<()> {
    html.heading("Validation: RMSE and residuals (the paper's figure 4)");
    let rows: Vec<Vec<String>> = reports
        .iter()
        .map(|(zone, r)| {
            vec![
                zone.clone(),
                r.structure.clone(),
                f(r.rmse_sim_train, 3),
                f(r.rmse_sim_validation, 3),
                f(r.rmse_one_step, 3),
                f(r.rmse_kalman_updated, 3),
                f(r.ljung_box.p_value, 3),
                f(r.ncpbes, 4),
            ]
        })
        .collect();
    html.table(
        &[
            "zone",
            "structure",
            "sim. train [K]",
            "sim. validation [K]",
            "one-step [K]",
            "Kalman updated [K]",
            "Ljung-Box p",
            "nCPBES",
        ],
        &rows,
    );
    html.figure(&dir.join("rmse.svg"), "Figure 4: RMSE per zone")?;
    for zone in reports.keys() {
        html.figure(
            &dir.join(format!(
                "{}_simulation.svg",
                crate::outputs::file_stem(zone)
            )),
            &format!("{zone}: measured and simulated over the validation window"),
        )?;
        html.figure(
            &dir.join(format!("{}_acf.svg", crate::outputs::file_stem(zone))),
            &format!("{zone}: autocorrelation of the one-step residuals"),
        )?;
        html.figure(
            &dir.join(format!("{}_cpgram.svg", crate::outputs::file_stem(zone))),
            &format!("{zone}: cumulated periodogram"),
        )?;
    }
    Ok(())
}

/// The KPIs against the baseline and figures 5 to 7, from `fsid deploy-mpc --out DIR`.
pub fn deploy_section(
    html: &mut Html,
    dir: &Path,
    mpc: &Kpis,
    baseline: Option<&Kpis>,
    settings: &[(String, String)],
) -> Result<()> {
    html.heading("Closed loop: the MPC against the emulator");
    let row = |name: &str, k: &Kpis| {
        vec![
            name.to_string(),
            f(k.discomfort_kelvin_hours, 1),
            f(k.tdis_tot, 2),
            f(k.energy_kwh, 1),
            f(k.ener_tot, 2),
            f(k.cost_tot, 3),
            format!("{:.2e}", k.time_rat),
            k.fallbacks.to_string(),
        ]
    };
    let mut rows = vec![row("MPC", mpc)];
    if let Some(b) = baseline {
        rows.push(row("thermostat", b));
    }
    html.table(
        &[
            "controller",
            "discomfort [K h]",
            "tdis_tot [K h/zone]",
            "heat [kWh]",
            "ener_tot [kWh/m2]",
            "cost_tot [/m2]",
            "time_rat",
            "fallbacks",
        ],
        &rows,
    );
    html.paragraph(&format!("{:.1} days; KPIs with BOPTEST's definitions, integrated every minute over the true temperatures.", mpc.days));
    let settings: Vec<Vec<String>> = settings
        .iter()
        .map(|(k, v)| vec![k.clone(), v.clone()])
        .collect();
    html.table(&["setting", "value"], &settings);
    html.figure(&dir.join("fig5_closed_loop.svg"), "Figure 5: zone temperatures with the comfort bounds, ambient temperature, heat per zone and irradiance")?;
    html.figure(
        &dir.join("fig6_kalman_gain.svg"),
        "Figure 6: the Kalman gain elements over the first three days",
    )?;
    html.figure(&dir.join("fig7_observer.svg"), "Figure 7: truth, measurement, one-step prediction and Kalman update with its +-1 sigma band")
}
