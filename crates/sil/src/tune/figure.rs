//! The Pareto figure of a tuning: tracking accuracy (mean dev_rms) against control
//! activity (mean hf_u) on the held-out members, one point per weight, and the
//! scenario's own gains, on log–log axes.

use crate::output::{OutputError, write_atomic};
use plotters::prelude::*;
use std::path::Path;

/// How a point is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// Tuned gains: a filled circle.
    Tuned,
    /// The scenario's own (paper) gains: an open square.
    Scenario,
}

/// One point of the figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Mean hf_u \[N m\].
    pub hf_u: f64,
    /// Mean dev_rms \[m\].
    pub dev_rms: f64,
    /// Written next to the point (e.g. `w = 1`).
    pub label: String,
}

/// Points of one controller and kind, in one colour.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Colour (r, g, b).
    pub rgb: (u8, u8, u8),
    /// How its points are drawn.
    pub marker: Marker,
    /// Its points, joined by a line when there are several tuned ones.
    pub points: Vec<Point>,
}

/// Why the figure could not be written.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// No finite, positive point to draw.
    #[error("pareto figure: no point with finite, positive dev_rms and hf_u")]
    Empty,
    /// plotters failed.
    #[error("pareto figure: {0}")]
    Draw(String),
    /// Writing the file failed.
    #[error(transparent)]
    Write(#[from] OutputError),
}

fn log_range(values: impl Iterator<Item = f64>) -> Option<std::ops::Range<f64>> {
    let (lo, hi) = values.fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    // Whole decades, so that the log axis has labelled ticks however narrow the data.
    (lo.is_finite() && lo > 0.0)
        .then(|| 0.999 * 10f64.powf(lo.log10().floor())..10f64.powf((hi * 1.0001).log10().ceil()))
}

/// `v` to three significant digits, without trailing zeros (axis labels).
fn three_digits(v: f64) -> String {
    if !(v.is_finite() && v > 0.0) {
        return format!("{v}");
    }
    let decimals = (2.0 - v.log10().floor()).max(0.0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The figure as SVG text, titled `title`.
///
/// # Errors
/// No drawable point, or a plotters error.
pub fn svg(title: &str, series: &[Series]) -> Result<String, FigureError> {
    let drawable = |p: &&Point| p.hf_u.is_finite() && p.hf_u > 0.0 && p.dev_rms > 0.0;
    let pts = || series.iter().flat_map(|s| s.points.iter().filter(drawable));
    let x = log_range(pts().map(|p| p.hf_u)).ok_or(FigureError::Empty)?;
    let y = log_range(pts().map(|p| p.dev_rms * 1e3)).ok_or(FigureError::Empty)?;
    let e = |e: DrawingAreaErrorKind<_>| FigureError::Draw(e.to_string());
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (1000, 700)).into_drawing_area();
        root.fill(&WHITE).map_err(e)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 24))
            .margin(20)
            .x_label_area_size(55)
            .y_label_area_size(80)
            .build_cartesian_2d(x.log_scale(), y.log_scale())
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_label_formatter(&|v| three_digits(*v))
            .y_label_formatter(&|v| three_digits(*v))
            .x_desc("control activity: mean hf_u, held-out members [N m]")
            .y_desc("tracking: mean dev_rms, held-out members [mm]")
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 18))
            .draw()
            .map_err(e)?;
        for s in series {
            let colour = RGBColor(s.rgb.0, s.rgb.1, s.rgb.2);
            let xy: Vec<(f64, f64)> = s
                .points
                .iter()
                .filter(drawable)
                .map(|p| (p.hf_u, p.dev_rms * 1e3))
                .collect();
            if s.marker == Marker::Tuned && xy.len() > 1 {
                let mut line = xy.clone();
                line.sort_by(|a, b| a.0.total_cmp(&b.0));
                chart
                    .draw_series(LineSeries::new(line, colour.mix(0.5).stroke_width(2)))
                    .map_err(e)?;
            }
            let style = match s.marker {
                Marker::Tuned => colour.filled(),
                Marker::Scenario => colour.stroke_width(3),
            };
            let marker = s.marker;
            let anno =
                match marker {
                    Marker::Tuned => chart
                        .draw_series(xy.iter().map(|&p| Circle::new(p, 7, style)))
                        .map_err(e)?,
                    Marker::Scenario => chart
                        .draw_series(xy.iter().map(|&p| {
                            EmptyElement::at(p) + Rectangle::new([(-8, -8), (8, 8)], style)
                        }))
                        .map_err(e)?,
                };
            anno.label(s.label.clone())
                .legend(move |(lx, ly)| match marker {
                    Marker::Tuned => Circle::new((lx + 10, ly), 6, style).into_dyn(),
                    Marker::Scenario => {
                        Rectangle::new([(lx + 4, ly - 6), (lx + 16, ly + 6)], style).into_dyn()
                    }
                });
            chart
                .draw_series(s.points.iter().filter(drawable).map(|p| {
                    EmptyElement::at((p.hf_u, p.dev_rms * 1e3))
                        + Text::new(
                            p.label.clone(),
                            (10, -18),
                            ("sans-serif", 15).into_font().color(&colour),
                        )
                }))
                .map_err(e)?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .label_font(("sans-serif", 16))
            .draw()
            .map_err(e)?;
        root.present().map_err(e)?;
    }
    Ok(out)
}

/// [`svg`] written to `path`.
///
/// # Errors
/// As [`svg`], or the file cannot be written.
pub fn write(path: &Path, title: &str, series: &[Series]) -> Result<(), FigureError> {
    let text = svg(title, series)?;
    write_atomic(path, text.as_bytes())?;
    Ok(())
}
