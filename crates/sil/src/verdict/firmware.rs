//! Firmware fault cases measured in the PIL on QEMU (`cargo xtask pil`): the UART flood
//! on each board and the watchdog on mps2-an386. `ndo-smc-pil-host flood|watchdog
//! --record FILE` writes one [`FaultRecord`] per check and board (format in
//! `docs/sil.md`, "Firmware faults"); the SIL reads every `*.json` of
//! `firmware.faults_dir` and shows one row per case in the report's Faults section.
//!
//! The rows are reported, not enforced: the PIL steps already fail `cargo xtask pil` on
//! their own, and the counts file of the cycle budget is treated the same way.

use crate::output::write_atomic;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The record format this harness writes and reads.
pub const FORMAT: u32 = 1;

/// One fault case of a firmware check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FaultCase {
    /// Stable name of the case (`junk_at_line_rate`, `hung_loop_resets`, …).
    pub name: String,
    /// What was injected, short.
    pub injected: String,
    /// What the firmware did, with the measured numbers.
    pub response: String,
    /// The pass criterion.
    pub criterion: String,
    /// Whether the criterion held.
    pub pass: bool,
}

/// One check on one board, as `pil-host … --record FILE` writes it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FaultRecord {
    /// Format version ([`FORMAT`]).
    pub format: u32,
    /// The command that wrote the file.
    pub command: String,
    /// The check (`flood`, `watchdog`).
    pub check: String,
    /// The emulated board (`mps2-an386`, `microbit`).
    pub board: String,
    /// The cases, in the check's order.
    pub cases: Vec<FaultCase>,
}

/// Why a record (or the folder) could not be read.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The file or folder could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// Not JSON at all.
    #[error("{}: not JSON: {message}", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// The parser's message (with line and column).
        message: String,
    },
    /// A field is missing or has the wrong type.
    #[error("{}: field `{field}`: {message}", path.display())]
    Field {
        /// The file.
        path: PathBuf,
        /// Path of the field, e.g. `cases[2].pass` (`.` for the top level).
        field: String,
        /// What is wrong.
        message: String,
    },
    /// A format this harness does not read.
    #[error("{}: field `format`: {format} (this harness reads format {FORMAT})", path.display())]
    Format {
        /// The file.
        path: PathBuf,
        /// The format found.
        format: u64,
    },
}

/// One file of the folder and what reading it gave.
pub type RecordFile = (PathBuf, Result<FaultRecord, RecordError>);

/// Writes `record` to `path` atomically (temporary file, then rename), creating the
/// folder.
pub fn write_record(path: &Path, record: &FaultRecord) -> Result<(), String> {
    let json = serde_json::to_string_pretty(record).map_err(|e| e.to_string())?;
    write_atomic(path, json.as_bytes()).map_err(|e| e.to_string())
}

/// Reads one record file.
pub fn read_record(path: &Path) -> Result<FaultRecord, RecordError> {
    let bytes = std::fs::read(path).map_err(|source| RecordError::Io {
        path: path.to_owned(),
        source,
    })?;
    let value: serde_json::Value =
        serde_json::from_slice(&bytes).map_err(|e| RecordError::Json {
            path: path.to_owned(),
            message: e.to_string(),
        })?;
    // The version first: another format may have other fields.
    match value.get("format").and_then(serde_json::Value::as_u64) {
        Some(f) if f == u64::from(FORMAT) => {}
        Some(format) => {
            return Err(RecordError::Format {
                path: path.to_owned(),
                format,
            });
        }
        None => {} // reported with its field below
    }
    serde_path_to_error::deserialize(value).map_err(|e| RecordError::Field {
        path: path.to_owned(),
        field: e.path().to_string(),
        message: e.inner().to_string(),
    })
}

/// Every `*.json` of `dir`, sorted by file name. A missing folder is an empty list
/// (nothing measured yet); a folder that exists but cannot be listed is an error.
pub fn read_dir(dir: &Path) -> Result<Vec<RecordFile>, RecordError> {
    let io = |source| RecordError::Io {
        path: dir.to_owned(),
        source,
    };
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(io(e)),
    };
    let mut paths = Vec::new();
    for entry in entries {
        let path = entry.map_err(io)?.path();
        if path.extension().is_some_and(|x| x == "json") && path.is_file() {
            paths.push(path);
        }
    }
    paths.sort();
    Ok(paths
        .into_iter()
        .map(|p| {
            let r = read_record(&p);
            (p, r)
        })
        .collect())
}

#[cfg(test)]
mod tests;
