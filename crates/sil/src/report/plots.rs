//! Figures matching the paper's Figs. 3–11, one SVG per figure, from one trace per controller.
//!
//! Long runs are thinned for drawing by a min/max envelope per time bucket, so that
//! chattering stays visible while each SVG stays small (≤ 2·[`MAX_BUCKETS`] points per line).

use crate::controller::Controller;
use crate::output::{OutputError, write_atomic};
use crate::sim::trace::Trace;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// Width of the y-label area of time-series panels \[px\]; equal so stacked panels align.
const LABEL_AREA: u32 = 120;

/// Most time buckets per drawn line; each bucket contributes its min and max sample.
pub const MAX_BUCKETS: usize = 1500;

/// The terrain map: region index for a position, and the regions' display names.
///
/// The plant's map implements this; [`FnRegionMap`] adapts a closure.
pub trait RegionMap {
    /// Region index of position (x, y) \[m\]; indexes [`RegionMap::region_names`].
    fn region_at(&self, x: f64, y: f64) -> usize;
    /// Display names, one per region index.
    fn region_names(&self) -> Vec<String>;
}

/// A [`RegionMap`] from a closure and a list of names.
pub struct FnRegionMap<F> {
    /// Maps (x, y) \[m\] to a region index.
    pub region: F,
    /// Display names per region index.
    pub names: Vec<String>,
}

impl<F: Fn(f64, f64) -> usize> RegionMap for FnRegionMap<F> {
    fn region_at(&self, x: f64, y: f64) -> usize {
        (self.region)(x, y)
    }
    fn region_names(&self) -> Vec<String> {
        self.names.clone()
    }
}

/// The plant's terrain map, as the figures draw it.
impl RegionMap for ndo_smc_plant::TerrainConfig {
    fn region_at(&self, x: f64, y: f64) -> usize {
        ndo_smc_plant::TerrainConfig::region_at(self, x, y)
    }
    fn region_names(&self) -> Vec<String> {
        ndo_smc_plant::TerrainConfig::region_names(self)
            .into_iter()
            .map(str::to_string)
            .collect()
    }
}

/// Why a figure could not be produced.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// No traces were given.
    #[error("no traces to plot")]
    NoTraces,
    /// plotters failed while drawing (message of the backend error).
    #[error("drawing {figure}: {message}")]
    Draw {
        /// The figure's file name.
        figure: &'static str,
        /// The backend's message.
        message: String,
    },
    /// Writing the SVG failed.
    #[error(transparent)]
    Write(#[from] OutputError),
}

/// One of the paper's figures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Figure {
    /// Fig. 3: x–y trajectories over the terrain map, with the reference circle.
    Trajectory,
    /// Fig. 4: pose errors e_x, e_y vs t.
    PositionErrors,
    /// Fig. 5: heading error e_θ vs t.
    HeadingError,
    /// Fig. 6: applied wheel torques vs t.
    Torques,
    /// Fig. 7: wheel speeds and their references vs t.
    WheelSpeeds,
    /// Fig. 8: distance to the reference point vs t (log scale).
    Deviation,
    /// Fig. 9: sliding variables s = w − w_d vs t.
    SlidingSurfaces,
    /// Fig. 10: true disturbance and NDO estimate vs t (observer controllers only).
    Observer,
    /// Fig. 11: disturbance per wheel and the terrain region over time.
    DisturbanceTerrain,
}

impl Figure {
    /// All figures, in paper order.
    pub const ALL: [Figure; 9] = [
        Figure::Trajectory,
        Figure::PositionErrors,
        Figure::HeadingError,
        Figure::Torques,
        Figure::WheelSpeeds,
        Figure::Deviation,
        Figure::SlidingSurfaces,
        Figure::Observer,
        Figure::DisturbanceTerrain,
    ];

    /// SVG file name.
    pub fn file_name(self) -> &'static str {
        match self {
            Figure::Trajectory => "fig03_trajectory.svg",
            Figure::PositionErrors => "fig04_position_errors.svg",
            Figure::HeadingError => "fig05_heading_error.svg",
            Figure::Torques => "fig06_torques.svg",
            Figure::WheelSpeeds => "fig07_wheel_speeds.svg",
            Figure::Deviation => "fig08_deviation.svg",
            Figure::SlidingSurfaces => "fig09_sliding_surfaces.svg",
            Figure::Observer => "fig10_observer.svg",
            Figure::DisturbanceTerrain => "fig11_disturbance_terrain.svg",
        }
    }

    /// Caption, with the paper figure it corresponds to.
    pub fn caption(self) -> &'static str {
        match self {
            Figure::Trajectory => "Fig. 3 — Trajectory tracking over the terrain map",
            Figure::PositionErrors => "Fig. 4 — Position errors e_x, e_y",
            Figure::HeadingError => "Fig. 5 — Heading error e_θ",
            Figure::Torques => "Fig. 6 — Wheel torques (applied)",
            Figure::WheelSpeeds => "Fig. 7 — Wheel speeds and references",
            Figure::Deviation => "Fig. 8 — Trajectory deviation",
            Figure::SlidingSurfaces => "Fig. 9 — Sliding variables s = w − w_d",
            Figure::Observer => "Fig. 10 — Lumped disturbance d and NDO estimate d̂",
            Figure::DisturbanceTerrain => "Fig. 11 — Disturbance and terrain region over time",
        }
    }
}

/// Line colour of a controller (stable across figures).
pub fn color(c: Controller) -> RGBColor {
    match c {
        Controller::Pid => RGBColor(0, 170, 200),
        Controller::PidFwd => RGBColor(230, 120, 0),
        Controller::Smc => RGBColor(30, 70, 220),
        Controller::SmcNdo => RGBColor(0, 150, 60),
        Controller::SmcNdoFixed => RGBColor(150, 40, 160),
    }
}

const REGION_FILL: [RGBColor; 6] = [
    RGBColor(240, 200, 190),
    RGBColor(245, 230, 180),
    RGBColor(205, 235, 205),
    RGBColor(200, 220, 240),
    RGBColor(225, 210, 240),
    RGBColor(220, 220, 220),
];

fn region_fill(i: usize) -> RGBColor {
    REGION_FILL[i % REGION_FILL.len()]
}

/// Draws every figure that applies to `traces` into `dir`; returns the files written.
///
/// [`Figure::Observer`] is skipped when no trace has an observer.
pub fn plot_all(
    dir: &Path,
    traces: &[(Controller, &Trace)],
    map: &dyn RegionMap,
) -> Result<Vec<PathBuf>, PlotError> {
    let mut written = Vec::new();
    for fig in Figure::ALL {
        if let Some(svg) = render(fig, traces, map)? {
            let path = dir.join(fig.file_name());
            write_atomic(&path, svg.as_bytes())?;
            written.push(path);
        }
    }
    Ok(written)
}

/// One figure as SVG text, or `None` when it does not apply (Fig. 10 without an observer).
pub fn render(
    fig: Figure,
    traces: &[(Controller, &Trace)],
    map: &dyn RegionMap,
) -> Result<Option<String>, PlotError> {
    if traces.is_empty() {
        return Err(PlotError::NoTraces);
    }
    let draw_err = |e: String| PlotError::Draw {
        figure: fig.file_name(),
        message: e,
    };
    let mut svg = String::new();
    let drawn = {
        let panels = match fig {
            Figure::Trajectory => 0,
            Figure::HeadingError | Figure::Deviation => 1,
            Figure::DisturbanceTerrain => 3,
            _ => 2,
        };
        let size = if panels == 0 {
            (900, 900)
        } else {
            (1100, 80 + 300 * panels)
        };
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        draw(fig, &root, traces, map).map_err(draw_err)?
    };
    Ok(drawn.then_some(svg))
}

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;
type DrawResult<T> = Result<T, String>;

fn draw(
    fig: Figure,
    root: &Area<'_>,
    traces: &[(Controller, &Trace)],
    map: &dyn RegionMap,
) -> DrawResult<bool> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root
        .titled(fig.caption(), ("sans-serif", 26))
        .map_err(|e| e.to_string())?;
    let lines = |get: &dyn Fn(&Trace, usize) -> f64| -> Vec<Line> {
        traces
            .iter()
            .map(|(c, tr)| Line::of(*c, envelope(tr, get)))
            .collect()
    };
    match fig {
        Figure::Trajectory => trajectory(&root, traces, map)?,
        Figure::PositionErrors => {
            let p = root.split_evenly((2, 1));
            panel(&p[0], "e_x [m]", &lines(&|t, k| t.e_x[k]))?;
            panel(&p[1], "e_y [m]", &lines(&|t, k| t.e_y[k]))?;
        }
        Figure::HeadingError => panel(&root, "e_θ [rad]", &lines(&|t, k| t.e_theta[k]))?,
        Figure::Torques => {
            let p = root.split_evenly((2, 1));
            panel(&p[0], "τ right [N m]", &lines(&|t, k| t.torque[k][0]))?;
            panel(&p[1], "τ left [N m]", &lines(&|t, k| t.torque[k][1]))?;
        }
        Figure::WheelSpeeds => {
            let p = root.split_evenly((2, 1));
            for (i, side) in ["right", "left"].iter().enumerate() {
                let mut ls = lines(&|t, k| t.w[k][i]);
                let (c, tr) = traces[traces.len() - 1];
                ls.push(Line {
                    label: format!("w_d ({})", c.label()),
                    color: BLACK,
                    dashed: true,
                    points: envelope(tr, &|t, k| t.w_ref[k][i]),
                });
                panel(&p[i], &format!("w {side} [rad/s]"), &ls)?;
            }
        }
        Figure::Deviation => deviation(&root, traces)?,
        Figure::SlidingSurfaces => {
            let smc: Vec<_> = traces
                .iter()
                .copied()
                .filter(|(c, _)| c.name().starts_with("smc"))
                .collect();
            let chosen = if smc.is_empty() { traces } else { &smc[..] };
            let p = root.split_evenly((2, 1));
            for (i, side) in ["right", "left"].iter().enumerate() {
                let ls: Vec<Line> = chosen
                    .iter()
                    .map(|(c, tr)| Line::of(*c, envelope(tr, &|t, k| t.s[k][i])))
                    .collect();
                panel(&p[i], &format!("s {side} [rad/s]"), &ls)?;
            }
        }
        Figure::Observer => {
            let obs: Vec<_> = traces.iter().filter(|(_, t)| t.has_observer()).collect();
            let Some((_, first)) = obs.first() else {
                return Ok(false);
            };
            let p = root.split_evenly((2, 1));
            for (i, side) in ["right", "left"].iter().enumerate() {
                let mut ls = vec![Line {
                    label: "d (true)".to_string(),
                    color: RGBColor(140, 140, 140),
                    dashed: false,
                    points: envelope(first, &|t, k| t.d[k][i]),
                }];
                ls.extend(obs.iter().map(|(c, tr)| Line {
                    label: format!("d̂ {}", c.label()),
                    color: color(*c),
                    dashed: false,
                    points: envelope(tr, &|t, k| t.d_hat[k][i]),
                }));
                panel(&p[i], &format!("d {side} [rad/s²]"), &ls)?;
            }
        }
        Figure::DisturbanceTerrain => {
            let (c, tr) = traces[traces.len() - 1];
            let p = root.split_evenly((3, 1));
            let wheel = [RGBColor(210, 30, 30), RGBColor(30, 60, 210)];
            for (i, side) in ["right", "left"].iter().enumerate() {
                let ls = [Line {
                    label: format!("d {side} ({})", c.label()),
                    color: wheel[i],
                    dashed: false,
                    points: envelope(tr, &|t, k| t.d[k][i]),
                }];
                panel(&p[i], &format!("d {side} [rad/s²]"), &ls)?;
            }
            regions_over_time(&p[2], traces, map)?;
        }
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(true)
}

/// A line to draw: label, style, and (t or x, value) points.
struct Line {
    label: String,
    color: RGBColor,
    dashed: bool,
    points: Vec<(f64, f64)>,
}

impl Line {
    /// A controller's solid line, in its legend label and colour.
    fn of(c: Controller, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: c.label().to_string(),
            color: color(c),
            dashed: false,
            points,
        }
    }
}

/// (t, value) points of `get` over `trace`, thinned to a min/max envelope per bucket.
fn envelope(trace: &Trace, get: &dyn Fn(&Trace, usize) -> f64) -> Vec<(f64, f64)> {
    let n = trace.len();
    if n <= 2 * MAX_BUCKETS {
        return (0..n).map(|k| (trace.t[k], get(trace, k))).collect();
    }
    let per = n.div_ceil(MAX_BUCKETS);
    let mut out = Vec::with_capacity(2 * MAX_BUCKETS);
    for start in (0..n).step_by(per) {
        let end = (start + per).min(n);
        let (mut lo, mut hi) = (start, start);
        for k in start..end {
            let v = get(trace, k);
            if v < get(trace, lo) {
                lo = k;
            }
            if v > get(trace, hi) {
                hi = k;
            }
        }
        for k in if lo <= hi { [lo, hi] } else { [hi, lo] } {
            out.push((trace.t[k], get(trace, k)));
        }
    }
    out
}

/// A padded range covering the finite values of `vals`.
fn range_of(vals: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = vals
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return -1.0..1.0;
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        lo.abs().max(1.0) * 0.1
    };
    (lo - pad)..(hi + pad)
}

fn t_range(lines: &[Line]) -> Range<f64> {
    let hi = lines
        .iter()
        .filter_map(|l| l.points.last().map(|p| p.0))
        .fold(0.0, f64::max);
    0.0..hi.max(1e-3)
}

/// A time-series panel with one line per entry and a legend.
fn panel(area: &Area<'_>, y_desc: &str, lines: &[Line]) -> DrawResult<()> {
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    let y = range_of(lines.iter().flat_map(|l| l.points.iter().map(|p| p.1)));
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(LABEL_AREA)
        .build_cartesian_2d(t_range(lines), y)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc(y_desc)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(e)?;
    for l in lines {
        draw_line(&mut chart, l).map_err(e)?;
    }
    legend(&mut chart).map_err(e)
}

fn draw_line<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    l: &Line,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate<From = (f64, f64)>,
{
    let c = l.color;
    let style = c.stroke_width(if l.dashed { 2 } else { 1 });
    let pts = l.points.iter().copied();
    let anno = if l.dashed {
        chart.draw_series(DashedLineSeries::new(pts, 8, 5, style))?
    } else {
        chart.draw_series(LineSeries::new(pts, style))?
    };
    anno.label(l.label.clone())
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], c.stroke_width(3)));
    Ok(())
}

fn legend<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate,
{
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(150, 150, 150))
        .label_font(("sans-serif", 15))
        .draw()
}

/// Fig. 8: deviation on a log axis, so that 10 µm and 0.1 m are both readable.
fn deviation(area: &Area<'_>, traces: &[(Controller, &Trace)]) -> DrawResult<()> {
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    const FLOOR_M: f64 = 1e-7;
    let lines: Vec<Line> = traces
        .iter()
        .map(|(c, tr)| Line::of(*c, envelope(tr, &|t, k| t.deviation[k].max(FLOOR_M))))
        .collect();
    let hi = lines
        .iter()
        .flat_map(|l| l.points.iter().map(|p| p.1))
        .filter(|v| v.is_finite())
        .fold(FLOOR_M * 10.0, f64::max);
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(LABEL_AREA)
        .build_cartesian_2d(t_range(&lines), (FLOOR_M..hi * 2.0).log_scale())
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc("deviation [m] (log)")
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(e)?;
    for l in &lines {
        draw_line(&mut chart, l).map_err(e)?;
    }
    legend(&mut chart).map_err(e)
}

/// Fig. 3: the terrain map as a coloured grid, the reference circle, and each trajectory.
fn trajectory(
    area: &Area<'_>,
    traces: &[(Controller, &Trace)],
    map: &dyn RegionMap,
) -> DrawResult<()> {
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    let xs = range_of(
        traces
            .iter()
            .flat_map(|(_, t)| t.x.iter().chain(&t.x_r).copied()),
    );
    let ys = range_of(
        traces
            .iter()
            .flat_map(|(_, t)| t.y.iter().chain(&t.y_r).copied()),
    );
    // Equal scales on both axes: a circle must look like one.
    let span = (xs.end - xs.start).max(ys.end - ys.start) * 1.1;
    let (cx, cy) = ((xs.start + xs.end) / 2.0, (ys.start + ys.end) / 2.0);
    let xr = (cx - span / 2.0)..(cx + span / 2.0);
    let yr = (cy - span / 2.0)..(cy + span / 2.0);
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(xr.clone(), yr.clone())
        .map_err(e)?;
    const GRID: usize = 90;
    let cell = span / GRID as f64;
    let cells = (0..GRID * GRID).map(|n| {
        let (i, j) = (n % GRID, n / GRID);
        let (x0, y0) = (xr.start + i as f64 * cell, yr.start + j as f64 * cell);
        let r = map.region_at(x0 + cell / 2.0, y0 + cell / 2.0);
        Rectangle::new([(x0, y0), (x0 + cell, y0 + cell)], region_fill(r).filled())
    });
    chart.draw_series(cells).map_err(e)?;
    for (i, name) in map.region_names().iter().enumerate() {
        let fill = region_fill(i);
        chart
            .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
            .map_err(e)?
            .label(name.clone())
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 22, y + 6)], fill.filled()));
    }
    chart
        .configure_mesh()
        .x_desc("x [m]")
        .y_desc("y [m]")
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .disable_mesh()
        .draw()
        .map_err(e)?;
    let (_, first) = traces[0];
    let reference = Line {
        label: "reference".to_string(),
        color: BLACK,
        dashed: true,
        points: thin_xy(&first.x_r, &first.y_r),
    };
    draw_line(&mut chart, &reference).map_err(e)?;
    for (c, tr) in traces {
        let l = Line::of(*c, thin_xy(&tr.x, &tr.y));
        draw_line(&mut chart, &l).map_err(e)?;
    }
    legend(&mut chart).map_err(e)
}

/// Every n-th (x, y) point, keeping at most ~4000 and always the last.
fn thin_xy(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    let step = x.len().div_ceil(4000).max(1);
    let mut pts: Vec<_> = x
        .iter()
        .zip(y)
        .step_by(step)
        .map(|(a, b)| (*a, *b))
        .collect();
    if let (Some(a), Some(b)) = (x.last(), y.last()) {
        pts.push((*a, *b));
    }
    pts
}

/// Fig. 11, bottom panel: the region index of each controller's run over time.
fn regions_over_time(
    area: &Area<'_>,
    traces: &[(Controller, &Trace)],
    map: &dyn RegionMap,
) -> DrawResult<()> {
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    let names = map.region_names();
    let n = names.len().max(1) as f64;
    let lines: Vec<Line> = traces
        .iter()
        .map(|(c, tr)| Line::of(*c, envelope(tr, &|t, k| t.region[k] as f64)))
        .collect();
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(LABEL_AREA)
        .build_cartesian_2d(t_range(&lines), -0.5..(n - 0.5))
        .map_err(e)?;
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
        .y_desc("terrain region")
        .y_labels(names.len().max(1) * 2 + 1)
        .y_label_formatter(&label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()
        .map_err(e)?;
    for l in &lines {
        draw_line(&mut chart, l).map_err(e)?;
    }
    legend(&mut chart).map_err(e)
}

#[cfg(test)]
mod tests;
