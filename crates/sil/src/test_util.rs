//! Helpers shared by the unit tests.

use std::path::PathBuf;

/// A fresh, empty directory under the system temp dir, unique per test name and process.
pub fn scratch_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ndo-smc-sil-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

use crate::sim::trace::{Trace, TraceRow};
use crate::verdict::metrics::Metrics;

/// Metrics that are all zero (no t_conv, no observer), for tests to override.
pub fn zero_metrics() -> Metrics {
    Metrics {
        dev_rms: 0.0,
        dev_max: 0.0,
        dev_max_all: 0.0,
        iae_ex: 0.0,
        iae_ey: 0.0,
        iae_eth: 0.0,
        tv_u: 0.0,
        hf_u: 0.0,
        s_rms: 0.0,
        t_conv: None,
        ndo_rms: None,
        d_rms: 0.0,
        d_peak: 0.0,
        energy_u2: 0.0,
        sat_frac: 0.0,
        speed_err_rms: 0.0,
    }
}

/// A trace of `n` periods of `period_s`, row `k` (at `t = k·period_s`) from `row(k, t)`.
pub fn synthetic(
    period_s: f64,
    n: usize,
    observer: bool,
    row: impl Fn(usize, f64) -> TraceRow,
) -> Trace {
    let mut tr = Trace::new(period_s, observer).unwrap();
    for k in 0..n {
        tr.push(&row(k, k as f64 * period_s));
    }
    tr
}
