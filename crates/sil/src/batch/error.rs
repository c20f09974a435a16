//! The one error of a batch job (a sweep, an evaluation): it cannot be prepared, run,
//! written or merged.

use super::merge::MergeError;
use super::part::PartError;
use crate::output::OutputError;
use crate::scenario::ScenarioError;
use crate::verdict::error::VerdictError;

/// A batch job that cannot be prepared, run, written or merged.
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    /// The scenario, the selection or a gains file is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A run could not be made or scored.
    #[error(transparent)]
    Verdict(#[from] VerdictError),
    /// A part file cannot be written or read.
    #[error(transparent)]
    Part(#[from] PartError),
    /// The parts do not make one whole batch.
    #[error(transparent)]
    Merge(#[from] MergeError),
    /// An output file cannot be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Formatting the whole run's JSON file failed.
    #[error("{file}: {source}")]
    Json {
        /// The file being formatted (e.g. `sweep.json`).
        file: &'static str,
        /// The serializer's error.
        #[source]
        source: serde_json::Error,
    },
}
