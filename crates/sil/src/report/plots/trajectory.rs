//! Fig. 3: the trajectories over the terrain map, with the reference path.

use super::area::{Area, DrawResult};
use super::chart::{draw_line, wide_first};
use super::legend::{Entry, Swatch, legend_beside};
use super::line::{Line, range_of, thin_xy};
use super::palette::region_fill;
use super::regions::RegionMap;
use crate::controller::Controller;
use crate::sim::trace::Trace;
use plotters::prelude::*;
use std::ops::Range;

/// Fig. 3: the terrain map as a coloured grid, each trajectory, and the reference path
/// as a wide translucent band under them (visible wherever a robot tracks it). The axes
/// span the reference's and the robots' data, whatever the path.
pub(super) fn trajectory(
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
pub(super) fn xy_window(traces: &[(Controller, &Trace)]) -> (Range<f64>, Range<f64>) {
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
