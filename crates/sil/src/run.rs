//! The harness run: scenario → plan → closed-loop runs → verdicts → every output file.
//! [`job`] sequences the steps; this module holds what the run returns and how it fails.

mod job;
pub mod merge;
mod new;
mod phases;
mod tools;

pub use job::run;
pub use new::write_starter;
pub use phases::Phases;
pub use tools::{excite, identify};

use crate::cli::Cli;
use crate::output::OutputError;
use crate::plan::Plan;
use crate::report::{Report, ReportError};
use crate::scenario::{Scenario, ScenarioError};
use crate::sim::closed_loop::LoopError;
use crate::verdict::criteria;
use crate::verdict::error::VerdictError;
use crate::verdict::golden::GoldenError;
use crate::verdict::known::validate_known_deviations;
use crate::verdict::soak::SoakReport;

/// Any failure of a harness run.
#[derive(Debug, thiserror::Error)]
pub enum SilError {
    /// The scenario (or the selection from the command line) is invalid.
    #[error("scenario: {0}")]
    Scenario(#[from] ScenarioError),
    /// A closed-loop run could not start.
    #[error(transparent)]
    Loop(#[from] LoopError),
    /// `--bless` was asked for a scenario other than the reference one.
    #[error(
        "--bless rewrites the committed golden traces of the reference scenario; \
         it cannot be used with --scenario"
    )]
    BlessUserScenario,
    /// `new` would overwrite a file.
    #[error("{} exists (--force overwrites it)", .0.display())]
    Exists(std::path::PathBuf),
    /// An option of `new` is refused (the robot or path it would write).
    #[error("{option}: {message}")]
    NewOption {
        /// The option, e.g. `--mass`.
        option: String,
        /// What is wrong.
        message: String,
    },
    /// A verdict could not be reached.
    #[error(transparent)]
    Verdict(#[from] VerdictError),
    /// Reading, comparing or blessing a golden trace failed.
    #[error(transparent)]
    Golden(#[from] GoldenError),
    /// An output file could not be written or formatted.
    #[error(transparent)]
    Report(#[from] ReportError),
    /// Writing an output file failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Formatting a JSON file failed.
    #[error("json: {0}")]
    Json(#[from] serde_json::Error),
}

/// What a harness run found: the report, and every finding `--check` fails on.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The report (also written as report.md / metrics.json / findings.json).
    pub report: Report,
    /// One line per unexpected finding (an unlisted failure, or a listed known deviation
    /// that now holds); empty when everything is as the scenario expects.
    pub failures: Vec<String>,
    /// The soak, when it ran.
    pub soak: Option<SoakReport>,
    /// Wall time of each phase, the output files included.
    pub phases: Phases,
}

/// The scenario of `cli` (its file, or the reference one) as a plan for the presets and
/// controllers it selects: every range, every controller builder and every known
/// deviation checked before anything runs.
///
/// # Errors
/// The first rejected field, named by its path (and file and line).
pub fn prepare(cli: &Cli) -> Result<Plan, SilError> {
    let scenario = match &cli.selected.scenario {
        Some(file) => Scenario::from_file(file)?,
        None => Scenario::reference()?,
    };
    if cli.bless && cli.selected.scenario.is_some() {
        return Err(SilError::BlessUserScenario);
    }
    validate_known_deviations(&scenario)?;
    criteria::validate(&scenario)?;
    Ok(Plan::new(
        &scenario,
        &cli.selected.presets,
        &cli.selected.controllers,
    )?)
}
