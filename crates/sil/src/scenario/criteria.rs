//! `[[criteria]]`: a scenario's own pass criteria, judged like the paper's claims.
//!
//! ```toml
//! [[criteria]]
//! metric = "dev_max"        # a metric of metrics.json (SI units)
//! controller = "smc_ndo"
//! max = 5e-3                # or min = …, or below = "smc", or above = "smc"
//! preset = "mybot"          # optional: every preset when left out
//! ```

use crate::controller::Controller;
use serde::Deserialize;

/// One criterion: `controller`'s `metric` against a bound or another controller.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Criterion {
    /// A short name for the report (default: the criterion in words).
    pub name: Option<String>,
    /// The metric, as named in metrics.json (`dev_rms`, `dev_max`, `hf_u`, `t_conv`, …).
    pub metric: String,
    /// The controller whose metric is judged.
    pub controller: Controller,
    /// The preset it is judged on; every preset of the run when left out.
    pub preset: Option<String>,
    /// The metric must be at most this (SI units).
    pub max: Option<f64>,
    /// The metric must be at least this (SI units).
    pub min: Option<f64>,
    /// The metric must be below this controller's same metric.
    pub below: Option<Controller>,
    /// The metric must be above this controller's same metric.
    pub above: Option<Controller>,
}

/// What a criterion compares its metric with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bound {
    /// At most this value.
    Max(f64),
    /// At least this value.
    Min(f64),
    /// Below this controller's value.
    Below(Controller),
    /// Above this controller's value.
    Above(Controller),
}

impl Criterion {
    /// Its one bound; `None` unless exactly one of `max`, `min`, `below`, `above` is set.
    pub fn bound(&self) -> Option<Bound> {
        match (self.max, self.min, self.below, self.above) {
            (Some(v), None, None, None) => Some(Bound::Max(v)),
            (None, Some(v), None, None) => Some(Bound::Min(v)),
            (None, None, Some(c), None) => Some(Bound::Below(c)),
            (None, None, None, Some(c)) => Some(Bound::Above(c)),
            _ => None,
        }
    }

    /// The criterion in words (`smc_ndo dev_max ≤ 0.005`, `smc_ndo hf_u < smc hf_u`).
    pub fn statement(&self) -> String {
        let (c, m) = (self.controller, &self.metric);
        let rule = match self.bound() {
            Some(Bound::Max(v)) => format!("{c} {m} ≤ {v}"),
            Some(Bound::Min(v)) => format!("{c} {m} ≥ {v}"),
            Some(Bound::Below(o)) => format!("{c} {m} < {o} {m}"),
            Some(Bound::Above(o)) => format!("{c} {m} > {o} {m}"),
            None => format!("{c} {m}"),
        };
        match &self.name {
            Some(n) => format!("{n}: {rule}"),
            None => rule,
        }
    }
}
