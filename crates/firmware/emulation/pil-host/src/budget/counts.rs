//! The counts file (format in `docs/firmware.md`): every measured item with its budget
//! and goal, and the tally that judges each item as it is measured.

use super::{BudgetFile, ItemBudget};
pub use crate::stats::Stats;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// One measured item in the counts file.
#[derive(Debug, Serialize)]
pub struct Measured {
    what: &'static str,
    board: &'static str,
    controller: &'static str,
    probe: &'static str,
    #[serde(flatten)]
    stats: Stats,
    budget_max: u64,
    goal: Option<u64>,
    goal_met: Option<bool>,
}

/// The accuracy of the micromath outer loop against the default (core trig) one, over
/// the replay (`micromath_vs_libm` in the counts file, named when the default was libm).
#[derive(Debug, Serialize)]
pub struct Accuracy {
    pub w_ref_max_abs_err_rad_s: f64,
    pub w_ref_dot_max_abs_err_rad_s2: f64,
    pub replay_steps: usize,
}

/// The counts file (format in `docs/firmware.md`).
#[derive(Debug, Serialize)]
pub struct Counts {
    pub format: u32,
    pub unit: &'static str,
    pub command: &'static str,
    pub items: BTreeMap<String, Measured>,
    pub micromath_vs_libm: Accuracy,
}

/// The verdict on one item: a short text, the goal's status, and the failure (over
/// budget, or no budget at all) if any.
pub fn judge(stats: &Stats, limit: Option<ItemBudget>) -> (String, String, Option<String>) {
    let goal_note = match limit.and_then(|l| l.goal) {
        Some(g) if stats.max <= g => format!("goal {g} met"),
        Some(g) => format!("goal {g} NOT MET"),
        None => String::new(),
    };
    match limit {
        Some(l) if stats.max <= l.max => (format!("ok (budget {})", l.max), goal_note, None),
        Some(l) => (
            format!("OVER BUDGET {}", l.max),
            goal_note,
            Some(format!("max {} > budget {}", stats.max, l.max)),
        ),
        None => ("NO BUDGET".into(), goal_note, Some("no budget".into())),
    }
}

/// Judges, prints and records each measured item; collects the failures.
pub struct Tally<'a> {
    budget: &'a BudgetFile,
    budget_path: &'a Path,
    /// The measured items by name.
    pub items: BTreeMap<String, Measured>,
    /// One line per item over budget or without one.
    pub failures: Vec<String>,
}

/// Where an item ran and what its window holds, for the counts file.
pub struct Origin {
    pub what: &'static str,
    pub board: &'static str,
    pub controller: &'static str,
    pub probe: &'static str,
}

impl<'a> Tally<'a> {
    pub fn new(budget: &'a BudgetFile, budget_path: &'a Path) -> Self {
        Self {
            budget,
            budget_path,
            items: BTreeMap::new(),
            failures: Vec::new(),
        }
    }

    /// Judges `stats` against the item's budget, prints its line and records it.
    pub fn add(&mut self, name: &str, stats: Stats, origin: Origin) {
        let limit = self.budget.items.get(name).copied();
        let goal = limit.and_then(|l| l.goal);
        let (verdict, goal_note, failure) = judge(&stats, limit);
        if let Some(f) = failure {
            self.failures
                .push(format!("{name}: {f} ({})", self.budget_path.display()));
        }
        println!(
            "{name:<30} {:>6} {:>9.1} {:>6}  {verdict:<18} {goal_note:<18} {}",
            stats.min, stats.mean, stats.max, origin.what
        );
        self.items.insert(
            name.to_owned(),
            Measured {
                what: origin.what,
                board: origin.board,
                controller: origin.controller,
                probe: origin.probe,
                stats,
                budget_max: limit.map(|l| l.max).unwrap_or_default(),
                goal,
                goal_met: goal.map(|g| stats.max <= g),
            },
        );
    }
}
