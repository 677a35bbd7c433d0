//! The HTML report: one self-contained file per run of `demo`, `validate`
//! and `deploy-mpc`, with the plots inlined (the SVGs the run wrote, kept
//! for print), interactive charts where time series are long (uPlot,
//! embedded: zoom, hover, legend), the tables, and the settings and
//! versions that made them. No external resource: it opens anywhere,
//! offline, and survives being mailed. The commands hand their numbers to
//! the submodules here; the report imports none of the commands.

pub mod chart;
pub mod closed_loop;
pub mod deploy;
pub mod settings;
pub mod validation;

use std::fmt::Write;
use std::path::Path;

use anyhow::{Context, Result};

use crate::modelfile::{write_file_atomic, ModelFile};

pub struct Html {
    title: String,
    body: String,
    /// Whether the page holds interactive charts (and so needs uPlot).
    charts: bool,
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
            charts: false,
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

    /// An interactive chart, drawn by the page's script from the numbers inlined here.
    pub fn chart(&mut self, chart: chart::Chart, clock: &crate::calendar::Clock) {
        self.charts = true;
        let chart = chart.thinned(chart::MAX_ROWS);
        let _ = writeln!(
            self.body,
            "<div class=\"chart\"><script type=\"application/json\">{}</script></div>",
            chart.to_json(clock)
        );
    }

    /// The page, with the version and command line that made it.
    fn page(&self) -> String {
        let command: Vec<String> = std::env::args().collect();
        let (head, script) = if self.charts {
            (
                format!(
                    "<style>{}</style><style>{}</style>",
                    chart::UPLOT_CSS,
                    chart::STYLE
                ),
                format!(
                    "<script>{}</script>\n<script>{}</script>\n",
                    chart::UPLOT_JS,
                    chart::SCRIPT
                ),
            )
        } else {
            (String::new(), String::new())
        };
        format!(
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{title}</title>\n<style>{STYLE}</style>{head}</head>\n<body><h1>{title}</h1>\n{body}<footer>fsid {version}; <code>{command}</code></footer>\n{script}</body></html>\n",
            title = escape(&self.title),
            body = self.body,
            version = env!("CARGO_PKG_VERSION"),
            command = escape(&command.join(" ")),
        )
    }

    /// Writes the page.
    pub fn write(self, path: &Path) -> Result<()> {
        write_file_atomic(path, self.page().as_bytes())
    }
}

const STYLE: &str = "body{font-family:sans-serif;max-width:1040px;margin:2em auto;color:#222}\
table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}\
th{background:#eee}td:first-child{text-align:left}figure{margin:1em 0}svg{max-width:100%;height:auto}\
figcaption{color:#555;font-size:90%}footer{margin-top:3em;color:#777;font-size:85%}";

/// A number for a table, `-` when there is none.
pub fn number(v: f64, digits: usize) -> String {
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
                number(a.scores.rmse_sim_validation, 3),
                number(a.seconds, 2),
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

/// Per zone, the chosen structure's parameters with their 95 % confidence
/// intervals (value +- 1.96 standard errors from the Hessian), and every
/// structure tried with the numbers the selection compared.
pub fn fit_details(html: &mut Html, model: &ModelFile) {
    html.heading("Identification: parameters with 95 % confidence intervals");
    for (zone, z) in &model.zones {
        let a = z.chosen_attempt();
        let rows: Vec<Vec<String>> = a
            .parameters
            .iter()
            .map(|(name, p)| parameter_row(name, p))
            .collect();
        html.paragraph(&format!("{zone}: {} ({} states)", a.structure, a.n_states));
        html.table(
            &[
                "parameter",
                "value",
                "95 % from",
                "95 % to",
                "+- [%]",
                "note",
            ],
            &rows,
        );
    }
    html.heading("Identification: the structures tried and the one chosen");
    for (zone, z) in &model.zones {
        html.paragraph(&format!(
            "{zone}: chosen {} by {}; nesting {}.",
            z.chosen,
            z.criterion,
            if z.nesting_ok {
                "consistent (no structure fits worse than one it nests)"
            } else {
                "NOT consistent (see the flags)"
            }
        ));
        let rows: Vec<Vec<String>> = z
            .attempts
            .iter()
            .map(|a| {
                vec![
                    a.structure.clone(),
                    a.n_states.to_string(),
                    a.n_parameters.to_string(),
                    number(a.log_likelihood, 1),
                    number(a.aic, 1),
                    number(a.bic, 1),
                    number(a.scores.rmse_sim_validation, 3),
                    a.flags.len().to_string(),
                    if a.structure == z.chosen {
                        "chosen"
                    } else {
                        ""
                    }
                    .into(),
                ]
            })
            .collect();
        html.table(
            &[
                "structure",
                "states",
                "parameters",
                "ln L",
                "AIC",
                "BIC",
                "RMSE sim. validation [K]",
                "flags",
                "",
            ],
            &rows,
        );
    }
}

/// A parameter's unit as a reader uses it, and the factor from SI to it:
/// capacities in kWh/K (the stored J/K over 3.6e6), the rest as stored.
fn parameter_unit(name: &str) -> (&'static str, f64) {
    let starts = |p: &str| name.starts_with(p);
    if starts("C") {
        ("kWh/K", 1.0 / 3.6e6)
    } else if starts("R") {
        ("K/W", 1.0)
    } else if starts("A") {
        ("m2", 1.0)
    } else if starts("x0_") {
        ("degC", 1.0)
    } else if name == "sigma_y" {
        ("K", 1.0)
    } else if starts("sigma_") {
        ("K/s^0.5", 1.0)
    } else {
        ("", 1.0)
    }
}

fn parameter_row(name: &str, p: &identify::estimate::Parameter) -> Vec<String> {
    let (unit, k) = parameter_unit(name);
    let (from, to, rel) = match p.std_err {
        Some(se) if se.is_finite() => (
            k * (p.value - 1.96 * se),
            k * (p.value + 1.96 * se),
            100.0 * 1.96 * se / p.value.abs(),
        ),
        _ => (f64::NAN, f64::NAN, f64::NAN),
    };
    let note = if p.fixed {
        "fixed"
    } else if p.at_bound {
        "at a bound"
    } else {
        ""
    };
    let g = |v: f64| {
        if v.is_finite() {
            format!("{v:.4e}")
        } else {
            "-".into()
        }
    };
    vec![
        name.to_string(),
        unit.into(),
        g(k * p.value),
        g(from),
        g(to),
        number(rel, 1),
        note.into(),
    ]
}
