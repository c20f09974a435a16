//! `ndo-smc-sil sweep` and `ndo-smc-sil merge`: the robustness sweep (study 3) on its
//! own, whole or as one shard of a batch (`crate::batch`), and the merge of the shards.
//!
//! The whole sweep and the merged shards write the same files, byte for byte:
//! `sweep.json` (every draw with every controller's metrics, and the summary per
//! controller) and `sweep.md` (the study-3 section of report.md, as it is there). A shard writes
//! `sweep-part-I-of-N.json`. The draws and their scores come from
//! [`studies::sweep_runs`] and the summary from [`studies::sweep_summaries`], the code
//! the full run uses; draw k is the same whichever shard runs it.

use crate::batch::{
    self, Fingerprint, FingerprintBuilder, Item, MergeError, Part, PartError, Shard,
};
use crate::controller::Controller;
use crate::output::{OutputError, write_atomic};
use crate::plan::{Plan, PresetPlan};
use crate::report::studies as studies_md;
use crate::scenario::{Scenario, ScenarioError, SweepSection};
use crate::verdict::criteria;
use crate::verdict::error::VerdictError;
use crate::verdict::known::validate_known_deviations;
use crate::verdict::metrics::MetricsConfig;
use crate::verdict::studies::{self, SweepRun, SweepSummary};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// `kind` of a sweep's part files.
pub const PART_KIND: &str = "ndo-smc-sil sweep part";

/// `kind` of `sweep.json`.
pub const SWEEP_KIND: &str = "ndo-smc-sil sweep";

/// What the sweep's outputs need besides the draws: the same in every part.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepHeader {
    /// The preset the sweep runs on (the scenario's first selected one).
    pub preset: String,
    /// The controllers run on every draw, in report order.
    pub controllers: Vec<Controller>,
    /// `[studies.sweep]`: the draws' ranges and seed, and the dev_max limit.
    pub sweep: SweepSection,
}

/// A sweep that cannot run, be written or be merged.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The scenario (or the selection) is invalid.
    #[error("scenario: {0}")]
    Scenario(#[from] ScenarioError),
    /// A run or its metrics failed.
    #[error(transparent)]
    Verdict(#[from] VerdictError),
    /// A part file cannot be written or read.
    #[error(transparent)]
    Part(#[from] PartError),
    /// The parts do not make one whole sweep.
    #[error(transparent)]
    Merge(#[from] MergeError),
    /// An output file cannot be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Formatting sweep.json failed.
    #[error("sweep.json: {0}")]
    Json(#[from] serde_json::Error),
}

/// What a sweep command wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct Written {
    /// The files, in the order written.
    pub files: Vec<PathBuf>,
    /// The draws this command ran or merged.
    pub draws: std::ops::Range<usize>,
    /// Draws in the whole sweep.
    pub total: usize,
    /// The per-controller summary (empty for a shard).
    pub summaries: Vec<SweepSummary>,
}

/// The scenario at `file` (or the reference one) as a plan for the presets and
/// controllers selected, checked as for a full run.
///
/// # Errors
/// The first rejected field, or a scenario without `[studies]` or without a preset.
pub fn prepare(
    file: Option<&Path>,
    presets: &[String],
    controllers: &[Controller],
) -> Result<Plan, SweepError> {
    let scenario = match file {
        Some(f) => Scenario::from_file(f)?,
        None => Scenario::reference()?,
    };
    validate_known_deviations(&scenario)?;
    criteria::validate(&scenario)?;
    if scenario.studies.is_none() {
        let e = ScenarioError::new("studies", "the sweep needs a [studies] section");
        return Err(scenario.locate(e).into());
    }
    Ok(Plan::new(&scenario, presets, controllers)?)
}

/// The first preset and the sweep section of `plan`, which [`prepare`] made sure exist.
fn parts_of(plan: &Plan) -> Result<(&PresetPlan, SweepSection), SweepError> {
    let missing = |path: &str, what: &str| {
        SweepError::Scenario(ScenarioError::new(path, format!("the sweep needs {what}")))
    };
    let p = plan
        .presets
        .first()
        .ok_or_else(|| missing("presets", "a preset"))?;
    let s = plan
        .scenario
        .studies
        .as_ref()
        .ok_or_else(|| missing("studies", "a [studies] section"))?;
    Ok((p, s.sweep))
}

/// The fingerprint of `runs` draws of the sweep of `plan`: the harness version, the
/// whole scenario as parsed (every value, not its file's comments or name), the
/// reference path as built (a csv table's rows too), the preset and controllers
/// selected, the run count and the seed.
pub fn fingerprint(plan: &Plan, runs: usize) -> Result<Fingerprint, SweepError> {
    let (p, s) = parts_of(plan)?;
    let scenario = Scenario {
        origin: Default::default(),
        ..plan.scenario.clone()
    };
    let controllers: Vec<String> = p.laws.iter().map(|(c, _)| c.to_string()).collect();
    Ok(FingerprintBuilder::new()
        .field("harness", env!("CARGO_PKG_VERSION"))
        .field("scenario", format!("{scenario:?}"))
        .field("reference", format!("{:?}", p.setup.reference))
        .field("preset", &p.name)
        .field("controllers", controllers.join(","))
        .field("runs", runs.to_string())
        .field("seed", s.seed.to_string())
        .finish())
}

/// The name of shard `s`'s part file.
pub fn part_file_name(s: Shard) -> String {
    format!("sweep-part-{}-of-{}.json", s.index, s.count)
}

/// Runs the draws of `shard` (all of them for `None`) of a `runs`-draw sweep of `plan`.
/// Whole: writes `out/sweep.json` and `out/sweep.md`. A shard: writes its part file
/// in `out`.
///
/// # Errors
/// A run that cannot start, or a file that cannot be written.
pub fn run(
    plan: &Plan,
    runs: usize,
    shard: Option<Shard>,
    out: &Path,
) -> Result<Written, SweepError> {
    let (p, section) = parts_of(plan)?;
    let fingerprint = fingerprint(plan, runs)?;
    let range = shard.unwrap_or(Shard::WHOLE).items(runs);
    let results = studies::sweep_runs(plan, &section, range.clone(), &MetricsConfig::default())?;
    let header = SweepHeader {
        preset: p.name.clone(),
        controllers: p.laws.iter().map(|(c, _)| *c).collect(),
        sweep: section,
    };
    let Some(shard) = shard else {
        return write_outputs(out, &fingerprint, &header, &results);
    };
    let part = Part::new(PART_KIND, fingerprint, shard, runs, header, results)?;
    let path = out.join(part_file_name(shard));
    batch::write_part(&path, &part)?;
    Ok(Written {
        files: vec![path],
        draws: range,
        total: runs,
        summaries: Vec::new(),
    })
}

/// Merges the part files `parts` (any order) and writes what the whole sweep writes.
///
/// # Errors
/// Parts that do not make one whole sweep ([`MergeError`]), or a failed write.
pub fn merge(parts: &[PathBuf], out: &Path) -> Result<Written, SweepError> {
    let m = batch::merge_files::<SweepHeader, SweepRun>(parts, PART_KIND)?;
    write_outputs(out, &m.fingerprint, &m.header, &m.items)
}

/// `sweep.json`: the sweep's fingerprint, preset, controllers and section, the summary
/// per controller, and every draw with each controller's metrics.
#[derive(Serialize)]
struct SweepJson<'a> {
    kind: &'static str,
    fingerprint: &'a Fingerprint,
    #[serde(flatten)]
    header: &'a SweepHeader,
    summary: &'a [SweepSummary],
    runs: Vec<Item<&'a SweepRun>>,
}

fn write_outputs(
    out: &Path,
    fingerprint: &Fingerprint,
    header: &SweepHeader,
    runs: &[SweepRun],
) -> Result<Written, SweepError> {
    let summaries = studies::sweep_summaries(&header.controllers, &header.sweep, runs);
    let json = SweepJson {
        kind: SWEEP_KIND,
        fingerprint,
        header,
        summary: &summaries,
        runs: runs
            .iter()
            .enumerate()
            .map(|(index, result)| Item { index, result })
            .collect(),
    };
    let mut text = serde_json::to_string_pretty(&json)?;
    text.push('\n');
    let json_path = out.join("sweep.json");
    write_atomic(&json_path, text.as_bytes())?;
    let draws: Vec<_> = runs.iter().map(|r| r.draw).collect();
    let md = studies_md::sweep_markdown(&header.preset, &header.sweep, &draws, &summaries);
    let md_path = out.join("sweep.md");
    write_atomic(&md_path, md.as_bytes())?;
    Ok(Written {
        files: vec![json_path, md_path],
        draws: 0..runs.len(),
        total: runs.len(),
        summaries,
    })
}

#[cfg(test)]
mod tests;
