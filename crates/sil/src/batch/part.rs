//! The partial-result file one shard writes: JSON, self-describing, checked on read.
//!
//! ```json
//! { "kind": "…", "format_version": 1, "fingerprint": "<sha-256 hex>",
//!   "shard": { "index": 0, "count": 4 }, "total": 100000,
//!   "header": { … }, "items": [ { "index": 0, "result": { … } }, … ] }
//! ```
//!
//! `header` is what the batch's outputs need besides the items (the same in every part);
//! `result` is one item's full result. Numbers are written so that reading them back
//! gives every bit (serde_json's `float_roundtrip`); a value JSON cannot hold (NaN, ±∞)
//! is refused when the part is written, not discovered at the merge.

use super::fingerprint::Fingerprint;
use super::shard::Shard;
use crate::output::{OutputError, write_atomic};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The part-file format this build writes and reads.
pub const FORMAT_VERSION: u32 = 1;

/// One item's result and its index in the whole batch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Item<T> {
    /// Index in 0…total−1; decides the item's inputs, whichever shard runs it.
    pub index: usize,
    /// The item's full result.
    pub result: T,
}

/// A shard's partial result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Part<H, T> {
    /// What batch this is a part of (e.g. `ndo-smc-sil sweep part`).
    pub kind: String,
    /// [`FORMAT_VERSION`] of the writer.
    pub format_version: u32,
    /// Everything that determines the results; parts merge only when these are equal.
    pub fingerprint: Fingerprint,
    /// Which shard wrote it.
    pub shard: Shard,
    /// Items in the whole batch.
    pub total: usize,
    /// What the outputs need besides the items.
    pub header: H,
    /// This shard's items, in index order.
    pub items: Vec<Item<T>>,
}

impl<H, T> Part<H, T> {
    /// The part of `shard` of a `total`-item batch of `kind`: `results` are its items'
    /// results in index order, one per index of [`Shard::items`].
    ///
    /// # Errors
    /// [`PartError::Count`] when `results` has another length than the shard's range.
    pub fn new(
        kind: &str,
        fingerprint: Fingerprint,
        shard: Shard,
        total: usize,
        header: H,
        results: Vec<T>,
    ) -> Result<Self, PartError> {
        let range = shard.items(total);
        if results.len() != range.len() {
            return Err(PartError::Count {
                shard,
                expected: range.len(),
                found: results.len(),
            });
        }
        Ok(Self {
            kind: kind.to_string(),
            format_version: FORMAT_VERSION,
            fingerprint,
            shard,
            total,
            header,
            items: range
                .zip(results)
                .map(|(index, result)| Item { index, result })
                .collect(),
        })
    }
}

/// Just the fields that say whether the rest can be read.
#[derive(Deserialize)]
struct Envelope {
    kind: String,
    format_version: u32,
}

/// A part file that cannot be written or read.
#[derive(Debug, thiserror::Error)]
pub enum PartError {
    /// The file cannot be read.
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        /// The part file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not JSON of the part format.
    #[error("{}: not a part file: {source}", path.display())]
    Parse {
        /// The part file.
        path: PathBuf,
        /// Where and why parsing stopped.
        #[source]
        source: serde_json::Error,
    },
    /// A part of another kind of batch.
    #[error("{}: a part of `{found}`, expected `{expected}`", path.display())]
    Kind {
        /// The part file.
        path: PathBuf,
        /// Its `kind`.
        found: String,
        /// The kind asked for.
        expected: String,
    },
    /// Written in a format version this build does not read.
    #[error(
        "{}: format_version {found}, this build reads version {supported} only \
         (write the parts and merge them with the same build)",
        path.display()
    )]
    Version {
        /// The part file.
        path: PathBuf,
        /// Its `format_version`.
        found: u32,
        /// [`FORMAT_VERSION`].
        supported: u32,
    },
    /// An item whose result JSON cannot hold bit for bit (NaN or ±∞).
    #[error(
        "{}: item {index} does not survive JSON bit for bit (a NaN or infinite number?): {reason}",
        path.display()
    )]
    NotRepresentable {
        /// The part file being written.
        path: PathBuf,
        /// The item's index.
        index: usize,
        /// What went wrong on reading it back.
        reason: String,
    },
    /// A shard's results that do not match its items.
    #[error("shard {shard} owns {expected} items but {found} results were given")]
    Count {
        /// The shard.
        shard: Shard,
        /// Items of its range.
        expected: usize,
        /// Results given.
        found: usize,
    },
    /// Formatting the JSON failed.
    #[error("{}: {source}", path.display())]
    Format {
        /// The part file being written.
        path: PathBuf,
        /// The serializer's error.
        #[source]
        source: serde_json::Error,
    },
    /// Writing failed.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// Text that parses back to the value `text` was made from, bit for bit: serializing
/// the parsed value gives the same text again (serde_json writes each f64 as its unique
/// shortest round-trip form, so equal text means equal bits).
fn round_trips<T: Serialize + DeserializeOwned>(text: &str) -> Result<(), String> {
    let back: T = serde_json::from_str(text).map_err(|e| e.to_string())?;
    let again = serde_json::to_string(&back).map_err(|e| e.to_string())?;
    if again == text {
        Ok(())
    } else {
        Err(format!("wrote {text}, read back {again}"))
    }
}

/// Writes `part` to `path` (atomically), after checking that every item reads back bit
/// for bit.
///
/// # Errors
/// [`PartError::NotRepresentable`] naming the first such item, or a failed write.
pub fn write_part<H, T>(path: &Path, part: &Part<H, T>) -> Result<(), PartError>
where
    H: Serialize,
    T: Serialize + DeserializeOwned,
{
    let format = |source| PartError::Format {
        path: path.to_path_buf(),
        source,
    };
    for item in &part.items {
        let text = serde_json::to_string(&item.result).map_err(format)?;
        round_trips::<T>(&text).map_err(|reason| PartError::NotRepresentable {
            path: path.to_path_buf(),
            index: item.index,
            reason,
        })?;
    }
    // Compact: parts are for the merge to read (a pretty file is about twice the size).
    let mut text = serde_json::to_string(part).map_err(format)?;
    text.push('\n');
    write_atomic(path, text.as_bytes())?;
    Ok(())
}

/// The `kind` of the part file at `path` (only the envelope is read), so that a caller
/// can tell which batch's reader to hand it to.
///
/// # Errors
/// The file cannot be read, or has no string `kind` and number `format_version`.
pub fn read_kind(path: &Path) -> Result<String, PartError> {
    let text = std::fs::read_to_string(path).map_err(|source| PartError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let envelope: Envelope = serde_json::from_str(&text).map_err(|source| PartError::Parse {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(envelope.kind)
}

/// Reads the part at `path`, which must be of `kind` and [`FORMAT_VERSION`].
///
/// # Errors
/// The file cannot be read or parsed, or is of another kind or version.
pub fn read_part<H, T>(path: &Path, kind: &str) -> Result<Part<H, T>, PartError>
where
    H: DeserializeOwned,
    T: DeserializeOwned,
{
    let text = std::fs::read_to_string(path).map_err(|source| PartError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let parse = |source| PartError::Parse {
        path: path.to_path_buf(),
        source,
    };
    let envelope: Envelope = serde_json::from_str(&text).map_err(parse)?;
    if envelope.kind != kind {
        return Err(PartError::Kind {
            path: path.to_path_buf(),
            found: envelope.kind,
            expected: kind.to_string(),
        });
    }
    if envelope.format_version != FORMAT_VERSION {
        return Err(PartError::Version {
            path: path.to_path_buf(),
            found: envelope.format_version,
            supported: FORMAT_VERSION,
        });
    }
    serde_json::from_str(&text).map_err(parse)
}
