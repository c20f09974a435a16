//! The harness run: scenario → plan → closed-loop runs → verdicts → every output file.
//! [`job`] sequences the steps; this module holds what the run returns and how it fails.

mod job;
pub mod merge;
mod phases;
mod tools;

pub use job::run;
pub use phases::Phases;
pub use tools::{excite, identify};

use crate::cli::{Cli, NewArgs};
use crate::output::OutputError;
use crate::plan::Plan;
use crate::report::{Report, ReportError};
use crate::scenario::starter::Starter;
use crate::scenario::{PathKind, Scenario, ScenarioError};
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

/// `ndo-smc-sil new`: writes a starter scenario for the robot and path of `args`, after
/// checking that it parses and that every selected controller accepts the robot.
///
/// # Errors
/// A robot field the plant or a controller rejects (named `robots.NAME.field`), a file
/// that exists (without `--force`), or one that cannot be written.
pub fn write_starter(args: &NewArgs) -> Result<(), SilError> {
    let starter = Starter {
        name: args.name.clone(),
        mass: args.mass,
        yaw_inertia: args.yaw_inertia,
        wheel_radius: args.wheel_radius,
        track_width: args.track_width,
        torque_limit: args.torque_limit,
        path: args.path,
    };
    let text = starter.toml();
    let scenario = Scenario::from_toml_str(&text)?;
    if args.path != PathKind::Csv {
        Plan::new(&scenario, &[], &[])?;
    }
    if args.out.exists() && !args.force {
        return Err(SilError::Exists(args.out.clone()));
    }
    crate::output::write_atomic(&args.out, text.as_bytes())?;
    Ok(())
}

/// The scenario of `cli` (its file, or the reference one) as a plan for the presets and
/// controllers it selects: every range, every controller builder and every known
/// deviation checked before anything runs.
///
/// # Errors
/// The first rejected field, named by its path (and file and line).
pub fn prepare(cli: &Cli) -> Result<Plan, SilError> {
    let scenario = match &cli.scenario {
        Some(file) => Scenario::from_file(file)?,
        None => Scenario::reference()?,
    };
    if cli.bless && cli.scenario.is_some() {
        return Err(SilError::BlessUserScenario);
    }
    validate_known_deviations(&scenario)?;
    criteria::validate(&scenario)?;
    Ok(Plan::new(&scenario, &cli.presets, &cli.controllers)?)
}
