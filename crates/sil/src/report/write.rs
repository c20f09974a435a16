//! Every output file of a run, written atomically under the output folder.

use super::markdown::{Report, findings_json, metrics_json, render_markdown};
use super::plots::{self, Figure, PlotError, RegionMap};
use super::replay;
use crate::controller::Controller;
use crate::output::{OutputError, write_atomic};
use crate::plan::{Plan, PresetRun};
use crate::progress;
use crate::scenario::OutputsSection;
use crate::sim::closed_loop::LoopError;
use crate::sim::trace::Trace;
use std::path::{Path, PathBuf};

/// Why an output could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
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
    /// A replay run could not start.
    #[error(transparent)]
    Loop(#[from] LoopError),
    /// Formatting a JSON file failed.
    #[error("json: {0}")]
    Json(#[from] serde_json::Error),
}

/// Writes, under `out`: `<preset>/<controller>.csv` traces and `<preset>/fig*.svg`
/// figures (as `outputs` asks), `metrics.json`, `findings.json` and `report.md`; returns
/// `report` with its figures filled in. `report` already holds each preset's metrics and
/// claims (computed once per trace by the caller).
pub fn write_outputs(
    out: &Path,
    runs: &[PresetRun],
    map: &dyn RegionMap,
    outputs: &OutputsSection,
    mut report: Report,
) -> Result<Report, ReportError> {
    let steps: usize = runs.iter().map(|r| r.traces.len() + 1).sum();
    let bar = progress::bar(steps as u64, "outputs");
    for run in runs {
        let dir = out.join(&run.preset);
        for (&controller, trace) in &run.traces {
            if outputs.traces {
                let path = dir.join(format!("{controller}.csv"));
                let bytes = trace
                    .to_csv_bytes()
                    .map_err(|source| ReportError::TraceCsv {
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
        if let Some(p) = report.presets.iter_mut().find(|p| p.preset == run.preset) {
            p.figures = Figure::ALL
                .iter()
                .filter(|f| files.iter().any(|p| p.ends_with(f.file_name())))
                .map(|f| {
                    (
                        f.caption().to_string(),
                        Path::new(&run.preset).join(f.file_name()),
                    )
                })
                .collect();
        }
    }
    write_atomic(&out.join("metrics.json"), metrics_json(&report)?.as_bytes())?;
    write_atomic(
        &out.join("findings.json"),
        findings_json(&report)?.as_bytes(),
    )?;
    write_atomic(&out.join("report.md"), render_markdown(&report).as_bytes())?;
    bar.finish_and_clear();
    Ok(report)
}

/// `<out>/replay/<preset>-<controller>.bin` for every run of `plan`, plus `index.json`
/// (the runs are made again, recording every controller input and output).
pub fn write_replay(out: &Path, plan: &Plan) -> Result<(), ReportError> {
    let dir = out.join("replay");
    let mut index = serde_json::Map::new();
    for p in &plan.presets {
        for (c, f) in &p.laws {
            let (_, records) = replay::record_controller_inputs(
                &p.setup,
                f.instantiate().as_mut(),
                c.has_observer(),
            )?;
            let file = format!("{}-{c}.bin", p.name);
            write_atomic(&dir.join(&file), &replay::encode(&records))?;
            index.insert(
                file,
                serde_json::json!({
                    "preset": p.name,
                    "controller": c.name(),
                    "records": records.len(),
                    "record_bytes": replay::RECORD_BYTES,
                    "period_s": p.setup.period_s,
                }),
            );
        }
    }
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "format": "ndo-smc-sil replay v1: headerless little-endian f32 records, fields as in docs/sil.md",
        "fields": replay::INPUT_FIELDS
            .iter()
            .chain(replay::OUTPUT_FIELDS.iter())
            .chain(["sat_r", "sat_l"].iter())
            .collect::<Vec<_>>(),
        "files": index,
    }))?;
    write_atomic(&dir.join("index.json"), json.as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests;
