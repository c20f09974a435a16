//! Figures matching the paper's Figs. 3–11, one SVG per figure, from one trace per controller.
//!
//! Long runs are thinned for drawing by a min/max envelope per time bucket, so that
//! chattering stays visible while each SVG stays small (≤ 2·[`MAX_BUCKETS`] points per line).

use crate::controller::Controller;
use crate::output::{OutputError, write_atomic};
use crate::sim::trace::Trace;
use legend::{Entry, LEGEND_WIDTH, Swatch, legend_beside};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::ops::Range;
use std::path::{Path, PathBuf};

mod legend;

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
    /// Fig. 3: x–y trajectories over the terrain map, with the reference path.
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
    let panels = match fig {
        Figure::Trajectory => Vec::new(),
        _ => match panels(fig, traces, map) {
            Some(p) => p,
            None => return Ok(None),
        },
    };
    let size = if fig == Figure::Trajectory {
        (900 + LEGEND_WIDTH, 900)
    } else {
        (1100 + LEGEND_WIDTH, 80 + PANEL_HEIGHT * panels.len() as u32)
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        draw(fig, &root, traces, map, &panels).map_err(draw_err)?;
    }
    Ok(Some(svg))
}

/// Height of one time-series panel \[px\].
const PANEL_HEIGHT: u32 = 300;

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;
type DrawResult<T> = Result<T, String>;

/// The y axis of a panel.
enum Axis {
    /// Linear, over the lines' values.
    Linear,
    /// Logarithmic from [`FLOOR_MM`] up, for deviations in mm.
    LogMm,
    /// The terrain region indices, labelled with the regions' names.
    Regions(Vec<String>),
}

/// One stacked time-series panel of a figure.
struct Panel {
    y_desc: String,
    axis: Axis,
    lines: Vec<Line>,
}

impl Panel {
    fn linear(y_desc: impl Into<String>, lines: Vec<Line>) -> Self {
        Self {
            y_desc: y_desc.into(),
            axis: Axis::Linear,
            lines,
        }
    }
}

/// Smallest deviation Fig. 8 shows \[mm\] (exact zeros are drawn at it).
const FLOOR_MM: f64 = 1e-4;

/// A line's range, 1st to 99th percentile of its drawn points (start transients and
/// single spikes do not count), as (low, high).
fn core_range(l: &Line) -> (f64, f64) {
    let mut v: Vec<f64> = l
        .points
        .iter()
        .map(|p| p.1)
        .filter(|v| v.is_finite())
        .collect();
    if v.is_empty() {
        return (0.0, 0.0);
    }
    v.sort_by(f64::total_cmp);
    let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
    (at(0.01), at(0.99))
}

/// How much wider than every other line's a line's core range must be to get a panel of
/// its own, so that it does not flatten the others into one line.
const OWN_PANEL_RATIO: f64 = 2.0;

/// `p` as one panel, or two when one controller's range dwarfs the others' (at least
/// [`OWN_PANEL_RATIO`] × the widest of the rest; e.g. `pid_fwd`'s limit cycle): the others,
/// then that one alone, with its name on the axis. Linear panels only: a log axis shows
/// every range.
fn split_dwarfing(p: Panel) -> Vec<Panel> {
    if p.lines.len() < 3 || !matches!(p.axis, Axis::Linear) {
        return vec![p];
    }
    let spans: Vec<f64> = p
        .lines
        .iter()
        .map(|l| {
            let (lo, hi) = core_range(l);
            hi - lo
        })
        .collect();
    let Some(widest) = (0..spans.len()).max_by(|&a, &b| spans[a].total_cmp(&spans[b])) else {
        return vec![p];
    };
    let rest = spans
        .iter()
        .enumerate()
        .filter(|&(i, _)| i != widest)
        .map(|(_, s)| *s)
        .fold(0.0, f64::max);
    if spans[widest] <= OWN_PANEL_RATIO * rest {
        return vec![p];
    }
    let mut lines = p.lines;
    let alone = lines.remove(widest);
    let y_desc = format!("{} ({} alone)", p.y_desc, alone.label);
    vec![
        Panel {
            y_desc: p.y_desc,
            axis: p.axis,
            lines,
        },
        Panel::linear(y_desc, vec![alone]),
    ]
}

/// The panels of every figure but Fig. 3, top to bottom; `None` when the figure does not
/// apply.
fn panels(fig: Figure, traces: &[(Controller, &Trace)], map: &dyn RegionMap) -> Option<Vec<Panel>> {
    let lines = |get: &dyn Fn(&Trace, usize) -> f64| -> Vec<Line> {
        traces
            .iter()
            .map(|(c, tr)| Line::of(*c, envelope(tr, get)))
            .collect()
    };
    let sides = ["right", "left"];
    let out = match fig {
        Figure::Trajectory => return None,
        Figure::PositionErrors => vec![
            Panel::linear("e_x [m]", lines(&|t, k| t.e_x[k])),
            Panel::linear("e_y [m]", lines(&|t, k| t.e_y[k])),
        ],
        Figure::HeadingError => vec![Panel::linear("e_θ [rad]", lines(&|t, k| t.e_theta[k]))],
        Figure::Torques => (0..2)
            .map(|i| {
                Panel::linear(
                    format!("τ {} [N m]", sides[i]),
                    lines(&|t, k| t.torque[k][i]),
                )
            })
            .collect(),
        Figure::WheelSpeeds => (0..2)
            .map(|i| {
                let mut ls = lines(&|t, k| t.w[k][i]);
                let (c, tr) = traces[traces.len() - 1];
                ls.push(Line {
                    label: format!("w_d ({})", c.label()),
                    color: BLACK,
                    width: 1,
                    dashed: true,
                    points: envelope(tr, &|t, k| t.w_ref[k][i]),
                });
                Panel::linear(format!("w {} [rad/s]", sides[i]), ls)
            })
            .collect(),
        Figure::Deviation => deviation_panels(traces),
        Figure::SlidingSurfaces => {
            let smc: Vec<_> = traces
                .iter()
                .copied()
                .filter(|(c, _)| c.name().starts_with("smc"))
                .collect();
            let chosen = if smc.is_empty() { traces } else { &smc[..] };
            (0..2)
                .map(|i| {
                    let ls = chosen
                        .iter()
                        .map(|(c, tr)| Line::of(*c, envelope(tr, &|t, k| t.s[k][i])))
                        .collect();
                    Panel::linear(format!("s {} [rad/s]", sides[i]), ls)
                })
                .collect()
        }
        Figure::Observer => observer_panels(traces)?,
        Figure::DisturbanceTerrain => {
            let (c, tr) = traces[traces.len() - 1];
            let wheel = [RGBColor(210, 30, 30), RGBColor(30, 60, 210)];
            let mut p: Vec<Panel> = (0..2)
                .map(|i| {
                    Panel::linear(
                        format!("d {} [rad/s²]", sides[i]),
                        vec![Line {
                            label: format!("d {} ({})", sides[i], c.label()),
                            color: wheel[i],
                            width: 1,
                            dashed: false,
                            points: envelope(tr, &|t, k| t.d[k][i]),
                        }],
                    )
                })
                .collect();
            p.push(Panel {
                y_desc: "terrain region".to_string(),
                axis: Axis::Regions(map.region_names()),
                lines: lines(&|t, k| t.region[k] as f64),
            });
            p
        }
    };
    Some(out.into_iter().flat_map(split_dwarfing).collect())
}

/// Fig. 8: every controller's deviation in mm on a log axis; below it, when both ran,
/// SMC-NDO in f32 minus in fixed point, which the log panel cannot tell apart.
fn deviation_panels(traces: &[(Controller, &Trace)]) -> Vec<Panel> {
    let mm = |tr: &Trace| envelope(tr, &|t, k| (t.deviation[k] * 1e3).max(FLOOR_MM));
    let mut out = vec![Panel {
        y_desc: "deviation [mm] (log)".to_string(),
        axis: Axis::LogMm,
        lines: traces.iter().map(|(c, tr)| Line::of(*c, mm(tr))).collect(),
    }];
    let find = |want: Controller| traces.iter().find(|(c, _)| *c == want).map(|(_, t)| *t);
    if let (Some(f32_run), Some(fixed)) = (find(Controller::SmcNdo), find(Controller::SmcNdoFixed))
        && f32_run.len() == fixed.len()
    {
        out.push(Panel::linear(
            "deviation f32 − fixed [mm]",
            vec![Line {
                label: format!(
                    "{} − {}",
                    Controller::SmcNdo.label(),
                    Controller::SmcNdoFixed.label()
                ),
                color: color(Controller::SmcNdoFixed),
                width: 1,
                dashed: false,
                points: envelope(f32_run, &|t, k| (t.deviation[k] - fixed.deviation[k]) * 1e3),
            }],
        ));
    }
    out
}

/// Fig. 10, per wheel: the true d under the estimates d̂ (d drawn wide and pale so that
/// a d̂ on top of it leaves it visible), then the estimation error d − d̂.
fn observer_panels(traces: &[(Controller, &Trace)]) -> Option<Vec<Panel>> {
    let obs: Vec<_> = traces.iter().filter(|(_, t)| t.has_observer()).collect();
    let (_, first) = obs.first()?;
    let mut out = Vec::new();
    for (i, side) in ["right", "left"].iter().enumerate() {
        let mut ls = vec![Line {
            label: "d (true)".to_string(),
            color: RGBColor(150, 150, 150),
            width: 5,
            dashed: false,
            points: envelope(first, &|t, k| t.d[k][i]),
        }];
        ls.extend(obs.iter().map(|(c, tr)| Line {
            label: format!("d̂ {}", c.label()),
            ..Line::of(*c, envelope(tr, &|t, k| t.d_hat[k][i]))
        }));
        out.push(Panel::linear(format!("d, d̂ {side} [rad/s²]"), ls));
        let errors = obs
            .iter()
            .map(|(c, tr)| Line {
                label: format!("d − d̂ {}", c.label()),
                ..Line::of(*c, envelope(tr, &|t, k| t.d[k][i] - t.d_hat[k][i]))
            })
            .collect();
        out.push(Panel::linear(format!("d − d̂ {side} [rad/s²]"), errors));
    }
    Some(out)
}

fn draw(
    fig: Figure,
    root: &Area<'_>,
    traces: &[(Controller, &Trace)],
    map: &dyn RegionMap,
    panels: &[Panel],
) -> DrawResult<()> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root
        .titled(fig.caption(), ("sans-serif", 26))
        .map_err(|e| e.to_string())?;
    if fig == Figure::Trajectory {
        trajectory(&root, traces, map)?;
    } else {
        let areas = root.split_evenly((panels.len().max(1), 1));
        for (area, p) in areas.iter().zip(panels) {
            panel(area, p)?;
        }
    }
    root.present().map_err(|e| e.to_string())
}

/// A line to draw: label, style, and (t or x, value) points.
struct Line {
    label: String,
    color: RGBColor,
    /// Stroke width \[px\].
    width: u32,
    dashed: bool,
    points: Vec<(f64, f64)>,
}

impl Line {
    /// A controller's line, in its legend label, colour and stroke. SMC-NDO in fixed point
    /// is dashed and thin, SMC-NDO wider beneath it: the two nearly coincide, and this
    /// way both stay visible.
    fn of(c: Controller, points: Vec<(f64, f64)>) -> Self {
        let (width, dashed) = match c {
            Controller::SmcNdo => (3, false),
            Controller::SmcNdoFixed => (1, true),
            _ => (1, false),
        };
        Self {
            label: c.label().to_string(),
            color: color(c),
            width,
            dashed,
            points,
        }
    }

    fn entry(&self) -> Entry {
        Entry {
            label: self.label.clone(),
            swatch: Swatch::Line {
                color: self.color,
                width: self.width,
                dashed: self.dashed,
            },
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

/// Axis labels of a log axis in mm: plain decimals (0.001, 0.01, …, 100).
fn decimal_label(v: &f64) -> String {
    let decimals = (-libm::floor(libm::log10(*v))).clamp(0.0, 9.0) as usize;
    format!("{v:.decimals$}")
}

/// One stacked time-series panel, its legend in a strip to the right of the data.
fn panel(area: &Area<'_>, p: &Panel) -> DrawResult<()> {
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
            chart
                .configure_mesh()
                .x_desc("t [s]")
                .y_desc(p.y_desc.as_str())
                .y_label_formatter(&decimal_label)
                .label_style(("sans-serif", 15))
                .axis_desc_style(("sans-serif", 17))
                .light_line_style(RGBColor(235, 235, 235))
                .draw()
                .map_err(e)?;
            for l in wide_first(&p.lines) {
                draw_line(&mut chart, l).map_err(e)?;
            }
        }
        Axis::Linear => {
            let mut chart = builder
                .build_cartesian_2d(t, range_of(values()))
                .map_err(e)?;
            chart
                .configure_mesh()
                .x_desc("t [s]")
                .y_desc(p.y_desc.as_str())
                .label_style(("sans-serif", 15))
                .axis_desc_style(("sans-serif", 17))
                .light_line_style(RGBColor(235, 235, 235))
                .draw()
                .map_err(e)?;
            for l in wide_first(&p.lines) {
                draw_line(&mut chart, l).map_err(e)?;
            }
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

/// `lines` in drawing order: wider strokes first, so that a thin line on a wide one leaves
/// both visible (the legend keeps the given order).
fn wide_first(lines: &[Line]) -> Vec<&Line> {
    let mut order: Vec<&Line> = lines.iter().collect();
    order.sort_by_key(|l| std::cmp::Reverse(l.width));
    order
}

fn draw_line<'a, DB, CT>(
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

/// Fig. 3: the terrain map as a coloured grid, each trajectory, and the reference path
/// as a wide translucent band under them (visible wherever a robot tracks it). The axes
/// span the reference's and the robots' data, whatever the path.
fn trajectory(
    area: &Area<'_>,
    traces: &[(Controller, &Trace)],
    map: &dyn RegionMap,
) -> DrawResult<()> {
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    let (_, first) = traces[0];
    let reference = Line {
        label: "reference".to_string(),
        color: BLACK,
        width: 7,
        dashed: false,
        points: thin_xy(&first.x_r, &first.y_r),
    };
    let robots: Vec<Line> = traces
        .iter()
        .map(|(c, tr)| Line::of(*c, thin_xy(&tr.x, &tr.y)))
        .collect();
    let mut entries: Vec<Entry> = map
        .region_names()
        .iter()
        .enumerate()
        .map(|(i, name)| Entry {
            label: name.clone(),
            swatch: Swatch::Fill(region_fill(i)),
        })
        .collect();
    entries.push(Entry {
        label: reference.label.clone(),
        swatch: Swatch::Band(REFERENCE_ALPHA),
    });
    entries.extend(robots.iter().map(Line::entry));
    let data = legend_beside(area, &entries)?;
    let (xr, yr) = xy_window(traces);
    let span = xr.end - xr.start;
    let mut chart = ChartBuilder::on(&data)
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
    chart
        .configure_mesh()
        .x_desc("x [m]")
        .y_desc("y [m]")
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .disable_mesh()
        .draw()
        .map_err(e)?;
    chart
        .draw_series(LineSeries::new(
            reference.points.iter().copied(),
            BLACK.mix(REFERENCE_ALPHA).stroke_width(reference.width),
        ))
        .map_err(e)?;
    for l in wide_first(&robots) {
        draw_line(&mut chart, l).map_err(e)?;
    }
    Ok(())
}

/// Fig. 3's x and y ranges \[m\]: a square over every reference and robot position, so
/// any path is in view and a circle looks like one.
fn xy_window(traces: &[(Controller, &Trace)]) -> (Range<f64>, Range<f64>) {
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
    let span = (xs.end - xs.start).max(ys.end - ys.start) * 1.1;
    let (cx, cy) = ((xs.start + xs.end) / 2.0, (ys.start + ys.end) / 2.0);
    (
        (cx - span / 2.0)..(cx + span / 2.0),
        (cy - span / 2.0)..(cy + span / 2.0),
    )
}

/// Opacity of Fig. 3's reference band.
const REFERENCE_ALPHA: f64 = 0.3;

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

#[cfg(test)]
mod tests;
