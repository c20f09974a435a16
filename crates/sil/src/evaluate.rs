//! `ndo-smc-sil evaluate`: one set of gains scored on members of the scenario's `[tune]`
//! ensemble (the tuning set, the held-out set or both), whole or as one shard of a batch
//! (`crate::batch`); `ndo-smc-sil merge` puts the shards together.
//!
//! The whole evaluation and the merged shards write the same files, byte for byte:
//! `evaluation.json` (the fingerprint, the controller, the gains, per member its index,
//! set, draw and full metrics, and per set the means the tuner's cost uses) and
//! `evaluation.md` (the per-set table). A shard writes `evaluation-part-I-of-N.json`.
//! Every member is run by [`Ensemble::evaluate`], the tuner's own evaluation, and the
//! means are [`cost::means`]; member k's result does not depend on the shard that runs it.
//!
//! - [`gains`]: the gains to score, from the scenario or from a `gains.toml`.
//! - [`markdown`]: the text of `evaluation.md`.

pub mod gains;
pub mod markdown;

use crate::batch::{self, BatchError, Fingerprint, FingerprintBuilder, Items, Job, Shard};
use crate::controller::Controller;
use crate::output::write_atomic;
use crate::scenario::{LawConfig, Scenario, TuneSection};
use crate::tune::cost::{self, Constraints, Violation};
use crate::tune::ensemble::{Draw, Ensemble, Outcome, draw};
use crate::tune::space::gains_table;
use crate::verdict::error::VerdictError;
use crate::verdict::metrics::Metrics;
use serde::{Deserialize, Serialize};
use std::ops::Range;
use std::path::{Path, PathBuf};

/// `kind` of an evaluation's part files.
pub const PART_KIND: &str = "ndo-smc-sil evaluate part";

/// `kind` of `evaluation.json`.
pub const EVALUATION_KIND: &str = "ndo-smc-sil evaluation";

/// Which members of the ensemble are scored (`--set`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
#[clap(rename_all = "kebab-case")]
pub enum Selection {
    /// The tuning members (those the search saw).
    Tuning,
    /// The held-out members (those it did not).
    #[default]
    HeldOut,
    /// Both, tuning members first.
    All,
}

impl Selection {
    /// The name `--set` takes.
    pub fn name(self) -> &'static str {
        match self {
            Selection::Tuning => "tuning",
            Selection::HeldOut => "held-out",
            Selection::All => "all",
        }
    }
}

/// The set a member belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Set {
    /// Members 0..tuning_members.
    Tuning,
    /// The members after them.
    HeldOut,
}

impl Set {
    /// As `--set` and the tables name it.
    pub fn name(self) -> &'static str {
        match self {
            Set::Tuning => "tuning",
            Set::HeldOut => "held-out",
        }
    }
}

/// What to evaluate, and where to write it.
#[derive(Debug, Clone, PartialEq)]
pub struct Request {
    /// The scenario file (`None`: the embedded reference scenario, `[tune]` defaults).
    pub scenario: Option<PathBuf>,
    /// The controller whose gains are scored.
    pub controller: Controller,
    /// A gains file as `tune` writes it (`None`: the scenario's own gains).
    pub gains: Option<PathBuf>,
    /// The members scored.
    pub selection: Selection,
    /// Only this shard of the selected members (`None`: all of them).
    pub shard: Option<Shard>,
    /// Output directory.
    pub out: PathBuf,
}

/// What the outputs need besides the members: the same in every part.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvaluationHeader {
    /// The controller scored.
    pub controller: Controller,
    /// The robot preset of every member.
    pub preset: String,
    /// The `[tune]` seed of the draws.
    pub seed: u64,
    /// The members selected.
    pub selection: Selection,
    /// Index of the first selected member (item k of the batch is member first + k).
    pub first_member: usize,
    /// Tuning members in the ensemble \[1\].
    pub tuning_members: usize,
    /// Held-out members in the ensemble \[1\].
    pub held_out_members: usize,
    /// The largest t_conv allowed \[s\] (`tune.t_conv_max_s`).
    pub t_conv_max_s: f64,
    /// The largest sat_frac allowed \[1\] (`tune.sat_frac_max`).
    pub sat_frac_max: f64,
    /// The gains scored, as the controller's scenario table holds them.
    pub gains: toml::Table,
}

impl EvaluationHeader {
    /// The set of member `index`.
    pub fn set_of(&self, index: usize) -> Set {
        if index < self.tuning_members {
            Set::Tuning
        } else {
            Set::HeldOut
        }
    }

    pub(crate) fn constraints(&self) -> Constraints {
        Constraints {
            t_conv_max_s: self.t_conv_max_s,
            sat_frac_max: self.sat_frac_max,
        }
    }
}

/// One member's result: its draw and its metrics (`None`: a core builder rejected the gains).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MemberResult {
    /// What was drawn for it.
    pub draw: Draw,
    /// Its run's metrics.
    pub metrics: Option<Metrics>,
}

/// One set's members summarised as the tuner's cost sees them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SetSummary {
    /// The set.
    pub set: Set,
    /// Members of it scored \[1\].
    pub members: usize,
    /// Mean dev_rms \[m\] ([`cost::means`]; `None` when a builder rejected the gains).
    pub dev_rms_mean: Option<f64>,
    /// Mean hf_u \[N m\].
    pub hf_u_mean: Option<f64>,
    /// Members that broke a constraint of `[tune]` \[1\].
    pub violations: usize,
    /// Every member met every constraint and the means exist.
    pub feasible: bool,
    /// Which constraints the violating members broke.
    pub reasons: cost::Reasons,
}

/// What an evaluate (or merge) command wrote: the members run or merged (ensemble
/// indices), and the summary per set.
pub type Written = batch::Written<SetSummary>;

/// A request made ready: the ensemble built, the gains read and checked.
#[derive(Debug, Clone)]
pub struct Prepared {
    scenario: Scenario,
    section: TuneSection,
    ensemble: Ensemble,
    controller: Controller,
    law: LawConfig,
    selection: Selection,
}

impl Prepared {
    /// The ensemble indices of the selected members.
    pub fn members(&self) -> Range<usize> {
        match self.selection {
            Selection::Tuning => self.ensemble.tuning_set(),
            Selection::HeldOut => self.ensemble.held_out_set(),
            Selection::All => 0..self.ensemble.len(),
        }
    }

    /// The gains scored.
    pub fn law(&self) -> &LawConfig {
        &self.law
    }
}

/// Reads the scenario (and the gains file) of `request`, checks `[tune]` (its defaults
/// when the scenario has none) and the gains, and builds the ensemble.
///
/// # Errors
/// The first rejected field of the scenario, of `[tune]` or of the gains file, or gains
/// a core builder rejects.
pub fn prepare(request: &Request) -> Result<Prepared, BatchError> {
    let mut scenario = match &request.scenario {
        Some(f) => Scenario::from_file(f)?,
        None => Scenario::reference()?,
    };
    let file_gains = match &request.gains {
        Some(file) => {
            let g = gains::read(file, request.controller)?;
            // The estimator tuned with the gains, if any: every member reads it.
            gains::fit_estimator(&mut scenario, file, &g)?;
            Some(g)
        }
        None => None,
    };
    let section = scenario.tune.clone().unwrap_or_default();
    section
        .validate(scenario.run.period_s, scenario.run.duration_s, |p| {
            scenario.robot(p).is_some()
        })
        .map_err(|e| scenario.locate(e))?;
    let ensemble = Ensemble::new(&scenario, &section).map_err(|e| scenario.locate(e))?;
    let controller = request.controller;
    let law = match &file_gains {
        Some(g) => g.law,
        None => ensemble.scenario_law(controller),
    };
    if let Some(mut e) = ensemble.rejection(controller, &law) {
        e.file = request.gains.clone().or_else(|| request.scenario.clone());
        return Err(e.into());
    }
    Ok(Prepared {
        scenario,
        section,
        ensemble,
        controller,
        law,
        selection: request.selection,
    })
}

/// The fingerprint of the evaluation `p`: the harness version, the whole scenario as
/// parsed (every value, not its file's comments or name), the `[tune]` section used,
/// every path as built (a csv table's rows too), the controller, the gains (to the
/// bit), the set selected and its members.
pub fn fingerprint(p: &Prepared) -> Fingerprint {
    let scenario = Scenario {
        origin: Default::default(),
        ..p.scenario.clone()
    };
    let paths = p.section.paths.len().max(1).min(p.ensemble.len());
    let references: Vec<String> = p
        .ensemble
        .references()
        .take(paths)
        .map(|r| format!("{r:?}"))
        .collect();
    let members = p.members();
    FingerprintBuilder::new()
        .field("harness", env!("CARGO_PKG_VERSION"))
        .field("command", "evaluate")
        .field("scenario", format!("{scenario:?}"))
        .field("tune", format!("{:?}", p.section))
        .field("references", references.join("\n"))
        .field("controller", p.controller.name())
        .field("gains", format!("{:?}", p.law))
        .field("selection", p.selection.name())
        .field("members", format!("{}..{}", members.start, members.end))
        .finish()
}

/// The evaluation as a batch: item k is selected member `members().start + k`, built
/// from its draw when scheduled and dropped once scored.
impl Items for Prepared {
    type Output = MemberResult;

    fn total(&self) -> usize {
        self.members().len()
    }

    fn item(&self, k: usize) -> Result<MemberResult, VerdictError> {
        let index = self.members().start + k;
        let o = self.ensemble.evaluate(index, self.controller, &self.law)?;
        Ok(MemberResult {
            draw: draw(&self.section, index),
            metrics: match o {
                Outcome::Ran(m) => Some(m),
                Outcome::Rejected => None,
            },
        })
    }
}

impl Job for Prepared {
    type Header = EvaluationHeader;
    type Summary = SetSummary;
    const PART_KIND: &'static str = PART_KIND;
    const STEM: &'static str = "evaluation";

    fn fingerprint(&self) -> Fingerprint {
        fingerprint(self)
    }

    fn header(&self) -> EvaluationHeader {
        EvaluationHeader {
            controller: self.controller,
            preset: self.ensemble.preset.clone(),
            seed: self.section.seed,
            selection: self.selection,
            first_member: self.members().start,
            tuning_members: self.section.tuning_members,
            held_out_members: self.section.held_out_members,
            t_conv_max_s: self.section.t_conv_max_s,
            sat_frac_max: self.section.sat_frac_max,
            gains: gains_table(&self.law),
        }
    }

    fn first(header: &EvaluationHeader) -> usize {
        header.first_member
    }

    fn write(
        out: &Path,
        fingerprint: &Fingerprint,
        header: &EvaluationHeader,
        results: &[MemberResult],
    ) -> Result<Written, BatchError> {
        write_outputs(out, fingerprint, header, results)
    }
}

/// Scores the members of `shard` (all of them for `None`) of the selection of `p`.
/// Whole: writes `out/evaluation.json` and `out/evaluation.md`. A shard: writes
/// `out/evaluation-part-I-of-N.json`.
///
/// # Errors
/// A run that cannot start, or a file that cannot be written.
pub fn run(p: &Prepared, shard: Option<Shard>, out: &Path) -> Result<Written, BatchError> {
    batch::run(p, shard, out)
}

/// Merges the part files `parts` (any order) and writes what the whole evaluation writes.
///
/// # Errors
/// Parts that do not make one whole evaluation, or a failed write.
pub fn merge(parts: &[PathBuf], out: &Path) -> Result<Written, BatchError> {
    batch::merge_job::<Prepared>(parts, out)
}

/// The outcome `result` stands for.
fn outcome(result: &MemberResult) -> Outcome {
    result.metrics.map_or(Outcome::Rejected, Outcome::Ran)
}

/// Per set present in `results` (tuning first), its means and violations.
pub fn summaries(header: &EvaluationHeader, results: &[MemberResult]) -> Vec<SetSummary> {
    let c = header.constraints();
    [Set::Tuning, Set::HeldOut]
        .into_iter()
        .filter_map(|set| {
            let outcomes: Vec<Outcome> = results
                .iter()
                .enumerate()
                .filter(|(k, _)| header.set_of(header.first_member + k) == set)
                .map(|(_, r)| outcome(r))
                .collect();
            if outcomes.is_empty() {
                return None;
            }
            let means = cost::means(&outcomes);
            let violations = outcomes.iter().filter(|o| c.violation(o).is_some()).count();
            Some(SetSummary {
                set,
                members: outcomes.len(),
                dev_rms_mean: means.map(|m| m.0),
                hf_u_mean: means.map(|m| m.1),
                violations,
                feasible: violations == 0 && means.is_some(),
                reasons: cost::Reasons::of(&outcomes, &c),
            })
        })
        .collect()
}

/// One member in `evaluation.json`.
#[derive(Serialize)]
struct MemberJson<'a> {
    index: usize,
    set: Set,
    draw: &'a Draw,
    metrics: Option<&'a Metrics>,
    violation: Option<Violation>,
}

/// `evaluation.json`.
#[derive(Serialize)]
struct EvaluationJson<'a> {
    kind: &'static str,
    fingerprint: &'a Fingerprint,
    #[serde(flatten)]
    header: &'a EvaluationHeader,
    sets: &'a [SetSummary],
    members: Vec<MemberJson<'a>>,
}

fn write_outputs(
    out: &Path,
    fingerprint: &Fingerprint,
    header: &EvaluationHeader,
    results: &[MemberResult],
) -> Result<Written, BatchError> {
    let sets = summaries(header, results);
    let c = header.constraints();
    let json = EvaluationJson {
        kind: EVALUATION_KIND,
        fingerprint,
        header,
        sets: &sets,
        members: results
            .iter()
            .enumerate()
            .map(|(k, r)| {
                let index = header.first_member + k;
                MemberJson {
                    index,
                    set: header.set_of(index),
                    draw: &r.draw,
                    metrics: r.metrics.as_ref(),
                    violation: c.violation(&outcome(r)),
                }
            })
            .collect(),
    };
    let json_path = batch::job::write_json(out, "evaluation.json", &json)?;
    let md = markdown::evaluation_markdown(fingerprint, header, results.len(), &sets);
    let md_path = out.join("evaluation.md");
    write_atomic(&md_path, md.as_bytes())?;
    let first = header.first_member;
    Ok(Written {
        files: vec![json_path, md_path],
        items: first..first + results.len(),
        total: results.len(),
        summary: sets,
    })
}

#[cfg(test)]
mod estimator_tests;
#[cfg(test)]
mod tests;
