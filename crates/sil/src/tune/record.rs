//! What a tuning found, as `tune.json` holds it: every candidate's scores and metrics,
//! each weight's search, and the cost's definition.

use super::cost::{Normaliser, Score};
use super::ensemble::Draw;
use crate::controller::Controller;
use crate::verdict::metrics::Metrics;
use serde::Serialize;
use std::collections::BTreeMap;

/// One set of gains with its scores and per-member metrics on both sets.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Candidate {
    /// The varied gains by scenario field, in their units.
    pub gains: BTreeMap<String, f64>,
    /// Score on the tuning members (normalised by the tuning members' means).
    pub tuning: Score,
    /// Score on the held-out members (normalised by the held-out members' means).
    pub held_out: Score,
    /// Per tuning member, its metrics (`None`: the core rejected the gains).
    pub tuning_metrics: Vec<Option<Metrics>>,
    /// Per held-out member, its metrics.
    pub held_out_metrics: Vec<Option<Metrics>>,
}

/// One evaluation of a search.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Step {
    /// The gains run (moved onto the bounds), in the space's order.
    pub gains: Vec<f64>,
    /// The cost the search saw (with the bound penalty).
    pub cost: f64,
    /// Every tuning member met every constraint.
    pub feasible: bool,
}

/// The search for one weight.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WeightRun {
    /// w.
    pub weight: f64,
    /// Evaluations taken.
    pub evaluations: usize,
    /// Which evaluation was best (0-based).
    pub best_evaluation: usize,
    /// The best gains.
    pub tuned: Candidate,
    /// Its gains file in the output directory.
    pub gains_file: String,
    /// Every evaluation in order.
    pub history: Vec<Step>,
}

/// tune.json.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TuneRecord {
    /// The controller tuned.
    pub controller: Controller,
    /// The robot preset.
    pub preset: String,
    /// The `[tune]` seed of the draws.
    pub seed: u64,
    /// The varied gains' fields, units and ln bounds, in vector order.
    pub knobs: Vec<(String, String, [f64; 2])>,
    /// The tuning members' draws.
    pub tuning_members: Vec<Draw>,
    /// The held-out members' draws.
    pub held_out_members: Vec<Draw>,
    /// The cost's definition.
    pub cost: String,
    /// The largest t_conv allowed \[s\].
    pub t_conv_max_s: f64,
    /// The largest sat_frac allowed \[1\].
    pub sat_frac_max: f64,
    /// D and H on the tuning members.
    pub normaliser_tuning: Normaliser,
    /// D and H on the held-out members.
    pub normaliser_held_out: Normaliser,
    /// The scenario's own gains of the controller (the paper's in `scenarios/paper.toml`).
    pub scenario_gains: Candidate,
    /// One search per weight.
    pub weights: Vec<WeightRun>,
}

/// What the command did, for the terminal.
#[derive(Debug, Clone, PartialEq)]
pub struct TuneOutcome {
    /// Everything written to tune.json.
    pub record: TuneRecord,
    /// The summary table.
    pub summary: String,
}

/// The cost's definition, as written to tune.json and `docs/tune.md`.
pub const COST_TEXT: &str = "J = mean dev_rms / D + w * mean hf_u / H over the members, D and H the same means for the scenario's smc_ndo gains on the same members; infeasible (a core builder rejects the gains, a non-finite metric, sat_frac > sat_frac_max for t >= 5 s, or t_conv missing or > t_conv_max_s on any member): 100 * (1 + share of members violating), rejected 200; feasible J capped at 100; plus 10 per squared ln unit outside the bounds";
