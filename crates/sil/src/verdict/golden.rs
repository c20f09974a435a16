//! Golden traces: a small committed excerpt of each controller's run that later
//! runs are diffed against, signal by signal, with absolute tolerances.
//!
//! The excerpt is every [`DECIMATION`]th period of the first [`HORIZON_S`] seconds.
//! `--bless` rewrites the files ([`bless`]); [`check`] reports, per signal that moved,
//! the first step outside tolerance and where the largest difference is.

use crate::output::{OutputError, write_atomic};
use crate::sim::trace::Trace;
use std::fmt;
use std::path::{Path, PathBuf};

/// Keep every 10th control period.
pub const DECIMATION: usize = 10;
/// Keep periods with t < 5 s.
pub const HORIZON_S: f64 = 5.0;

/// A recorded signal and how far a run may move it before the check fails.
#[derive(Debug, Clone, Copy)]
pub struct GoldenSignal {
    /// CSV column name (with unit, as in the trace CSV).
    pub name: &'static str,
    /// Largest accepted |run − golden| at any kept step, in the signal's unit.
    pub tolerance: f64,
    get: fn(&Trace, usize) -> f64,
}

/// The signals kept in golden files, with their absolute tolerances.
///
/// The run is deterministic, so a healthy difference is only last-bit rounding (a
/// different libm or compiler), which a contracting closed loop keeps near 1e-12.
/// The tolerances sit several decades above that and well below what any change of
/// behaviour moves (a 1 % gain change moves τ by ≫ 1e-3 N m in the transient).
pub const SIGNALS: [GoldenSignal; 13] = [
    GoldenSignal {
        name: "x_m",
        tolerance: 1e-6,
        get: |t, k| t.x[k],
    },
    GoldenSignal {
        name: "y_m",
        tolerance: 1e-6,
        get: |t, k| t.y[k],
    },
    GoldenSignal {
        name: "theta_rad",
        tolerance: 1e-6,
        get: |t, k| t.theta[k],
    },
    GoldenSignal {
        name: "w_r_rad_s",
        tolerance: 1e-4,
        get: |t, k| t.w[k][0],
    },
    GoldenSignal {
        name: "w_l_rad_s",
        tolerance: 1e-4,
        get: |t, k| t.w[k][1],
    },
    GoldenSignal {
        name: "tau_r_nm",
        tolerance: 1e-3,
        get: |t, k| t.torque[k][0],
    },
    GoldenSignal {
        name: "tau_l_nm",
        tolerance: 1e-3,
        get: |t, k| t.torque[k][1],
    },
    GoldenSignal {
        name: "s_r_rad_s",
        tolerance: 1e-4,
        get: |t, k| t.s[k][0],
    },
    GoldenSignal {
        name: "s_l_rad_s",
        tolerance: 1e-4,
        get: |t, k| t.s[k][1],
    },
    GoldenSignal {
        name: "d_r_rad_s2",
        tolerance: 1e-2,
        get: |t, k| t.d[k][0],
    },
    GoldenSignal {
        name: "d_l_rad_s2",
        tolerance: 1e-2,
        get: |t, k| t.d[k][1],
    },
    GoldenSignal {
        name: "d_hat_r_rad_s2",
        tolerance: 1e-2,
        get: |t, k| t.d_hat[k][0],
    },
    GoldenSignal {
        name: "d_hat_l_rad_s2",
        tolerance: 1e-2,
        get: |t, k| t.d_hat[k][1],
    },
];

/// Why a golden file cannot be read, written or compared.
#[derive(Debug, thiserror::Error)]
pub enum GoldenError {
    /// No golden file yet: run with `--bless` to create it.
    #[error("golden file {0} does not exist (run with --bless to create it)")]
    Missing(PathBuf),
    /// The file could not be read.
    #[error("cannot read golden file {path}: {source}")]
    Read {
        /// The golden file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not a golden CSV; names the line and what is wrong.
    #[error("golden file {path}, line {line}: {message}")]
    Parse {
        /// The golden file (empty when parsing bytes).
        path: PathBuf,
        /// 1-based line number.
        line: u64,
        /// What is wrong there.
        message: String,
    },
    /// Writing (blessing) failed.
    #[error(transparent)]
    Write(#[from] OutputError),
    /// Serialising the CSV failed.
    #[error("cannot format golden CSV: {0}")]
    Csv(#[from] csv::Error),
}

/// A decimated excerpt: `values[j][row]` is signal `SIGNALS[j]` at `steps[row]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Golden {
    /// Control-period index k of each row.
    pub steps: Vec<usize>,
    /// t = k·T_s of each row \[s\].
    pub t: Vec<f64>,
    /// One column per entry of [`SIGNALS`], in that order.
    pub values: Vec<Vec<f64>>,
}

impl Golden {
    /// Every [`DECIMATION`]th period of `trace` with t < [`HORIZON_S`].
    ///
    /// Controllers without an observer record d̂ as NaN (an empty CSV field).
    pub fn from_trace(trace: &Trace) -> Self {
        let end = trace
            .t
            .iter()
            .position(|&t| t >= HORIZON_S - 1e-9 * trace.period_s())
            .unwrap_or(trace.len());
        let steps: Vec<usize> = (0..end).step_by(DECIMATION).collect();
        let values = SIGNALS
            .iter()
            .map(|s| {
                steps
                    .iter()
                    .map(|&k| {
                        if s.name.starts_with("d_hat") && !trace.has_observer() {
                            f64::NAN
                        } else {
                            (s.get)(trace, k)
                        }
                    })
                    .collect()
            })
            .collect();
        Self {
            t: steps.iter().map(|&k| trace.t[k]).collect(),
            steps,
            values,
        }
    }

    /// The CSV text: header `k,t_s,<signal names>`, shortest round-trip floats, NaN as empty.
    pub fn to_csv_bytes(&self) -> Result<Vec<u8>, csv::Error> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(header())?;
        for (row, k) in self.steps.iter().enumerate() {
            let mut rec = vec![k.to_string(), self.t[row].to_string()];
            rec.extend(self.values.iter().map(|col| fmt_value(col[row])));
            w.write_record(&rec)?;
        }
        w.into_inner().map_err(|e| e.into_error().into())
    }

    /// Parses the CSV of [`Golden::to_csv_bytes`]; `path` is only used in errors.
    pub fn from_csv(bytes: &[u8], path: &Path) -> Result<Self, GoldenError> {
        let perr = |line: u64, message: String| GoldenError::Parse {
            path: path.to_path_buf(),
            line,
            message,
        };
        let mut r = csv::ReaderBuilder::new().from_reader(bytes);
        let got: Vec<String> = r
            .headers()
            .map_err(|e| perr(1, e.to_string()))?
            .iter()
            .map(str::to_string)
            .collect();
        let want = header();
        if got != want {
            return Err(perr(
                1,
                format!(
                    "header is `{}`, expected `{}`",
                    got.join(","),
                    want.join(",")
                ),
            ));
        }
        let mut g = Golden {
            steps: Vec::new(),
            t: Vec::new(),
            values: vec![Vec::new(); SIGNALS.len()],
        };
        for rec in r.records() {
            let rec = rec.map_err(|e| {
                let line = e.position().map_or(0, |p| p.line());
                perr(line, e.to_string())
            })?;
            let line = rec.position().map_or(0, |p| p.line());
            let field = |i: usize| rec.get(i).unwrap_or("");
            let k = field(0)
                .parse::<usize>()
                .map_err(|e| perr(line, format!("column `k`: {e}")))?;
            g.steps.push(k);
            for (i, name) in want.iter().enumerate().skip(1) {
                let v = parse_value(field(i))
                    .map_err(|e| perr(line, format!("column `{name}`: {e}")))?;
                if i == 1 {
                    g.t.push(v);
                } else {
                    g.values[i - 2].push(v);
                }
            }
        }
        Ok(g)
    }
}

fn header() -> Vec<String> {
    ["k", "t_s"]
        .into_iter()
        .chain(SIGNALS.iter().map(|s| s.name))
        .map(str::to_string)
        .collect()
}

fn fmt_value(v: f64) -> String {
    if v.is_nan() {
        String::new()
    } else {
        v.to_string()
    }
}

fn parse_value(s: &str) -> Result<f64, std::num::ParseFloatError> {
    if s.is_empty() {
        Ok(f64::NAN)
    } else {
        s.parse()
    }
}

/// One signal that moved beyond its tolerance.
#[derive(Debug, Clone, PartialEq)]
pub struct SignalDiff {
    /// Signal name (CSV column).
    pub signal: &'static str,
    /// Its tolerance.
    pub tolerance: f64,
    /// First control period k at which |Δ| > tolerance.
    pub first_step: usize,
    /// t of `first_step` \[s\].
    pub first_t: f64,
    /// Largest |run − golden| over the kept steps (∞ when one side is NaN).
    pub max_abs_diff: f64,
    /// t at which the largest difference occurs \[s\].
    pub max_at_t: f64,
}

/// The outcome of comparing a run with its golden file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GoldenDiff {
    /// Mismatches of shape (row count, step grid) that make a signal diff meaningless.
    pub structural: Vec<String>,
    /// The signals that moved, in [`SIGNALS`] order.
    pub signals: Vec<SignalDiff>,
}

impl GoldenDiff {
    /// True when the run matches the golden file within every tolerance.
    pub fn is_clean(&self) -> bool {
        self.structural.is_empty() && self.signals.is_empty()
    }
}

impl fmt::Display for GoldenDiff {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_clean() {
            return f.write_str("matches the golden trace");
        }
        for s in &self.structural {
            writeln!(f, "- {s}")?;
        }
        for d in &self.signals {
            writeln!(
                f,
                "- {} moved from step {} (t = {:.3} s): max |Δ| = {:.3e} at t = {:.3} s (tolerance {:e})",
                d.signal, d.first_step, d.first_t, d.max_abs_diff, d.max_at_t, d.tolerance
            )?;
        }
        Ok(())
    }
}

/// |a − b|, with two NaNs equal and one NaN infinitely far.
fn abs_diff(a: f64, b: f64) -> f64 {
    match (a.is_nan(), b.is_nan()) {
        (true, true) => 0.0,
        (false, false) => (a - b).abs(),
        _ => f64::INFINITY,
    }
}

/// Compares `run` against `golden` signal by signal (see [`SIGNALS`] for tolerances).
pub fn compare(run: &Golden, golden: &Golden) -> GoldenDiff {
    let mut diff = GoldenDiff::default();
    if run.steps != golden.steps {
        diff.structural.push(format!(
            "step grid differs: run has {} rows (last k = {:?}), golden has {} (last k = {:?})",
            run.steps.len(),
            run.steps.last(),
            golden.steps.len(),
            golden.steps.last()
        ));
        return diff;
    }
    for (j, sig) in SIGNALS.iter().enumerate() {
        let mut first = None;
        let (mut max, mut max_row) = (0.0f64, 0usize);
        for (row, (&a, &b)) in run.values[j].iter().zip(&golden.values[j]).enumerate() {
            let d = abs_diff(a, b);
            if d > sig.tolerance && first.is_none() {
                first = Some(row);
            }
            if d > max {
                (max, max_row) = (d, row);
            }
        }
        if let Some(row) = first {
            diff.signals.push(SignalDiff {
                signal: sig.name,
                tolerance: sig.tolerance,
                first_step: run.steps[row],
                first_t: run.t[row],
                max_abs_diff: max,
                max_at_t: run.t[max_row],
            });
        }
    }
    diff
}

/// The committed golden directory, `crates/sil/golden/`.
pub fn default_golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("golden")
}

/// Where the golden file of one preset and controller lives under `dir`.
pub fn golden_path(dir: &Path, preset: &str, controller: &str) -> PathBuf {
    dir.join(format!("{preset}-{controller}.csv"))
}

/// Reads a golden file.
pub fn read(path: &Path) -> Result<Golden, GoldenError> {
    match std::fs::read(path) {
        Ok(bytes) => Golden::from_csv(&bytes, path),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            Err(GoldenError::Missing(path.to_path_buf()))
        }
        Err(source) => Err(GoldenError::Read {
            path: path.to_path_buf(),
            source,
        }),
    }
}

/// Compares `trace` against the golden file at `path`.
pub fn check(path: &Path, trace: &Trace) -> Result<GoldenDiff, GoldenError> {
    Ok(compare(&Golden::from_trace(trace), &read(path)?))
}

/// Rewrites the golden file at `path` from `trace` (atomically).
pub fn bless(path: &Path, trace: &Trace) -> Result<(), GoldenError> {
    let bytes = Golden::from_trace(trace).to_csv_bytes()?;
    write_atomic(path, &bytes)?;
    Ok(())
}

#[cfg(test)]
mod tests;
