//! The closed-loop figures beyond the paper's: zones as small multiples on
//! shared axes, bars per day with calendar dates, the comfort-energy plane,
//! and box plots of the occupied hours' temperatures against their bound.

use std::path::Path;

use anyhow::Result;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{axis, days, draw_panel, panel_range, plot_error, svg_sized, NothingToDraw, Panel};
use crate::calendar::Clock;

/// One small panel per zone, `columns` to a row, the same time and value
/// axes in every panel so that zones compare at a glance; the legend in the first.
pub fn small_multiples(
    path: &Path,
    clock: &Clock,
    time: &[f64],
    panels: &[Panel],
    columns: usize,
) -> Result<()> {
    let columns = columns.clamp(1, panels.len().max(1));
    let rows = panels.len().div_ceil(columns).max(1);
    let days = days(time);
    svg_sized(path, (1000, 250 * rows as u32 + 10), |root| {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for p in panels {
            let (a, b) = panel_range(p)?;
            (lo, hi) = (lo.min(a), hi.max(b));
        }
        let areas = root.split_evenly((rows, columns));
        for (i, (area, panel)) in areas.iter().zip(panels).enumerate() {
            draw_panel(area, clock, &days, panel, (lo, hi), 14, i == 0)?;
        }
        Ok(())
    })
}

/// Bars per day (days at `start`, s), one bar per series side by side.
pub fn day_bars(
    path: &Path,
    clock: &Clock,
    title: &str,
    y_desc: &str,
    start: &[f64],
    series: &[(&str, &[f64], RGBColor)],
) -> Result<()> {
    svg_sized(path, (1000, 360), |root| {
        let top = series
            .iter()
            .flat_map(|(_, v, _)| v.iter())
            .copied()
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        let first = start.first().ok_or(NothingToDraw)? / 86_400.0;
        let last = start.last().ok_or(NothingToDraw)? / 86_400.0 + 1.0;
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(34)
            .y_label_area_size(60)
            .build_cartesian_2d(axis(first, last)?, axis(0.0, top.max(1e-3) * 1.1)?)
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(10)
            .x_label_formatter(&|d| clock.tick(*d))
            .x_desc(clock.axis_label())
            .y_desc(y_desc)
            .draw()
            .map_err(plot_error)?;
        let width = 0.8 / series.len().max(1) as f64;
        for (k, (label, values, colour)) in series.iter().enumerate() {
            let c = *colour;
            chart
                .draw_series(start.iter().zip(values.iter()).map(|(s, v)| {
                    let x0 = s / 86_400.0 + 0.1 + width * k as f64;
                    Rectangle::new([(x0, 0.0), (x0 + width, v.max(0.0))], c.filled())
                }))
                .map_err(plot_error)?
                .label(*label)
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 15, y + 5)], c.filled()));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .border_style(BLACK)
            .background_style(WHITE.mix(0.8))
            .draw()
            .map_err(plot_error)
    })
}

/// Points in the plane of two totals, each named beside it.
pub fn scatter(
    path: &Path,
    title: &str,
    (x_desc, y_desc): (&str, &str),
    points: &[(String, f64, f64, RGBColor)],
) -> Result<()> {
    svg_sized(path, (700, 460), |root| {
        let finite: Vec<_> = points
            .iter()
            .filter(|p| p.1.is_finite() && p.2.is_finite())
            .collect();
        if finite.is_empty() {
            return Err(NothingToDraw.into());
        }
        // Room on the right for the names.
        let xmax = finite.iter().map(|p| p.1).fold(0.0, f64::max).max(1e-3) * 1.6;
        let ymax = finite.iter().map(|p| p.2).fold(0.0, f64::max).max(1e-3) * 1.25;
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 18))
            .margin(14)
            .x_label_area_size(40)
            .y_label_area_size(64)
            .build_cartesian_2d(axis(0.0, xmax)?, axis(0.0, ymax)?)
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc(y_desc)
            .draw()
            .map_err(plot_error)?;
        for (name, x, y, c) in finite {
            chart
                .draw_series(std::iter::once(Circle::new((*x, *y), 7, c.filled())))
                .map_err(plot_error)?;
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("  {name}: {x:.0} kWh, {y:.1} K h"),
                    (*x, *y + ymax * 0.03),
                    ("sans-serif", 14).into_font().color(c),
                )))
                .map_err(plot_error)?;
        }
        Ok(())
    })
}

/// The trade-off of one controller over a setting: its points (name,
/// x, y) joined in order and each named, and a reference point (the
/// thermostat) as a distinct marker. The heat axis spans the points, not
/// zero: the runs differ by a few per cent of their heat.
pub fn tradeoff(
    path: &Path,
    title: &str,
    (x_desc, y_desc): (&str, &str),
    curve: (&[(String, f64, f64)], RGBColor),
    reference: Option<(&str, f64, f64, RGBColor)>,
) -> Result<()> {
    svg_sized(path, (760, 480), |root| {
        let (points, colour) = curve;
        let finite: Vec<_> = points
            .iter()
            .filter(|p| p.1.is_finite() && p.2.is_finite())
            .collect();
        if finite.is_empty() {
            return Err(NothingToDraw.into());
        }
        let reference = reference.filter(|r| r.1.is_finite() && r.2.is_finite());
        let xs = finite.iter().map(|p| p.1).chain(reference.map(|r| r.1));
        let (xlo, xhi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
        // Room on the right for the names; at least 1 % of the heat wide.
        let span = (xhi - xlo).max(0.01 * xhi.abs()).max(1e-3);
        let ys = finite.iter().map(|p| p.2).chain(reference.map(|r| r.2));
        let ymax = ys.fold(0.0, f64::max).max(1e-3) * 1.15;
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 18))
            .margin(14)
            .x_label_area_size(40)
            .y_label_area_size(64)
            .build_cartesian_2d(axis(xlo - 0.08 * span, xhi + 0.3 * span)?, axis(0.0, ymax)?)
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc(y_desc)
            .draw()
            .map_err(plot_error)?;
        let font = |c: RGBColor| ("sans-serif", 14).into_font().color(&c);
        chart
            .draw_series(LineSeries::new(
                finite.iter().map(|p| (p.1, p.2)),
                colour.stroke_width(2),
            ))
            .map_err(plot_error)?;
        for (name, x, y) in &finite {
            chart
                .draw_series(std::iter::once(Circle::new((*x, *y), 6, colour.filled())))
                .map_err(plot_error)?;
            chart
                .draw_series(std::iter::once(Text::new(
                    name.clone(),
                    (*x + 0.01 * span, *y + ymax * 0.015),
                    font(colour).pos(Pos::new(HPos::Left, VPos::Bottom)),
                )))
                .map_err(plot_error)?;
        }
        if let Some((name, x, y, c)) = reference {
            chart
                .draw_series(std::iter::once(TriangleMarker::new((x, y), 9, c.filled())))
                .map_err(plot_error)?;
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("{name}: {x:.0} kWh, {y:.1} K h"),
                    (x - 0.025 * span, y),
                    font(c).pos(Pos::new(HPos::Right, VPos::Center)),
                )))
                .map_err(plot_error)?;
        }
        Ok(())
    })
}

/// Box plots by group: per zone, one box per controller.
pub struct Boxes<'a> {
    pub label: &'a str,
    /// Per zone: the lowest, 25th, 50th, 75th percentiles and the highest, if any.
    pub quantiles: Vec<Option<[f64; 5]>>,
    pub colour: RGBColor,
}

/// Per zone, a box (25-75 %), its median and whiskers (lowest to highest) for each
/// controller, against a reference line at zero (the bound).
pub fn boxes(
    path: &Path,
    title: &str,
    y_desc: &str,
    zones: &[String],
    groups: &[Boxes],
) -> Result<()> {
    svg_sized(path, (1000, 400), |root| {
        let values = groups
            .iter()
            .flat_map(|g| g.quantiles.iter().flatten().flat_map(|q| q.iter()))
            .copied()
            .chain([0.0]);
        let (lo, hi) = super::range(values)?;
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(34)
            .y_label_area_size(60)
            .build_cartesian_2d(axis(0.0, zones.len() as f64)?, lo..hi)
            .map_err(plot_error)?;
        let names = zones.to_vec();
        chart
            .configure_mesh()
            .disable_x_mesh()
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
            .y_desc(y_desc)
            .draw()
            .map_err(plot_error)?;
        chart
            .draw_series(LineSeries::new(
                vec![(0.0, 0.0), (zones.len() as f64, 0.0)],
                RED.stroke_width(2),
            ))
            .map_err(plot_error)?
            .label("the lower comfort bound")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
        let width = 0.7 / groups.len().max(1) as f64;
        for (k, g) in groups.iter().enumerate() {
            let c = g.colour;
            let shapes = g.quantiles.iter().enumerate().filter_map(|(i, q)| {
                let q = (*q)?;
                let x0 = i as f64 + 0.15 + width * k as f64;
                let mid = x0 + width / 2.0;
                Some(vec![
                    PathElement::new(vec![(mid, q[0]), (mid, q[4])], c.stroke_width(1)),
                    PathElement::new(
                        vec![
                            (x0, q[1]),
                            (x0 + width, q[1]),
                            (x0 + width, q[3]),
                            (x0, q[3]),
                            (x0, q[1]),
                        ],
                        c.stroke_width(2),
                    ),
                    PathElement::new(vec![(x0, q[2]), (x0 + width, q[2])], c.stroke_width(3)),
                ])
            });
            chart
                .draw_series(shapes.flatten())
                .map_err(plot_error)?
                .label(g.label)
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 15, y + 5)], c.filled()));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .border_style(BLACK)
            .background_style(WHITE.mix(0.8))
            .draw()
            .map_err(plot_error)
    })
}
