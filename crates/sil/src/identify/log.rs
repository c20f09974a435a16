//! The log to identify from: time, applied wheel torques and measured wheel speeds.
//!
//! Read from a CSV with the SIL trace's column names (`t_s`, `tau_r_nm`, `tau_l_nm`,
//! `w_r_rad_s`, `w_l_rad_s`), which the board's telemetry log (`ndo-smc-ctl log`) shares;
//! other columns are ignored. Wheel-indexed values are `[right, left]`.

use crate::sim::trace::Trace;
use std::path::{Path, PathBuf};

/// The columns `identify` reads, in the order of [`LogColumn`].
pub const LOG_COLUMNS: [&str; 5] = ["t_s", "tau_r_nm", "tau_l_nm", "w_r_rad_s", "w_l_rad_s"];

/// Why a log cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// The file could not be opened or read.
    #[error("{file}: {source}")]
    Io {
        /// The log file.
        file: PathBuf,
        /// The reader's error.
        source: csv::Error,
    },
    /// A column `identify` needs is not in the header.
    #[error("{file}: missing column `{column}` (needs {})", LOG_COLUMNS.join(", "))]
    MissingColumn {
        /// The log file.
        file: PathBuf,
        /// The column's name.
        column: &'static str,
    },
    /// A value is not a finite number.
    #[error("{file}: line {line}, column `{column}`: not a finite number: {text:?}")]
    NotFinite {
        /// The log file.
        file: PathBuf,
        /// 1-based line number (the header is line 1).
        line: u64,
        /// The column's name.
        column: &'static str,
        /// The text found.
        text: String,
    },
    /// Time does not increase from one row to the next.
    #[error(
        "{file}: line {line}, column `t_s`: {t} s does not increase (previous row: {previous} s)"
    )]
    TimeNotIncreasing {
        /// The log file.
        file: PathBuf,
        /// 1-based line number.
        line: u64,
        /// The row's time \[s\].
        t: f64,
        /// The previous row's time \[s\].
        previous: f64,
    },
    /// Too few rows to fit the model.
    #[error("{file}: {rows} rows; identification needs at least {needed}")]
    TooShort {
        /// The log file.
        file: PathBuf,
        /// Rows read.
        rows: usize,
        /// Rows needed.
        needed: usize,
    },
}

/// Fewest rows a log must have.
pub const MIN_ROWS: usize = 100;

/// A log as columns, one row per sample.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Log {
    /// Sample time \[s\], strictly increasing.
    pub t: Vec<f64>,
    /// Applied wheel torque held from this sample to the next \[N m\], `[R, L]`.
    pub torque: Vec<[f64; 2]>,
    /// Measured wheel speed \[rad/s\], `[R, L]`.
    pub w: Vec<[f64; 2]>,
}

impl Log {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether the log has no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The log of a SIL run: its time, applied torques and measured speeds.
    pub fn from_trace(trace: &Trace) -> Self {
        Self {
            t: trace.t.clone(),
            torque: trace.torque.clone(),
            w: trace.w.clone(),
        }
    }

    /// Reads a CSV log from `file`.
    ///
    /// # Errors
    /// [`LogError`], naming the file, and the column and line where it applies.
    pub fn read(file: &Path) -> Result<Self, LogError> {
        let io = |source| LogError::Io {
            file: file.to_path_buf(),
            source,
        };
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_path(file)
            .map_err(io)?;
        let header = reader.headers().map_err(io)?.clone();
        let mut index = [0usize; 5];
        for (slot, &column) in index.iter_mut().zip(&LOG_COLUMNS) {
            *slot =
                header
                    .iter()
                    .position(|h| h == column)
                    .ok_or_else(|| LogError::MissingColumn {
                        file: file.to_path_buf(),
                        column,
                    })?;
        }
        let mut log = Self::default();
        let mut record = csv::StringRecord::new();
        let mut line = 1u64;
        while reader.read_record(&mut record).map_err(io)? {
            line = record.position().map_or(line + 1, csv::Position::line);
            let mut v = [0.0; 5];
            for ((x, &i), &column) in v.iter_mut().zip(&index).zip(&LOG_COLUMNS) {
                let text = record.get(i).unwrap_or("");
                *x = text
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| LogError::NotFinite {
                        file: file.to_path_buf(),
                        line,
                        column,
                        text: text.to_string(),
                    })?;
            }
            if let Some(&previous) = log.t.last()
                && v[0] <= previous
            {
                return Err(LogError::TimeNotIncreasing {
                    file: file.to_path_buf(),
                    line,
                    t: v[0],
                    previous,
                });
            }
            log.t.push(v[0]);
            log.torque.push([v[1], v[2]]);
            log.w.push([v[3], v[4]]);
        }
        if log.len() < MIN_ROWS {
            return Err(LogError::TooShort {
                file: file.to_path_buf(),
                rows: log.len(),
                needed: MIN_ROWS,
            });
        }
        Ok(log)
    }
}

#[cfg(test)]
mod tests;
