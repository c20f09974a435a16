//! Charts: one time-series panel with its axes and legend, and the lines drawn into a
//! chart.

use super::area::{Area, DrawResult};
use super::legend::{Entry, legend_beside};
use super::line::{Line, range_of, t_range};
use super::panels::{Axis, FLOOR_MM, Panel};
use plotters::coord::ranged1d::ValueFormatter;
use plotters::prelude::*;

/// Width of the y-label area of time-series panels \[px\]; equal so stacked panels align.
const LABEL_AREA: u32 = 120;

/// Axis labels of a log axis in mm: plain decimals (0.001, 0.01, …, 100).
pub(super) fn decimal_label(v: &f64) -> String {
    let decimals = (-libm::floor(libm::log10(*v))).clamp(0.0, 9.0) as usize;
    format!("{v:.decimals$}")
}

/// One stacked time-series panel, its legend in a strip to the right of the data.
pub(super) fn panel(area: &Area<'_>, p: &Panel) -> DrawResult<()> {
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    let entries: Vec<Entry> = p.lines.iter().map(Line::entry).collect();
    let data = legend_beside(area, &entries)?;
    let t = t_range(&p.lines);
    let mut builder = ChartBuilder::on(&data);
    builder
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(LABEL_AREA);
    let values = || p.lines.iter().flat_map(|l| l.points.iter().map(|p| p.1));
    match &p.axis {
        Axis::LogMm => {
            let hi = values()
                .filter(|v| v.is_finite())
                .fold(FLOOR_MM * 10.0, f64::max);
            let mut chart = builder
                .build_cartesian_2d(t, (FLOOR_MM..hi * 2.0).log_scale())
                .map_err(e)?;
            series_with_grid(&mut chart, p, Some(&decimal_label))?;
        }
        Axis::Linear => {
            let mut chart = builder
                .build_cartesian_2d(t, range_of(values()))
                .map_err(e)?;
            series_with_grid(&mut chart, p, None)?;
        }
        Axis::Regions(names) => {
            let n = names.len().max(1) as f64;
            let mut chart = builder.build_cartesian_2d(t, -0.5..(n - 0.5)).map_err(e)?;
            let label = |v: &f64| {
                let i = v.round();
                if (v - i).abs() < 1e-6 && i >= 0.0 {
                    names.get(i as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            };
            chart
                .configure_mesh()
                .x_desc("t [s]")
                .y_desc(p.y_desc.as_str())
                .y_labels(names.len().max(1) * 2 + 1)
                .y_label_formatter(&label)
                .label_style(("sans-serif", 15))
                .axis_desc_style(("sans-serif", 17))
                .draw()
                .map_err(e)?;
            for l in wide_first(&p.lines) {
                draw_line(&mut chart, l).map_err(e)?;
            }
        }
    }
    Ok(())
}

/// A panel's mesh (light grid, y labels by `y_label`, the default ones if `None`) and
/// its lines, into a chart with numeric axes.
fn series_with_grid<'a, DB, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    p: &Panel,
    y_label: Option<&dyn Fn(&f64) -> String>,
) -> DrawResult<()>
where
    DB: DrawingBackend + 'a,
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    let mut mesh = chart.configure_mesh();
    mesh.x_desc("t [s]")
        .y_desc(p.y_desc.as_str())
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .light_line_style(RGBColor(235, 235, 235));
    if let Some(f) = y_label {
        mesh.y_label_formatter(f);
    }
    mesh.draw().map_err(e)?;
    for l in wide_first(&p.lines) {
        draw_line(chart, l).map_err(e)?;
    }
    Ok(())
}

/// `lines` in drawing order: wider strokes first, so that a thin line on a wide one leaves
/// both visible (the legend keeps the given order).
pub(super) fn wide_first(lines: &[Line]) -> Vec<&Line> {
    let mut order: Vec<&Line> = lines.iter().collect();
    order.sort_by_key(|l| std::cmp::Reverse(l.width));
    order
}

/// One line into `chart`, dashed or solid in its colour and width.
pub(super) fn draw_line<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    l: &Line,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate<From = (f64, f64)>,
{
    let style = l.color.stroke_width(l.width);
    let pts = l.points.iter().copied();
    if l.dashed {
        chart.draw_series(DashedLineSeries::new(pts, 6, 4, style))?;
    } else {
        chart.draw_series(LineSeries::new(pts, style))?;
    }
    Ok(())
}
