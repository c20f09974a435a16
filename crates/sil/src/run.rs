//! The harness run: scenario → closed-loop runs → checks and studies → every output file.

use crate::claims::{self, Claim};
use crate::cli::Cli;
use crate::closed_loop::LoopError;
use crate::controller::Controller;
use crate::golden::GoldenError;
use crate::metrics::{Metrics, MetricsConfig, MetricsError};
use crate::output::{OutputError, write_atomic};
use crate::plots::{self, Figure, PlotError, RegionMap};
use crate::progress;
use crate::report::{self, PresetReport, Report};
use crate::scenario::{OutputsSection, ScenarioError};
use crate::trace::Trace;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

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
    /// A trace could not be formatted as CSV.
    #[error("trace {path}: {source}")]
    TraceCsv {
        /// Target file.
        path: PathBuf,
        /// Cause.
        #[source]
        source: csv::Error,
    },
    /// Writing an output file failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Drawing a figure failed.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// Reading, comparing or blessing a golden trace failed.
    #[error(transparent)]
    Golden(#[from] GoldenError),
    /// Formatting metrics.json failed.
    #[error("metrics.json: {0}")]
    Json(#[from] serde_json::Error),
}

/// The traces of every controller run on one robot preset.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PresetRun {
    /// Preset name; also the sub-directory of its outputs.
    pub preset: String,
    /// One trace per controller.
    pub traces: BTreeMap<Controller, Trace>,
}

/// What a harness run found: the report, and every claim or check that failed.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The report (also written as report.md / metrics.json).
    pub report: Report,
    /// One line per failed claim, agreement check, enforced fault case or soak check;
    /// empty when all hold.
    pub failures: Vec<String>,
    /// The soak, when it ran.
    pub soak: Option<crate::soak::SoakReport>,
}

/// Runs the harness for parsed arguments: everything `cargo xtask sil` does.
pub fn run(cli: &Cli) -> Result<Outcome, SilError> {
    crate::job::run(cli)
}

/// Writes, under `out`: `<preset>/<controller>.csv` traces, `<preset>/fig*.svg`
/// figures, `metrics.json` and `report.md`; returns the report for the headline table.
///
/// `sections` supplies the agreement/studies/budget parts that the closed loop computes.
pub fn write_outputs(
    out: &Path,
    runs: &[PresetRun],
    map: &dyn RegionMap,
    cfg: &MetricsConfig,
    outputs: &OutputsSection,
    sections: Report,
) -> Result<Report, SilError> {
    let steps: usize = runs.iter().map(|r| r.traces.len() + 1).sum();
    let bar = progress::bar(steps as u64, "outputs");
    let mut report = Report {
        presets: Vec::new(),
        ..sections
    };
    for run in runs {
        let dir = out.join(&run.preset);
        let mut metrics = BTreeMap::new();
        for (&controller, trace) in &run.traces {
            let m = Metrics::compute(trace, cfg).map_err(|source| SilError::Metrics {
                preset: run.preset.clone(),
                controller,
                source,
            })?;
            metrics.insert(controller, m);
            if outputs.traces {
                let path = dir.join(format!("{controller}.csv"));
                let bytes = trace.to_csv_bytes().map_err(|source| SilError::TraceCsv {
                    path: path.clone(),
                    source,
                })?;
                write_atomic(&path, &bytes)?;
            }
            bar.inc(1);
        }
        let traces: Vec<(Controller, &Trace)> = run.traces.iter().map(|(c, t)| (*c, t)).collect();
        let files = if outputs.figures {
            plots::plot_all(&dir, &traces, map)?
        } else {
            Vec::new()
        };
        bar.inc(1);
        let figures = Figure::ALL
            .iter()
            .filter(|f| files.iter().any(|p| p.ends_with(f.file_name())))
            .map(|f| {
                (
                    f.caption().to_string(),
                    Path::new(&run.preset).join(f.file_name()),
                )
            })
            .collect();
        let claims: Vec<Claim> = claims::evaluate(&metrics);
        report.presets.push(PresetReport {
            preset: run.preset.clone(),
            metrics,
            claims,
            figures,
        });
    }
    write_atomic(
        &out.join("metrics.json"),
        report::metrics_json(&report)?.as_bytes(),
    )?;
    write_atomic(
        &out.join("report.md"),
        report::render_markdown(&report).as_bytes(),
    )?;
    bar.finish_and_clear();
    Ok(report)
}

#[cfg(test)]
mod tests;
