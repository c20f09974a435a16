//! `ndo-smc-sil merge`: part files handed to the batch job they belong to (a sweep or an
//! evaluation), told apart by their `kind`, and merged by the one batch merge.

use crate::batch::{self, BatchError, Job, PartError};
use crate::evaluate::{self, Prepared};
use crate::sweep::{self, SweepJob};
use std::path::{Path, PathBuf};

/// What the merge wrote, by the kind of batch.
#[derive(Debug, Clone, PartialEq)]
pub enum MergedBatch {
    /// A robustness sweep's `sweep.json` and `sweep.md`.
    Sweep(sweep::Written),
    /// An evaluation's `evaluation.json` and `evaluation.md`.
    Evaluation(evaluate::Written),
}

/// Why the parts could not be merged.
#[derive(Debug, thiserror::Error)]
pub enum MergeCommandError {
    /// No part was given.
    #[error("no part files given")]
    NoParts,
    /// A part file cannot be read.
    #[error(transparent)]
    Part(#[from] PartError),
    /// Parts of two kinds of batch.
    #[error(
        "{} is a part of `{first_kind}` but {} is a part of `{second_kind}`: merge the parts of one batch at a time",
        first_file.display(), second_file.display()
    )]
    MixedKinds {
        /// The first part.
        first_file: PathBuf,
        /// Its kind.
        first_kind: String,
        /// A part of another kind.
        second_file: PathBuf,
        /// Its kind.
        second_kind: String,
    },
    /// A part of a kind this build does not merge.
    #[error(
        "{}: a part of `{kind}`, not of `{}` or `{}`",
        file.display(), SweepJob::PART_KIND, Prepared::PART_KIND
    )]
    UnknownKind {
        /// The part.
        file: PathBuf,
        /// Its kind.
        kind: String,
    },
    /// The parts do not merge.
    #[error(transparent)]
    Batch(#[from] BatchError),
}

/// Merges `parts` (all of one kind, any order) with their batch's merge into `out`.
///
/// # Errors
/// No parts, an unreadable part, parts of two kinds or of an unknown kind, or what the
/// batch's own merge finds.
pub fn merge(parts: &[PathBuf], out: &Path) -> Result<MergedBatch, MergeCommandError> {
    let mut kinds = parts.iter().map(|p| Ok((p, batch::read_kind(p)?)));
    let (first_file, first_kind) = kinds.next().ok_or(MergeCommandError::NoParts)??;
    for k in kinds {
        let (file, kind) = k.map_err(MergeCommandError::Part)?;
        if kind != first_kind {
            return Err(MergeCommandError::MixedKinds {
                first_file: first_file.clone(),
                first_kind,
                second_file: file.clone(),
                second_kind: kind,
            });
        }
    }
    match first_kind.as_str() {
        SweepJob::PART_KIND => Ok(MergedBatch::Sweep(batch::merge_job::<SweepJob>(
            parts, out,
        )?)),
        Prepared::PART_KIND => Ok(MergedBatch::Evaluation(batch::merge_job::<Prepared>(
            parts, out,
        )?)),
        _ => Err(MergeCommandError::UnknownKind {
            file: first_file.clone(),
            kind: first_kind,
        }),
    }
}
