//! The validation part of the report: what `fsid validate` scored per zone
//! (written to `validate.json` as [`ZoneReport`]), the measured and
//! simulated temperatures over the validation window with calendar dates,
//! whole and one week (the first of the window unless `--report-week` says
//! otherwise) with the zones as small multiples, and the interactive chart
//! of every zone. validate hands its numbers here; nothing here reads back.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Result;

use super::chart::{css, Chart, Series};
use super::{number as f, Html};
use crate::calendar::Clock;
use crate::outputs::file_stem;
use crate::plots::{self, Line, Panel};

pub use fsid_app::validate::{Truth, ZoneReport};

/// One zone over the validation window.
pub struct ZoneSeries {
    pub zone: String,
    pub measured: Vec<f64>,
    pub simulated: Vec<f64>,
}

/// A validation as the report shows it.
pub struct Validation {
    pub zones: BTreeMap<String, ZoneReport>,
    pub clock: Clock,
    /// s, the data file's times of the validation window.
    pub time: Vec<f64>,
    pub series: Vec<ZoneSeries>,
    /// The first second of the week shown.
    pub week: f64,
}

impl Validation {
    fn week_rows(&self) -> std::ops::Range<usize> {
        let a = self.time.partition_point(|t| *t < self.week);
        let b = self
            .time
            .partition_point(|t| *t < self.week + 7.0 * 86_400.0);
        a..b
    }

    /// The simulation figures of every zone, whole and for the week, into `dir`.
    pub fn figures(&self, dir: &Path) -> Result<()> {
        for s in &self.series {
            plots::simulation(
                &dir.join(format!("{}_simulation.svg", file_stem(&s.zone))),
                &self.clock,
                &format!("{}: measured and simulated (validation)", s.zone),
                &self.time,
                &s.measured,
                &s.simulated,
            )?;
        }
        let rows = self.week_rows();
        if rows.len() < 2 {
            return Ok(());
        }
        let panels: Vec<Panel> = self
            .series
            .iter()
            .map(|s| Panel {
                title: s.zone.clone(),
                y_desc: "T [degC]",
                // The measurement drawn last, over the simulation.
                lines: vec![
                    Line {
                        label: "simulated".into(),
                        values: &s.simulated[rows.clone()],
                        colour: plotters::style::RED,
                    },
                    Line {
                        label: "measured".into(),
                        values: &s.measured[rows.clone()],
                        colour: plotters::style::BLACK,
                    },
                ],
                band: None,
            })
            .collect();
        let columns = if panels.len() > 4 {
            3
        } else {
            panels.len().clamp(1, 2)
        };
        plots::small_multiples(
            &dir.join("week_simulation.svg"),
            &self.clock,
            &self.time[rows],
            &panels,
            columns,
        )
    }

    /// The scores, the interactive chart and the figures from `dir`.
    pub fn section(&self, html: &mut Html, dir: &Path) -> Result<()> {
        html.heading("Validation: RMSE and residuals (the paper's figure 4)");
        if let (Some(a), Some(b)) = (self.time.first(), self.time.last()) {
            html.paragraph(&format!(
                "The validation window: {} to {}, times in {}.",
                self.clock.datetime(*a),
                self.clock.datetime(*b),
                self.clock.zone()
            ));
        }
        score_table(html, &self.zones);
        html.figure(&dir.join("rmse.svg"), "Figure 4: RMSE per zone")?;
        html.heading(
            "Measured and simulated: drag to zoom, click a zone in the legend to hide or show it",
        );
        html.chart(self.chart(), &self.clock);
        html.figure(
            &dir.join("week_simulation.svg"),
            &format!(
                "Measured (black) and simulated (red), the week from {}",
                self.clock.date(self.week)
            ),
        )?;
        for zone in self.zones.keys() {
            let stem = file_stem(zone);
            html.figure(
                &dir.join(format!("{stem}_simulation.svg")),
                &format!("{zone}: measured and simulated over the validation window"),
            )?;
            html.figure(
                &dir.join(format!("{stem}_acf.svg")),
                &format!("{zone}: autocorrelation of the one-step residuals"),
            )?;
            html.figure(
                &dir.join(format!("{stem}_cpgram.svg")),
                &format!("{zone}: cumulated periodogram"),
            )?;
        }
        Ok(())
    }

    fn chart(&self) -> Chart {
        let mut series = Vec::new();
        for (i, s) in self.series.iter().enumerate() {
            let colour = css(plots::colour(i));
            series.push(Series {
                label: format!("{} measured", s.zone),
                values: s.measured.clone(),
                colour: colour.clone(),
                show: i == 0,
                dashed: false,
                stepped: false,
            });
            series.push(Series {
                label: format!("{} simulated", s.zone),
                values: s.simulated.clone(),
                colour,
                show: i == 0,
                dashed: true,
                stepped: false,
            });
        }
        Chart {
            title: "Measured (solid) and simulated (dashed) over the validation window; the other zones in the legend".into(),
            unit: "degC".into(),
            time: self.time.clone(),
            series,
            bars: false,
            group: "validation".into(),
            height: 320,
        }
    }
}

fn score_table(html: &mut Html, zones: &BTreeMap<String, ZoneReport>) {
    let rows: Vec<Vec<String>> = zones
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
}
