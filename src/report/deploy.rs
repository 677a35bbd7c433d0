//! The closed-loop part of the report, from what `fsid deploy-mpc` hands
//! over (its records, KPIs and settings): the figures written as SVG beside
//! the record (the whole run decimated, a readable week with the zones as
//! small multiples, daily heat and discomfort per controller, the
//! comfort-energy plane, the occupied hours against the bound, the paper's
//! figures 6 and 7) and the section of the HTML page, whose interactive
//! charts hold every sample.

use fsid_base::signals::Kind;
use std::path::Path;

use anyhow::Result;
use mpc::comfort::ComfortSchedule;
use mpc::kpi::Kpis;
use mpc::simulation::Record;
use plotters::style::{RGBColor, BLACK};

use super::chart::{css, Chart, Series};
use super::closed_loop::{quantiles, worst_week, Daily, Trace};
use super::{number as f, Html};
use crate::calendar::Clock;
use crate::plots::{self, Band, Boxes, Line, Panel};

const GREY: RGBColor = RGBColor(150, 150, 150);
const MPC_COLOUR: RGBColor = RGBColor(31, 119, 180);
const THERMOSTAT_COLOUR: RGBColor = RGBColor(255, 127, 14);

/// A deploy-mpc run as the report shows it.
pub struct ClosedLoop {
    pub zones: Vec<String>,
    pub states: Vec<String>,
    pub clock: Clock,
    pub mpc: Trace,
    pub mpc_daily: Daily,
    /// The MPC's record (the observer's columns for figures 6 and 7).
    pub record: Record,
    pub mpc_kpis: Kpis,
    /// The thermostat's run on the MPC's time grid, its days (as recorded)
    /// and KPIs.
    pub baseline: Option<(Trace, Daily, Kpis)>,
    /// Per zone, the quantiles of the thermostat's occupied margins, as recorded.
    pub baseline_occupied: Vec<Option<[f64; 5]>>,
    /// The first second of the week shown.
    pub week: f64,
    pub settings: Vec<(String, String)>,
}

/// What deploy-mpc hands over.
pub struct Inputs<'a> {
    pub zones: &'a [String],
    pub states: &'a [String],
    pub comfort: &'a ComfortSchedule,
    /// Hours ahead of UTC of the weather file's standard time.
    pub utc_offset: f64,
    pub record: Record,
    pub kpis: Kpis,
    pub baseline: Option<(Record, Kpis)>,
    /// `--report-week`: the week's first second; none: the MPC's worst week.
    pub week: Option<f64>,
    pub settings: Vec<(String, String)>,
}

impl ClosedLoop {
    pub fn new(i: Inputs) -> Self {
        let mpc = Trace::new("MPC", &i.record, i.zones, i.comfort);
        let mpc_daily = mpc.daily();
        let mut baseline_occupied = Vec::new();
        let baseline = i.baseline.map(|(r, k)| {
            let t = Trace::new("thermostat", &r, i.zones, i.comfort);
            let d = t.daily();
            baseline_occupied = t.occupied_margins().iter().map(|v| quantiles(v)).collect();
            (t.on_grid(&mpc.time), d, k)
        });
        let first = mpc.time.first().copied().unwrap_or(0.0);
        let week = i.week.or_else(|| worst_week(&mpc_daily)).unwrap_or(first);
        let weekday = crate::calendar::weekday_number(i.comfort.first_weekday);
        Self {
            zones: i.zones.to_vec(),
            states: i.states.to_vec(),
            clock: Clock::typical_year(i.utc_offset, weekday),
            mpc,
            mpc_daily,
            record: i.record,
            mpc_kpis: i.kpis,
            baseline,
            baseline_occupied,
            week,
            settings: i.settings,
        }
    }

    fn week_rows(&self) -> std::ops::Range<usize> {
        self.mpc.rows_in(self.week, self.week + 7.0 * 86_400.0)
    }

    /// Writes every figure into `out`.
    pub fn figures(&self, out: &Path) -> Result<()> {
        if self.mpc.time.len() < 2 {
            return Ok(());
        }
        self.write_daily(&out.join("daily.csv"))?;
        self.overview(out)?;
        self.week_figures(out)?;
        self.daily_figures(out)?;
        self.occupied_figure(out)?;
        self.observer_figures(out)
    }

    fn overview(&self, out: &Path) -> Result<()> {
        let m = &self.mpc;
        let col = |n: &str| self.column(n);
        let (ta, isol) = (col("Ta"), col("Isol"));
        let t_lines = self.zone_lines(&m.temps);
        let q_lines = self.zone_lines(&m.heat_kw);
        plots::time_panels(
            &out.join("fig5_closed_loop.svg"),
            &self.clock,
            &m.time,
            &[
                Panel {
                    title: "Zone temperatures (true), MPC, and the comfort bounds".into(),
                    y_desc: "T [degC]",
                    lines: t_lines,
                    band: Some(self.bounds_band(0..m.time.len())),
                },
                single(
                    "Ambient temperature",
                    "Ta [degC]",
                    "Ta",
                    &ta,
                    plots::colour(0),
                ),
                Panel {
                    title: "Heat per zone, MPC".into(),
                    y_desc: "Q [kW]",
                    lines: q_lines,
                    band: None,
                },
                single(
                    "Global horizontal irradiance",
                    "Isol [W/m2]",
                    "Isol",
                    &isol,
                    plots::colour(1),
                ),
            ],
        )
    }

    fn bounds_band(&self, rows: std::ops::Range<usize>) -> Band<'_> {
        Band {
            label: "comfort bounds",
            lower: &self.mpc.low[rows.clone()],
            upper: &self.mpc.high[rows],
        }
    }

    fn zone_lines<'a>(&'a self, v: &'a [Vec<f64>]) -> Vec<Line<'a>> {
        self.zones
            .iter()
            .zip(v)
            .enumerate()
            .map(|(i, (z, v))| Line {
                label: z.clone(),
                values: v,
                colour: plots::colour(i),
            })
            .collect()
    }

    fn column(&self, name: &str) -> Vec<f64> {
        self.record
            .column(name)
            .unwrap_or_else(|| vec![f64::NAN; self.record.rows.len()])
    }

    /// Per zone, the MPC and the thermostat over the week, same axes.
    fn week_figures(&self, out: &Path) -> Result<()> {
        let rows = self.week_rows();
        if rows.len() < 2 {
            return Ok(());
        }
        let time = &self.mpc.time[rows.clone()];
        let panels = |pick: fn(&Trace) -> &Vec<Vec<f64>>, band: bool| -> Vec<Panel> {
            (0..self.zones.len())
                .map(|z| {
                    let mut lines = vec![Line {
                        label: "MPC".into(),
                        values: &pick(&self.mpc)[z][rows.clone()],
                        colour: MPC_COLOUR,
                    }];
                    if let Some((b, _, _)) = &self.baseline {
                        lines.push(Line {
                            label: "thermostat (mean per step)".into(),
                            values: &pick(b)[z][rows.clone()],
                            colour: THERMOSTAT_COLOUR,
                        });
                    }
                    Panel {
                        title: self.zones[z].clone(),
                        y_desc: if band { "T [degC]" } else { "Q [kW]" },
                        lines,
                        band: band.then(|| self.bounds_band(rows.clone())),
                    }
                })
                .collect()
        };
        let columns = if self.zones.len() > 4 { 3 } else { 2 };
        plots::small_multiples(
            &out.join("week_temperatures.svg"),
            &self.clock,
            time,
            &panels(|t| &t.temps, true),
            columns,
        )?;
        plots::small_multiples(
            &out.join("week_heat.svg"),
            &self.clock,
            time,
            &panels(|t| &t.heat_kw, false),
            columns,
        )
    }

    fn controllers(&self) -> Vec<(&str, &Daily, &Kpis, RGBColor)> {
        let mut c = vec![("MPC", &self.mpc_daily, &self.mpc_kpis, MPC_COLOUR)];
        if let Some((_, d, k)) = &self.baseline {
            c.push(("thermostat", d, k, THERMOSTAT_COLOUR));
        }
        c
    }

    fn daily_figures(&self, out: &Path) -> Result<()> {
        let c = self.controllers();
        let start = &self.mpc_daily.start;
        let series = |pick: fn(&Daily) -> &Vec<f64>| -> Vec<(&str, &[f64], RGBColor)> {
            c.iter()
                .map(|(n, d, _, col)| (*n, &pick(d)[..start.len().min(pick(d).len())], *col))
                .collect()
        };
        plots::day_bars(
            &out.join("daily_heat.svg"),
            &self.clock,
            "Heat per day, all zones",
            "heat [kWh]",
            start,
            &series(|d| &d.heat_kwh),
        )?;
        plots::day_bars(
            &out.join("daily_discomfort.svg"),
            &self.clock,
            "Discomfort per day, all zones",
            "discomfort [K h]",
            start,
            &series(|d| &d.discomfort_kh),
        )?;
        let points: Vec<(String, f64, f64, RGBColor)> = c
            .iter()
            .map(|(n, _, k, col)| (n.to_string(), k.energy_kwh, k.discomfort_kelvin_hours, *col))
            .collect();
        plots::scatter(
            &out.join("comfort_energy.svg"),
            "Comfort against energy: the whole run",
            ("heat [kWh]", "discomfort [K h]"),
            &points,
        )
    }

    /// The daily figures as numbers: `day_start` (s), then heat (kWh) and
    /// discomfort (K h) per controller.
    fn write_daily(&self, path: &Path) -> Result<()> {
        let c = self.controllers();
        let mut columns = vec!["day_start".to_string()];
        for (name, ..) in &c {
            columns.push(format!("heat_kwh_{name}"));
            columns.push(format!("discomfort_kelvin_hours_{name}"));
        }
        let rows: Vec<Vec<f64>> = (0..self.mpc_daily.start.len())
            .map(|i| {
                let mut row = vec![self.mpc_daily.start[i]];
                for (_, d, ..) in &c {
                    let at = |v: &[f64]| v.get(i).copied().unwrap_or(f64::NAN);
                    row.push(at(&d.heat_kwh));
                    row.push(at(&d.discomfort_kh));
                }
                row
            })
            .collect();
        crate::table::write_numbers(path, &columns, &rows)
    }

    fn occupied_figure(&self, out: &Path) -> Result<()> {
        let mut groups = vec![Boxes {
            label: "MPC",
            quantiles: self
                .mpc
                .occupied_margins()
                .iter()
                .map(|v| quantiles(v))
                .collect(),
            colour: MPC_COLOUR,
        }];
        if self.baseline.is_some() {
            groups.push(Boxes {
                label: "thermostat",
                quantiles: self.baseline_occupied.clone(),
                colour: THERMOSTAT_COLOUR,
            });
        }
        plots::boxes(
            &out.join("occupied_temperatures.svg"),
            "Zone temperature above the lower comfort bound, occupied hours (box 25-75 %, whiskers lowest-highest)",
            "T - T_low [K]",
            &self.zones,
            &groups,
        )
    }

    /// The paper's figures 6 (Kalman gains, first three days) and 7 (the
    /// living room, or the first zone, observed), whole and one week.
    fn observer_figures(&self, out: &Path) -> Result<()> {
        let time = &self.mpc.time;
        let three_days = time
            .partition_point(|t| *t < time[0] + 3.0 * 86_400.0 + 1.0)
            .max(2);
        let outputs: Vec<String> = self.zones.iter().map(|z| Kind::Temperature.of(z)).collect();
        let gains: Vec<(String, Vec<f64>)> = self
            .states
            .iter()
            .flat_map(|s| outputs.iter().map(move |o| format!("K_{s}_{o}")))
            .filter_map(|n| {
                self.record
                    .column(&n)
                    .map(|v| (n, v[..three_days].to_vec()))
            })
            .filter(|(_, v)| v.iter().any(|k| k.abs() > 1e-9))
            .collect();
        plots::time_panels(
            &out.join("fig6_kalman_gain.svg"),
            &self.clock,
            &time[..three_days],
            &[Panel {
                title: format!(
                    "Kalman gain elements, first three days ({} nonzero)",
                    gains.len()
                ),
                y_desc: "K [-]",
                lines: gains
                    .iter()
                    .enumerate()
                    .map(|(i, (n, v))| Line {
                        label: n.clone(),
                        values: v,
                        colour: plots::colour(i),
                    })
                    .collect(),
                band: None,
            }],
        )?;
        let zone = self.observed_zone();
        let measured = Kind::Temperature.of(zone);
        let col = |s: &str| self.column(&format!("{measured}{s}"));
        let (truth, measured, predicted, updated) = (
            col(""),
            col("_measured"),
            col("_predicted"),
            col("_updated"),
        );
        let sigma = self.column(&format!("sigma_Ti_{zone}"));
        let lower: Vec<f64> = updated.iter().zip(&sigma).map(|(u, s)| u - s).collect();
        let upper: Vec<f64> = updated.iter().zip(&sigma).map(|(u, s)| u + s).collect();
        let panel = |rows: std::ops::Range<usize>| Panel {
            title: format!("{zone}: truth, measurement, one-step prediction and Kalman update"),
            y_desc: "T [degC]",
            lines: vec![
                line("measured", &measured[rows.clone()], RGBColor(170, 170, 170)),
                line("truth", &truth[rows.clone()], BLACK),
                line(
                    "one-step prediction",
                    &predicted[rows.clone()],
                    plots::colour(1),
                ),
                line("Kalman update", &updated[rows.clone()], plots::colour(0)),
            ],
            band: Some(Band {
                label: "+-1 sigma",
                lower: &lower[rows.clone()],
                upper: &upper[rows],
            }),
        };
        plots::time_panels(
            &out.join("fig7_observer.svg"),
            &self.clock,
            time,
            &[panel(0..time.len())],
        )?;
        let week = self.week_rows();
        if week.len() >= 2 {
            plots::time_panels(
                &out.join("fig7_week.svg"),
                &self.clock,
                &time[week.clone()],
                &[panel(week)],
            )?;
        }
        Ok(())
    }

    fn observed_zone(&self) -> &str {
        self.zones
            .iter()
            .find(|z| *z == "living")
            .or(self.zones.first())
            .map_or("", |z| z.as_str())
    }
}

fn line<'a>(label: &str, values: &'a [f64], colour: RGBColor) -> Line<'a> {
    Line {
        label: label.into(),
        values,
        colour,
    }
}

fn single<'a>(title: &str, y_desc: &'a str, label: &str, v: &'a [f64], c: RGBColor) -> Panel<'a> {
    Panel {
        title: title.into(),
        y_desc,
        lines: vec![line(label, v, c)],
        band: None,
    }
}

impl ClosedLoop {
    /// The section of the page: KPIs, settings, the figures from `dir`, the charts.
    pub fn section(&self, html: &mut Html, dir: &Path) -> Result<()> {
        html.heading("Closed loop: the MPC against the emulator");
        self.kpi_table(html);
        html.paragraph(&format!(
            "{} to {} ({:.1} days), times in {}. KPIs with BOPTEST's definitions, integrated every minute over the true temperatures; the daily figures sum the recorded rows (every step).",
            self.clock.date(self.mpc.time[0]),
            self.clock.date(self.mpc.time[self.mpc.time.len() - 1]),
            self.mpc_kpis.days,
            self.clock.zone()
        ));
        html.heading("Day by day: move the cursor over a day to read it, drag to zoom, double-click for the whole run");
        for chart in self.daily_charts() {
            html.chart(chart, &self.clock);
        }
        html.figure(
            &dir.join("comfort_energy.svg"),
            "Comfort against energy: discomfort and heat over the whole run, per controller",
        )?;
        html.figure(
            &dir.join("daily_heat.svg"),
            "Heat per day and controller (for print; the chart above reads per day)",
        )?;
        html.figure(
            &dir.join("daily_discomfort.svg"),
            "Discomfort per day and controller",
        )?;
        html.figure(&dir.join("occupied_temperatures.svg"), "How far above its lower bound each zone was in the occupied hours: a whisker below the red line means the zone fell below its bound at some time, a box reaching below it a quarter of the occupied hours or more")?;
        html.heading(
            "Every zone over time: drag to zoom, click a zone in the legend to hide or show it",
        );
        for chart in self.time_charts() {
            html.chart(chart, &self.clock);
        }
        let week = format!("the week from {}", self.clock.date(self.week));
        html.figure(&dir.join("week_temperatures.svg"), &format!("Zone temperatures over {week} (the MPC's worst, or --report-week), with the comfort bounds shaded"))?;
        html.figure(
            &dir.join("week_heat.svg"),
            &format!("Heat per zone over {week}"),
        )?;
        html.figure(&dir.join("fig5_closed_loop.svg"), "Figure 5, the whole run: zone temperatures with the comfort bounds, ambient temperature, heat per zone and irradiance")?;
        html.figure(
            &dir.join("fig6_kalman_gain.svg"),
            "Figure 6: the Kalman gain elements over the first three days",
        )?;
        html.figure(&dir.join("fig7_week.svg"), &format!("Figure 7 over {week}: truth, measurement, one-step prediction and Kalman update with its +-1 sigma band"))?;
        html.figure(&dir.join("fig7_observer.svg"), "Figure 7, the whole run")?;
        html.heading("Settings");
        html.table(
            &["setting", "value"],
            &super::settings::rows(&self.settings, &self.clock),
        );
        Ok(())
    }

    fn kpi_table(&self, html: &mut Html) {
        let rows: Vec<Vec<String>> = self
            .controllers()
            .iter()
            .map(|(name, _, k, _)| {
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
            })
            .collect();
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
    }

    fn daily_charts(&self) -> Vec<Chart> {
        let c = self.controllers();
        let bars = |title: &str, unit: &str, pick: fn(&Daily) -> &Vec<f64>| Chart {
            title: title.into(),
            unit: unit.into(),
            // Each bar in the middle of its day, between the midnights.
            time: self.mpc_daily.start.iter().map(|t| t + 43_200.0).collect(),
            series: c
                .iter()
                .map(|(n, d, _, col)| Series {
                    label: n.to_string(),
                    values: pick(d).clone(),
                    colour: css(*col),
                    show: true,
                    dashed: false,
                    stepped: false,
                })
                .collect(),
            bars: true,
            group: "daily".into(),
            height: 260,
        };
        vec![
            bars("Heat per day, all zones", "kWh", |d| &d.heat_kwh),
            bars("Discomfort per day, all zones", "K h", |d| &d.discomfort_kh),
        ]
    }

    fn time_charts(&self) -> Vec<Chart> {
        let m = &self.mpc;
        let chart = |title: &str, unit: &str, series: Vec<Series>| Chart {
            title: title.into(),
            unit: unit.into(),
            time: m.time.clone(),
            series,
            bars: false,
            group: "time".into(),
            height: 300,
        };
        let zones =
            |v: &[Vec<f64>], who: &str, show: bool, dashed: bool, stepped: bool| -> Vec<Series> {
                self.zones
                    .iter()
                    .zip(v)
                    .enumerate()
                    .map(|(i, (z, v))| Series {
                        label: format!("{z} {who}").trim_end().to_string(),
                        values: v.clone(),
                        colour: css(plots::colour(i)),
                        show,
                        dashed,
                        stepped,
                    })
                    .collect()
            };
        let below: Vec<Vec<f64>> = m
            .temps
            .iter()
            .map(|t| {
                t.iter()
                    .zip(&m.low)
                    .map(|(t, l)| (l - t).max(0.0))
                    .collect()
            })
            .collect();
        let mut temps = zones(&m.temps, "MPC", true, false, false);
        let bound = |label: &str, v: &[f64]| Series {
            label: label.into(),
            values: v.to_vec(),
            colour: css(BLACK),
            show: true,
            dashed: true,
            stepped: true,
        };
        temps.push(bound("T_low", &m.low));
        temps.push(bound("T_high", &m.high));
        let mut heat = zones(&m.heat_kw, "MPC", true, false, true);
        if let Some((b, _, _)) = &self.baseline {
            temps.extend(zones(&b.temps, "thermostat", false, true, false));
            heat.extend(zones(&b.heat_kw, "thermostat", false, true, true));
        }
        let ta = Series {
            label: "Ta".into(),
            values: self.column("Ta"),
            colour: css(GREY),
            show: true,
            dashed: false,
            stepped: false,
        };
        vec![
            chart(
                "Below the lower bound per zone, MPC (zero: at or above it)",
                "K",
                zones(&below, "", true, false, false),
            ),
            chart(
                "Zone temperatures and the comfort bounds (the thermostat's in the legend)",
                "degC",
                temps,
            ),
            chart("Heat per zone (the thermostat's in the legend)", "kW", heat),
            chart("Ambient temperature", "degC", vec![ta]),
        ]
    }
}
