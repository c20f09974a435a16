//! Lines to draw: label, style and points, and the thinning of long traces to points.
//!
//! Long runs are thinned by a min/max envelope per time bucket, so that chattering stays
//! visible while each SVG stays small (≤ 2·[`MAX_BUCKETS`] points per line).

use super::legend::{Entry, Swatch};
use super::palette::color;
use crate::controller::Controller;
use crate::sim::trace::Trace;
use plotters::prelude::*;
use std::ops::Range;

/// Most time buckets per drawn line; each bucket contributes its min and max sample.
pub const MAX_BUCKETS: usize = 1500;

/// A line to draw: label, style, and (t or x, value) points.
pub(super) struct Line {
    pub(super) label: String,
    pub(super) color: RGBColor,
    /// Stroke width \[px\].
    pub(super) width: u32,
    pub(super) dashed: bool,
    pub(super) points: Vec<(f64, f64)>,
}

impl Line {
    /// A controller's line, in its legend label, colour and stroke. SMC-NDO in fixed point
    /// is dashed and thin, SMC-NDO wider beneath it: the two nearly coincide, and this
    /// way both stay visible.
    pub(super) fn of(c: Controller, points: Vec<(f64, f64)>) -> Self {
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

    pub(super) fn entry(&self) -> Entry {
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
pub(super) fn envelope(trace: &Trace, get: &dyn Fn(&Trace, usize) -> f64) -> Vec<(f64, f64)> {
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
pub(super) fn range_of(vals: impl Iterator<Item = f64>) -> Range<f64> {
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

/// The time axis of `lines`: from 0 to the last point's t \[s\].
pub(super) fn t_range(lines: &[Line]) -> Range<f64> {
    let hi = lines
        .iter()
        .filter_map(|l| l.points.last().map(|p| p.0))
        .fold(0.0, f64::max);
    0.0..hi.max(1e-3)
}

/// Every n-th (x, y) point, keeping at most ~4000 and always the last.
pub(super) fn thin_xy(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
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
