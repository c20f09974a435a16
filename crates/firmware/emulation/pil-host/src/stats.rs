//! Instruction-count statistics of one measured function, shared by every measurement.

use serde::Serialize;

/// Instruction counts of one measured function over a replay.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Stats {
    /// Calls measured.
    pub calls: usize,
    /// Fewest instructions in one call.
    pub min: u64,
    /// Mean instructions per call.
    pub mean: f64,
    /// Most instructions in one call (what a deadline must cover).
    pub max: u64,
}

impl Stats {
    /// Statistics of the plugin's raw `counts` less the marker `overhead`; there must
    /// be exactly `expected` of them.
    pub fn of(counts: &[u64], overhead: u64, expected: usize) -> Result<Self, String> {
        if counts.len() != expected {
            return Err(format!(
                "expected {expected} counted steps, the plugin saw {}",
                counts.len()
            ));
        }
        let net = counts.iter().map(|c| c.saturating_sub(overhead));
        let (min, max) = net
            .clone()
            .fold((u64::MAX, 0), |(lo, hi), c| (lo.min(c), hi.max(c)));
        if expected == 0 {
            return Err("no counted steps".into());
        }
        Ok(Self {
            calls: expected,
            min,
            mean: net.sum::<u64>() as f64 / expected as f64,
            max,
        })
    }
}
