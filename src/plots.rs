//! The plots users would rather look at than read, as SVG: measured against
//! simulated, residual autocorrelation with its 95 % band, the cumulated
//! periodogram with its Kolmogorov-Smirnov band, and RMSE bars like the
//! paper's figure 4. Each file is rendered in memory and written atomically.
//! A plot with nothing finite to draw (all NaN, no gain to show, values past
//! what an axis can span) is skipped with a warning: plotters would loop on
//! such an axis.

use std::path::Path;

use anyhow::{anyhow, Result};
use identify::diagnostics::CumulatedPeriodogram;
use identify::validation::Scores;
use plotters::prelude::*;

use crate::calendar::Clock;
use crate::modelfile::write_file_atomic;

mod closed_loop;
pub use closed_loop::{boxes, day_bars, scatter, small_multiples, tradeoff, Boxes};

const SIZE: (u32, u32) = (900, 420);

/// Render with `draw` into an SVG string and write it to `path`.
fn svg(
    path: &Path,
    draw: impl FnOnce(&DrawingArea<SVGBackend, plotters::coord::Shift>) -> Result<()>,
) -> Result<()> {
    svg_sized(path, SIZE, draw)
}

fn svg_sized(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend, plotters::coord::Shift>) -> Result<()>,
) -> Result<()> {
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        match draw(&root) {
            Err(e) if e.is::<NothingToDraw>() => {
                eprintln!("warning: {}: skipped: {e}", path.display());
                return Ok(());
            }
            other => other?,
        }
        root.present().map_err(plot_error)?;
    }
    write_file_atomic(path, text.as_bytes())
}

/// Why a plot was skipped.
#[derive(Debug)]
struct NothingToDraw;

impl std::fmt::Display for NothingToDraw {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("nothing finite to draw")
    }
}

impl std::error::Error for NothingToDraw {}

/// An axis `lo..hi` that plotters can lay out: finite, with a finite width.
fn axis(lo: f64, hi: f64) -> Result<std::ops::Range<f64>> {
    if lo.is_finite() && hi.is_finite() && (hi - lo).is_finite() && hi > lo {
        Ok(lo..hi)
    } else {
        Err(NothingToDraw.into())
    }
}

/// The time axis in days: from the first to the last, at least a little wide.
fn time_axis(days: &[f64]) -> Result<std::ops::Range<f64>> {
    let (Some(first), Some(last)) = (days.first(), days.last()) else {
        return Err(NothingToDraw.into());
    };
    axis(*first, last.max(first + 1e-3))
}

/// Seconds as days, the unit of every time axis (its ticks fall on midnights).
pub fn days(time: &[f64]) -> Vec<f64> {
    time.iter().map(|t| t / 86_400.0).collect()
}

/// The most points a curve of a static figure keeps: about two per pixel.
pub const SVG_POINTS: usize = 2000;

/// The finite points of a curve, at most `limit`: beyond it, the lowest and
/// the highest of each of `limit / 2` runs of samples, in time order, so
/// that the overview keeps every peak while the file stays small (the HTML
/// charts hold every sample).
pub fn decimate(x: &[f64], y: &[f64], limit: usize) -> Vec<(f64, f64)> {
    let points: Vec<(f64, f64)> = x
        .iter()
        .zip(y)
        .filter(|(_, v)| v.is_finite())
        .map(|(t, v)| (*t, *v))
        .collect();
    if points.len() <= limit.max(2) {
        return points;
    }
    let runs = (limit / 2).max(1);
    let size = points.len().div_ceil(runs);
    points
        .chunks(size)
        .flat_map(|run| {
            let lo = run
                .iter()
                .copied()
                .fold(run[0], |a, b| if b.1 < a.1 { b } else { a });
            let hi = run
                .iter()
                .copied()
                .fold(run[0], |a, b| if b.1 > a.1 { b } else { a });
            match lo.0.total_cmp(&hi.0) {
                std::cmp::Ordering::Less => vec![lo, hi],
                std::cmp::Ordering::Equal => vec![lo],
                std::cmp::Ordering::Greater => vec![hi, lo],
            }
        })
        .collect()
}

fn plot_error<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("cannot draw the plot: {e:?}")
}

/// The padded span of the finite values; none when there are none.
fn range(values: impl Iterator<Item = f64>) -> Result<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    let pad = ((hi - lo) * 0.05).max(0.1);
    let r = axis(lo - pad, hi + pad)?;
    Ok((r.start, r.end))
}

/// Measured and simulated temperature over the validation window.
pub fn simulation(
    path: &Path,
    clock: &Clock,
    title: &str,
    time: &[f64],
    measured: &[f64],
    simulated: &[f64],
) -> Result<()> {
    let days = days(time);
    svg(path, |root| {
        let (lo, hi) = range(measured.iter().chain(simulated).copied())?;
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(time_axis(&days)?, lo..hi)
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .x_labels(8)
            .x_label_formatter(&|d| clock.tick(*d))
            .x_desc(clock.axis_label())
            .y_desc("T [degC]")
            .draw()
            .map_err(plot_error)?;
        let points = |v: &[f64]| -> Vec<(f64, f64)> { decimate(&days, v, SVG_POINTS) };
        chart
            .draw_series(LineSeries::new(points(measured), &BLACK))
            .map_err(plot_error)?
            .label("measured")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
        chart
            .draw_series(LineSeries::new(points(simulated), &RED))
            .map_err(plot_error)?
            .label("simulated")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
        chart
            .configure_series_labels()
            .border_style(BLACK)
            .background_style(WHITE)
            .draw()
            .map_err(plot_error)
    })
}

/// Residual autocorrelation by lag with the 95 % white-noise band.
pub fn autocorrelation(path: &Path, zone: &str, acf: &[f64], band: f64) -> Result<()> {
    svg(path, |root| {
        let lags = acf.len() as f64;
        let lo = acf.iter().copied().fold(-band, f64::min) - 0.05;
        if acf.iter().all(|r| !r.is_finite()) {
            return Err(NothingToDraw.into());
        }
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!("{zone}: autocorrelation of the one-step residuals"),
                ("sans-serif", 20),
            )
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(-0.5..lags, axis(lo, 1.05)?)
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .x_desc("lag [samples]")
            .y_desc("ACF")
            .draw()
            .map_err(plot_error)?;
        chart
            .draw_series(acf.iter().enumerate().map(|(k, r)| {
                PathElement::new(vec![(k as f64, 0.0), (k as f64, *r)], BLUE.stroke_width(3))
            }))
            .map_err(plot_error)?;
        for b in [band, -band] {
            chart
                .draw_series(LineSeries::new(vec![(-0.5, b), (lags, b)], RED))
                .map_err(plot_error)?;
        }
        Ok(())
    })
}

/// The cumulated periodogram against white noise's diagonal and its band.
pub fn periodogram(path: &Path, zone: &str, cp: &CumulatedPeriodogram) -> Result<()> {
    svg(path, |root| {
        if cp.frequency.is_empty() || !cp.band.is_finite() {
            return Err(NothingToDraw.into());
        }
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!("{zone}: cumulated periodogram (nCPBES {:.4})", cp.ncpbes),
                ("sans-serif", 20),
            )
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(0.0..0.5, 0.0..1.0)
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .x_desc("frequency [1/sample]")
            .y_desc("cumulated periodogram")
            .draw()
            .map_err(plot_error)?;
        for offset in [0.0, cp.band, -cp.band] {
            let colour = if offset == 0.0 { BLACK } else { RED };
            chart
                .draw_series(LineSeries::new(
                    [0.0, 0.5]
                        .iter()
                        .map(|f| (*f, (2.0 * f + offset).clamp(0.0, 1.0))),
                    colour,
                ))
                .map_err(plot_error)?;
        }
        chart
            .draw_series(LineSeries::new(
                cp.frequency
                    .iter()
                    .zip(&cp.cumulated)
                    .map(|(f, c)| (*f, *c)),
                BLUE,
            ))
            .map_err(plot_error)?;
        Ok(())
    })
}

/// The paper's figure 4: four RMSEs per zone as grouped bars.
pub fn rmse_bars(path: &Path, zones: &[(String, Scores)]) -> Result<()> {
    svg(path, |root| {
        let metrics = [
            ("simulation, training", RGBColor(31, 119, 180)),
            ("simulation, validation", RGBColor(255, 127, 14)),
            ("one-step prediction", RGBColor(44, 160, 44)),
            ("Kalman updated", RGBColor(214, 39, 40)),
        ];
        let value = |s: &Scores, m: usize| {
            [
                s.rmse_sim_train,
                s.rmse_sim_validation,
                s.rmse_one_step,
                s.rmse_kalman_updated,
            ][m]
        };
        let top = zones
            .iter()
            .flat_map(|(_, s)| (0..4).map(move |m| value(s, m)))
            .filter(|v| v.is_finite())
            .fold(0.1, f64::max)
            * 1.15;
        let mut chart = ChartBuilder::on(root)
            .caption("RMSE per zone", ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(0.0..zones.len() as f64, axis(0.0, top)?)
            .map_err(plot_error)?;
        let names: Vec<String> = zones.iter().map(|(z, _)| z.clone()).collect();
        chart
            .configure_mesh()
            .disable_x_mesh()
            // A tick every tenth of a group; only the group's middle one is named.
            .x_labels(10 * zones.len().max(1) + 1)
            .x_label_formatter(&|x| {
                let middle = (x - x.floor() - 0.5).abs() < 0.05;
                let name = names.get(x.floor() as usize).cloned().unwrap_or_default();
                if middle {
                    name
                } else {
                    String::new()
                }
            })
            .y_desc("RMSE [K]")
            .draw()
            .map_err(plot_error)?;
        for (m, (label, colour)) in metrics.iter().enumerate() {
            chart
                .draw_series(zones.iter().enumerate().map(|(i, (_, s))| {
                    let x0 = i as f64 + 0.1 + 0.2 * m as f64;
                    Rectangle::new([(x0, 0.0), (x0 + 0.2, value(s, m))], colour.filled())
                }))
                .map_err(plot_error)?
                .label(*label)
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 15, y + 5)], colour.filled())
                });
        }
        chart
            .configure_series_labels()
            .border_style(BLACK)
            .background_style(WHITE)
            .draw()
            .map_err(plot_error)
    })
}

/// One curve of a time plot.
pub struct Line<'a> {
    pub label: String,
    pub values: &'a [f64],
    pub colour: RGBColor,
}

/// One panel of a time plot: curves, and optionally a shaded band (lower, upper).
pub struct Panel<'a> {
    pub title: String,
    pub y_desc: &'a str,
    pub lines: Vec<Line<'a>>,
    pub band: Option<Band<'a>>,
}

/// A shaded band between two curves (a +-1 sigma band, the comfort bounds).
pub struct Band<'a> {
    pub label: &'a str,
    pub lower: &'a [f64],
    pub upper: &'a [f64],
}

/// A colour for the i-th of many curves (matplotlib's tab10).
pub fn colour(i: usize) -> RGBColor {
    const TAB10: [(u8, u8, u8); 10] = [
        (31, 119, 180),
        (255, 127, 14),
        (44, 160, 44),
        (214, 39, 40),
        (148, 103, 189),
        (140, 86, 75),
        (227, 119, 194),
        (127, 127, 127),
        (188, 189, 34),
        (23, 190, 207),
    ];
    let (r, g, b) = TAB10[i % 10];
    RGBColor(r, g, b)
}

/// Panels stacked over a shared time axis with calendar dates; a legend
/// where a panel has few enough curves to name.
pub fn time_panels(path: &Path, clock: &Clock, time: &[f64], panels: &[Panel]) -> Result<()> {
    let height = 320 * panels.len().max(1) as u32;
    let days = days(time);
    svg_sized(path, (1000, height), |root| {
        let areas = root.split_evenly((panels.len().max(1), 1));
        for (area, panel) in areas.iter().zip(panels) {
            let (lo, hi) = panel_range(panel)?;
            draw_panel(
                area,
                clock,
                &days,
                panel,
                (lo, hi),
                18,
                panel.lines.len() <= 14,
            )?;
        }
        Ok(())
    })
}

/// The padded span of a panel's curves and band.
pub(crate) fn panel_range(panel: &Panel) -> Result<(f64, f64)> {
    let band = panel
        .band
        .iter()
        .flat_map(|b| b.lower.iter().chain(b.upper.iter()));
    range(
        panel
            .lines
            .iter()
            .flat_map(|l| l.values.iter())
            .chain(band)
            .copied(),
    )
}

/// One panel on `area`: the band, the curves (decimated), calendar ticks.
pub(crate) fn draw_panel(
    area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
    clock: &Clock,
    days: &[f64],
    panel: &Panel,
    (lo, hi): (f64, f64),
    font: u32,
    legend: bool,
) -> Result<()> {
    let week = days
        .last()
        .zip(days.first())
        .is_some_and(|(b, a)| b - a <= 8.0);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", font))
        .margin(8)
        .x_label_area_size(30)
        .y_label_area_size(52)
        .build_cartesian_2d(time_axis(days)?, lo..hi)
        .map_err(plot_error)?;
    let few = area.dim_in_pixel().0 < 500;
    chart
        .configure_mesh()
        .x_labels(if few {
            4
        } else if week {
            8
        } else {
            10
        })
        .x_label_formatter(&|d| clock.tick(*d))
        .x_desc(if few {
            String::new()
        } else {
            clock.axis_label()
        })
        .y_desc(panel.y_desc)
        .draw()
        .map_err(plot_error)?;
    if let Some(band) = &panel.band {
        let colour = RGBColor(180, 200, 240);
        let mut outline = decimate(days, band.upper, SVG_POINTS);
        outline.extend(decimate(days, band.lower, SVG_POINTS).into_iter().rev());
        chart
            .draw_series(std::iter::once(Polygon::new(
                outline,
                colour.mix(0.6).filled(),
            )))
            .map_err(plot_error)?
            .label(band.label)
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 15, y + 5)], colour.filled()));
    }
    for line in &panel.lines {
        let c = line.colour;
        let drawn = chart
            .draw_series(LineSeries::new(decimate(days, line.values, SVG_POINTS), c))
            .map_err(plot_error)?;
        if !line.label.is_empty() {
            drawn
                .label(line.label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
        }
    }
    if legend {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .border_style(BLACK)
            .background_style(WHITE.mix(0.8))
            .draw()
            .map_err(plot_error)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_every_peak_and_the_order() {
        let x: Vec<f64> = (0..10_000).map(f64::from).collect();
        let mut y = vec![0.0; 10_000];
        y[1234] = 5.0;
        y[8000] = -3.0;
        let d = decimate(&x, &y, 100);
        assert!(d.len() <= 100);
        assert!(d.contains(&(1234.0, 5.0)) && d.contains(&(8000.0, -3.0)));
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0));
        // Few points pass untouched, the missing ones dropped.
        assert_eq!(
            decimate(&[0.0, 1.0], &[1.0, f64::NAN], 100),
            vec![(0.0, 1.0)]
        );
    }
}
