//! `ndo-smc-sil sweep` and `ndo-smc-sil merge`: the robustness sweep (study 3) on its
//! own, whole or as one shard of a batch (`crate::batch`), and the merge of the shards.
//!
//! The whole sweep and the merged shards write the same files, byte for byte:
//! `sweep.json` (every draw with every controller's metrics, and the summary per
//! controller) and `sweep.md` (the study-3 section of report.md, as it is there). A shard writes
//! `sweep-part-I-of-N.json`. The sweep is a batch [`Job`] ([`SweepJob`]): the shards,
//! part files and merge are `crate::batch`'s. Each draw and its scores come from
//! [`studies::sweep_run`] and the summary from [`studies::sweep_summaries`], the code
//! the full run uses; draw k is the same whichever shard runs it.

use crate::batch::{self, BatchError, Fingerprint, FingerprintBuilder, Items, Job, Shard};
use crate::controller::Controller;
use crate::output::write_atomic;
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

/// What a sweep command wrote: the draws run or merged, and the summary per controller.
pub type Written = batch::Written<SweepSummary>;

/// The scenario at `file` (or the reference one) as a plan for the presets and
/// controllers selected, checked as for a full run.
///
/// # Errors
/// The first rejected field, or a scenario without `[studies]` or without a preset.
pub fn prepare(
    file: Option<&Path>,
    presets: &[String],
    controllers: &[Controller],
) -> Result<Plan, BatchError> {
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
fn parts_of(plan: &Plan) -> Result<(&PresetPlan, SweepSection), BatchError> {
    let missing = |path: &str, what: &str| {
        BatchError::Scenario(ScenarioError::new(path, format!("the sweep needs {what}")))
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
pub fn fingerprint(plan: &Plan, runs: usize) -> Result<Fingerprint, BatchError> {
    let (p, s) = parts_of(plan)?;
    Ok(fingerprint_of(plan, p, &s, runs))
}

fn fingerprint_of(plan: &Plan, p: &PresetPlan, s: &SweepSection, runs: usize) -> Fingerprint {
    let scenario = Scenario {
        origin: Default::default(),
        ..plan.scenario.clone()
    };
    let controllers: Vec<String> = p.laws.iter().map(|(c, _)| c.to_string()).collect();
    FingerprintBuilder::new()
        .field("harness", env!("CARGO_PKG_VERSION"))
        .field("scenario", format!("{scenario:?}"))
        .field("reference", format!("{:?}", p.setup.reference))
        .field("preset", &p.name)
        .field("controllers", controllers.join(","))
        .field("runs", runs.to_string())
        .field("seed", s.seed.to_string())
        .finish()
}

/// `runs` draws of the sweep of a plan, as a batch [`Job`]: draw k is built from the
/// seed when scheduled (its noise table and plant with it) and dropped once every
/// controller has run on it.
#[derive(Debug)]
pub struct SweepJob<'a> {
    plan: &'a Plan,
    preset: &'a PresetPlan,
    section: SweepSection,
    runs: usize,
    metrics: MetricsConfig,
}

impl<'a> SweepJob<'a> {
    /// The sweep of `plan` (as [`prepare`] makes it) with `runs` draws.
    ///
    /// # Errors
    /// A plan without a preset or without a `[studies]` section.
    pub fn new(plan: &'a Plan, runs: usize) -> Result<Self, BatchError> {
        let (preset, section) = parts_of(plan)?;
        Ok(Self {
            plan,
            preset,
            section,
            runs,
            metrics: MetricsConfig::default(),
        })
    }
}

impl Items for SweepJob<'_> {
    type Output = SweepRun;

    fn total(&self) -> usize {
        self.runs
    }

    fn item(&self, index: usize) -> Result<SweepRun, VerdictError> {
        let d = studies::sweep_draws_in(&self.section, index..index + 1)
            .pop()
            .ok_or_else(|| {
                ScenarioError::new("studies.sweep", format!("draw {index} was not made"))
            })?;
        studies::sweep_run(self.plan, self.preset, &d, &self.metrics)
    }
}

impl Job for SweepJob<'_> {
    type Header = SweepHeader;
    type Summary = SweepSummary;
    const PART_KIND: &'static str = PART_KIND;
    const STEM: &'static str = "sweep";
    const BAR: Option<&'static str> = Some("sweep");

    fn fingerprint(&self) -> Fingerprint {
        fingerprint_of(self.plan, self.preset, &self.section, self.runs)
    }

    fn header(&self) -> SweepHeader {
        SweepHeader {
            preset: self.preset.name.clone(),
            controllers: self.preset.laws.iter().map(|(c, _)| *c).collect(),
            sweep: self.section,
        }
    }

    fn write(
        out: &Path,
        fingerprint: &Fingerprint,
        header: &SweepHeader,
        runs: &[SweepRun],
    ) -> Result<Written, BatchError> {
        write_outputs(out, fingerprint, header, runs)
    }
}

/// Runs the draws of `shard` (all of them for `None`) of a `runs`-draw sweep of `plan`.
/// Whole: writes `out/sweep.json` and `out/sweep.md`. A shard: writes
/// `out/sweep-part-I-of-N.json`.
///
/// # Errors
/// A run that cannot start, or a file that cannot be written.
pub fn run(
    plan: &Plan,
    runs: usize,
    shard: Option<Shard>,
    out: &Path,
) -> Result<Written, BatchError> {
    batch::run(&SweepJob::new(plan, runs)?, shard, out)
}

/// Merges the part files `parts` (any order) and writes what the whole sweep writes.
///
/// # Errors
/// Parts that do not make one whole sweep, or a failed write.
pub fn merge(parts: &[PathBuf], out: &Path) -> Result<Written, BatchError> {
    batch::merge_job::<SweepJob>(parts, out)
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
    runs: Vec<batch::Item<&'a SweepRun>>,
}

fn write_outputs(
    out: &Path,
    fingerprint: &Fingerprint,
    header: &SweepHeader,
    runs: &[SweepRun],
) -> Result<Written, BatchError> {
    let summaries = studies::sweep_summaries(&header.controllers, &header.sweep, runs);
    let json = SweepJson {
        kind: SWEEP_KIND,
        fingerprint,
        header,
        summary: &summaries,
        runs: batch::job::numbered(runs),
    };
    let json_path = batch::job::write_json(out, "sweep.json", &json)?;
    let draws: Vec<_> = runs.iter().map(|r| r.draw).collect();
    let md = studies_md::sweep_markdown(&header.preset, &header.sweep, &draws, &summaries);
    let md_path = out.join("sweep.md");
    write_atomic(&md_path, md.as_bytes())?;
    Ok(Written {
        files: vec![json_path, md_path],
        items: 0..runs.len(),
        total: runs.len(),
        summary: summaries,
    })
}

#[cfg(test)]
mod tests;
