//! Why a verdict could not be reached (the judged runs themselves never fail).

use crate::controller::Controller;
use crate::scenario::ScenarioError;
use crate::sim::closed_loop::LoopError;
use crate::verdict::metrics::MetricsError;

/// A run a verdict needs could not be made or scored.
#[derive(Debug, thiserror::Error)]
pub enum VerdictError {
    /// A changed configuration (a study's gain) was rejected.
    #[error("scenario: {0}")]
    Scenario(#[from] ScenarioError),
    /// A closed-loop run could not start.
    #[error(transparent)]
    Loop(#[from] LoopError),
    /// Metrics of one run could not be computed.
    #[error("metrics of {preset}/{controller}: {source}")]
    Metrics {
        /// Preset name.
        preset: String,
        /// Controller.
        controller: Controller,
        /// Cause.
        #[source]
        source: MetricsError,
    },
}
