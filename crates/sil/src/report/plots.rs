//! Figures matching the paper's Figs. 3–11, one SVG per figure, from one trace per controller.
//!
//! Reading order, each module importing only from those above it:
//!
//! - [`area`]: the drawing area and its error type.
//! - [`palette`]: a colour per controller and per terrain region.
//! - [`figure`]: the figures, their files and captions.
//! - [`regions`]: the terrain map as the figures see it.
//! - [`legend`]: the legend strip beside a chart.
//! - [`line`]: lines to draw, and long traces thinned to points.
//! - [`panels`]: which lines each time-series panel holds, on which axis.
//! - [`chart`]: one panel drawn, and a line drawn into a chart.
//! - [`trajectory`]: Fig. 3.
//! - this file: a figure rendered to SVG, and every figure written.

mod area;
mod chart;
mod figure;
mod legend;
mod line;
mod palette;
mod panels;
mod regions;
mod trajectory;

pub use figure::Figure;
pub use line::MAX_BUCKETS;
pub use palette::color;
pub use regions::{FnRegionMap, RegionMap};

use crate::controller::Controller;
use crate::output::{OutputError, write_atomic};
use crate::sim::trace::Trace;
use area::{Area, DrawResult};
use legend::LEGEND_WIDTH;
use panels::{Panel, panels};
use plotters::prelude::*;
use std::path::{Path, PathBuf};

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

/// Figure `fig` onto `root`: its title, then Fig. 3's map or the stacked panels.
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
        trajectory::trajectory(&root, traces, map)?;
    } else {
        let areas = root.split_evenly((panels.len().max(1), 1));
        for (area, p) in areas.iter().zip(panels) {
            chart::panel(area, p)?;
        }
    }
    root.present().map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests;
