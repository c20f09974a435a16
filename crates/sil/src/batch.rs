//! Batches split over many jobs: each job runs one shard (`--shard i/N`) of a batch of
//! independent items and writes a part file; the merge checks the parts make one whole
//! batch and writes what the whole run writes.
//!
//! One shard rule, one part-file format, one merge and one error for every kind of
//! batch: the robustness sweep (`crate::sweep`) and the evaluation (`crate::evaluate`)
//! are [`Job`]s, and the tuner scores its ensemble through the same [`Items`] sequence.
//!
//! - [`shard`]: [`Shard`], parsed from `i/N` (from 0), and which items it owns.
//! - [`fingerprint`]: SHA-256 over everything that determines the results.
//! - [`part`]: the part file (JSON): kind, format version, fingerprint, shard, total,
//!   header, items.
//! - [`merge`]: the checks and the merge (generic over header and item).
//! - [`error`]: [`BatchError`], what a batch job can fail with.
//! - [`job`]: the [`Items`] sequence run on the rayon pool, the [`Job`] trait, and
//!   [`run`] / [`merge_job`] for any job.

pub mod error;
pub mod fingerprint;
pub mod job;
pub mod merge;
pub mod part;
pub mod shard;
#[cfg(test)]
pub(crate) mod testing;

pub use error::BatchError;
pub use fingerprint::{Fingerprint, FingerprintBuilder};
pub use job::{Items, Job, Written, merge as merge_job, part_file_name, run, scored};
pub use merge::{MergeError, Merged, merge, merge_files};
pub use part::{FORMAT_VERSION, Item, Part, PartError, read_kind, read_part, write_part};
pub use shard::{Shard, ShardError};
