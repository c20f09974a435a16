//! Helpers shared by the unit tests.

use std::path::PathBuf;

/// A fresh, empty directory under the system temp dir, unique per test name and process.
pub fn scratch_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ndo-smc-sil-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

use crate::trace::{Trace, TraceRow};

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
