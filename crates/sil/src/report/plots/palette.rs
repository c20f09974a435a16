//! Colours: one per controller, stable across figures, and one per terrain region.

use crate::controller::Controller;
use plotters::prelude::*;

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

/// Fill colours of the terrain regions, repeating.
const REGION_FILL: [RGBColor; 6] = [
    RGBColor(240, 200, 190),
    RGBColor(245, 230, 180),
    RGBColor(205, 235, 205),
    RGBColor(200, 220, 240),
    RGBColor(225, 210, 240),
    RGBColor(220, 220, 220),
];

/// Fill colour of terrain region `i`.
pub(super) fn region_fill(i: usize) -> RGBColor {
    REGION_FILL[i % REGION_FILL.len()]
}
