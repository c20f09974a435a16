//! The residual figure: per wheel the filtered torque and the model's, and the residuals.

use super::fit::Fit;
use super::regress::Regression;
use plotters::prelude::*;
use std::ops::Range;

/// Name of the figure's file in the output directory.
pub const FIGURE_FILE: &str = "identify_residuals.svg";

/// Why the figure could not be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("drawing {FIGURE_FILE}: {0}")]
pub struct FigureError(String);

const MEASURED: RGBColor = RGBColor(90, 90, 90);
const MODEL: RGBColor = RGBColor(31, 119, 180);
const RESIDUAL: [RGBColor; 2] = [RGBColor(214, 39, 40), RGBColor(44, 160, 44)];

fn range(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less) {
        let c = if lo.is_finite() { lo } else { 0.0 };
        return (c - 1.0)..(c + 1.0);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad)..(hi + pad)
}

type Series = (String, RGBColor, u32, Vec<(f64, f64)>);

fn panel(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    title: &str,
    y_desc: &str,
    t: Range<f64>,
    lines: &[Series],
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    let y = range(lines.iter().flat_map(|l| l.3.iter().map(|p| p.1)));
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 20))
        .margin(14)
        .x_label_area_size(40)
        .y_label_area_size(90)
        .build_cartesian_2d(t, y)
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
    for (label, color, width, points) in lines {
        let style = color.stroke_width(*width);
        chart
            .draw_series(LineSeries::new(points.iter().copied(), style))
            .map_err(e)?
            .label(label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font(("sans-serif", 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(e)?;
    Ok(())
}

/// The SVG text of the figure for `regression` and its `fit`.
///
/// # Errors
/// [`FigureError`] with the backend's message.
pub fn render(regression: &Regression, fit: &Fit) -> Result<String, FigureError> {
    let n = regression.rows();
    let t = &regression.t;
    let t_range = range(t.iter().copied());
    let fitted: Vec<f64> = regression
        .y
        .iter()
        .zip(&fit.residual)
        .map(|(y, e)| y - e)
        .collect();
    let wheel = |i: usize, v: &[f64]| -> Vec<(f64, f64)> {
        t.iter()
            .copied()
            .zip(v[i * n..(i + 1) * n].iter().copied())
            .collect()
    };
    let y: Vec<f64> = regression.y.iter().copied().collect();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1200, 960)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| FigureError(e.to_string()))?;
        let root = root
            .titled(
                &format!(
                    "Identification: filtered wheel torque and the fitted model (R² = {:.4}, residual RMS {:.4} N m)",
                    fit.r_squared, fit.residual_rms
                ),
                ("sans-serif", 22),
            )
            .map_err(|e| FigureError(e.to_string()))?;
        let areas = root.split_evenly((3, 1));
        for (i, name) in ["right", "left"].into_iter().enumerate() {
            panel(
                &areas[i],
                &format!("{name} wheel"),
                "torque [N m]",
                t_range.clone(),
                &[
                    ("logged (filtered)".into(), MEASURED, 3, wheel(i, &y)),
                    ("model".into(), MODEL, 1, wheel(i, &fitted)),
                ],
            )
            .map_err(FigureError)?;
        }
        panel(
            &areas[2],
            "residual: logged − model",
            "residual [N m]",
            t_range,
            &[
                ("right".into(), RESIDUAL[0], 1, wheel(0, &fit.residual)),
                ("left".into(), RESIDUAL[1], 1, wheel(1, &fit.residual)),
            ],
        )
        .map_err(FigureError)?;
        root.present().map_err(|e| FigureError(e.to_string()))?;
    }
    Ok(svg)
}
