//! A panel's legend, drawn in a strip to the right of the data so that it covers none.

use super::area::{Area, DrawResult};
use plotters::prelude::*;

/// Width of the legend strip \[px\].
pub const LEGEND_WIDTH: u32 = 250;

/// Row height of one legend entry \[px\].
const ROW: i32 = 22;

/// How an entry is drawn next to its label.
pub enum Swatch {
    /// A line of that colour and width \[px\], dashed or solid.
    Line {
        /// Colour.
        color: RGBColor,
        /// Stroke width \[px\].
        width: u32,
        /// Dashed or solid.
        dashed: bool,
    },
    /// A filled square (a terrain region).
    Fill(RGBColor),
    /// A wide black band of that opacity (Fig. 3's reference).
    Band(f64),
}

/// One legend row.
pub struct Entry {
    /// Label text.
    pub label: String,
    /// Its swatch.
    pub swatch: Swatch,
}

/// Draws `entries` in a strip at the right of `area`; returns the rest, for the data.
pub fn legend_beside<'a>(area: &Area<'a>, entries: &[Entry]) -> DrawResult<Area<'a>> {
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    let (w, _) = area.dim_in_pixel();
    let (data, strip) = area.split_horizontally(w.saturating_sub(LEGEND_WIDTH) as i32);
    let font = ("sans-serif", 15).into_font();
    for (i, entry) in entries.iter().enumerate() {
        let y = 30 + ROW * i as i32;
        let (x0, x1) = (8, 34);
        match entry.swatch {
            Swatch::Line {
                color,
                width,
                dashed,
            } => {
                let style = color.stroke_width(width.max(2));
                if dashed {
                    for (a, b) in [(x0, x0 + 6), (x0 + 10, x0 + 16), (x0 + 20, x1)] {
                        strip
                            .draw(&PathElement::new(vec![(a, y), (b, y)], style))
                            .map_err(e)?;
                    }
                } else {
                    strip
                        .draw(&PathElement::new(vec![(x0, y), (x1, y)], style))
                        .map_err(e)?;
                }
            }
            Swatch::Fill(c) => strip
                .draw(&Rectangle::new([(x0, y - 7), (x1, y + 7)], c.filled()))
                .map_err(e)?,
            Swatch::Band(alpha) => strip
                .draw(&PathElement::new(
                    vec![(x0, y), (x1, y)],
                    BLACK.mix(alpha).stroke_width(7),
                ))
                .map_err(e)?,
        }
        strip
            .draw(&Text::new(
                entry.label.clone(),
                (x1 + 8, y - 8),
                font.clone(),
            ))
            .map_err(e)?;
    }
    Ok(data)
}
