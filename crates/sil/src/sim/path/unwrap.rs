//! A continuous heading from `atan2`: the branch nearest a sampled continuous estimate.

use std::f64::consts::TAU;

/// The heading sampled on a uniform grid and unwrapped sample to sample; between samples
/// it chooses the 2π branch of an exact `atan2` value, so the result is exact and
/// continuous as long as the heading turns by less than π between two samples.
#[derive(Debug, Clone)]
pub struct Unwrap {
    start: f64,
    step: f64,
    samples: Vec<f64>,
}

impl Unwrap {
    /// Samples `heading` (values in (−π, π]) at `n + 1` points over [start, end].
    pub fn sample(start: f64, end: f64, n: usize, heading: impl Fn(f64) -> f64) -> Self {
        let n = n.max(1);
        let step = (end - start) / n as f64;
        let mut samples: Vec<f64> = Vec::with_capacity(n + 1);
        for i in 0..=n {
            let raw = heading(start + i as f64 * step);
            let v = match samples.last() {
                Some(&prev) => nearest_branch(raw, prev),
                None => raw,
            };
            samples.push(v);
        }
        Self {
            start,
            step,
            samples,
        }
    }

    /// `raw` (an `atan2` value at parameter `u`) on the branch of the sampled heading.
    pub fn fix(&self, u: f64, raw: f64) -> f64 {
        let last = self.samples.len() - 1;
        let x = ((u - self.start) / self.step).clamp(0.0, last as f64);
        let i = (x.floor() as usize).min(last.saturating_sub(1));
        let f = x - i as f64;
        let estimate = self.samples[i] + f * (self.samples[(i + 1).min(last)] - self.samples[i]);
        nearest_branch(raw, estimate)
    }
}

/// `raw` + 2πk nearest to `near`.
pub fn nearest_branch(raw: f64, near: f64) -> f64 {
    raw + TAU * ((near - raw) / TAU).round()
}
