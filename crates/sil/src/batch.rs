//! Batches split over many jobs: each job runs one shard (`--shard i/N`) of a batch of
//! independent items and writes a part file; [`merge`] checks the parts make one whole
//! batch and gives back every item's result in index order.
//!
//! Generic over the item's result (anything serde can write and read back) and over a
//! header (what the batch's outputs need besides the items). Nothing here knows what an
//! item is: the robustness sweep (`crate::sweep`) is one user.
//!
//! - [`shard`]: [`Shard`], parsed from `i/N` (from 0), and which items it owns.
//! - [`fingerprint`]: SHA-256 over everything that determines the results.
//! - [`part`]: the part file (JSON): kind, format version, fingerprint, shard, total,
//!   header, items.
//! - [`merge`]: the checks and the merge.

pub mod fingerprint;
pub mod merge;
pub mod part;
pub mod shard;

pub use fingerprint::{Fingerprint, FingerprintBuilder};
pub use merge::{MergeError, Merged, merge, merge_files};
pub use part::{FORMAT_VERSION, Item, Part, PartError, read_kind, read_part, write_part};
pub use shard::{Shard, ShardError};
