//! The stacked time-series panels of every figure but Fig. 3: which lines each holds, on
//! which axis, and a panel of its own for a line that would flatten the others.

use super::figure::Figure;
use super::line::{Line, envelope};
use super::palette::color;
use super::regions::RegionMap;
use crate::controller::Controller;
use crate::sim::trace::Trace;
use plotters::prelude::*;

/// The y axis of a panel.
pub(super) enum Axis {
    /// Linear, over the lines' values.
    Linear,
    /// Logarithmic from [`FLOOR_MM`] up, for deviations in mm.
    LogMm,
    /// The terrain region indices, labelled with the regions' names.
    Regions(Vec<String>),
}

/// One stacked time-series panel of a figure.
pub(super) struct Panel {
    pub(super) y_desc: String,
    pub(super) axis: Axis,
    pub(super) lines: Vec<Line>,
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
pub(super) const FLOOR_MM: f64 = 1e-4;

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
pub(super) fn panels(
    fig: Figure,
    traces: &[(Controller, &Trace)],
    map: &dyn RegionMap,
) -> Option<Vec<Panel>> {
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
