//! The cost a tuning minimises, and its constraints (`docs/tune.md`, "Cost").
//!
//! For gains g on a set of n members with metrics m_i(g):
//!
//! J(g) = mean_i dev_rms_i(g) / D + w · mean_i hf_u_i(g) / H,
//!
//! with D and H the same means for the normalising gains (the scenario's SMC-NDO gains,
//! the paper's in `scenarios/paper.toml`) on the same members, so J = 1 + w there. A
//! candidate is infeasible when on any member a core builder rejects it, a metric is
//! not finite, the torque saturates at t ≥ 5 s (sat_frac > `sat_frac_max`, default 0) or t_conv
//! is missing or above `t_conv_max_s`. An infeasible candidate costs
//! [`INFEASIBLE`] + [`INFEASIBLE`]·(share of members that violate), a rejected one
//! 2·[`INFEASIBLE`]; a feasible cost is capped at [`INFEASIBLE`], so every feasible
//! candidate ranks above every infeasible one, and the grading lets the search tell
//! "less infeasible".

use super::ensemble::Outcome;
use crate::verdict::metrics::Metrics;
use serde::Serialize;

/// Base cost of an infeasible candidate (a feasible one near the paper gains costs ≈ 1 + w).
pub const INFEASIBLE: f64 = 100.0;

/// The hard constraints every member must meet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constraints {
    /// Largest allowed t_conv \[s\].
    pub t_conv_max_s: f64,
    /// Largest allowed sat_frac \[1\] (0: none).
    pub sat_frac_max: f64,
}

/// Why one member's run breaks a constraint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Violation {
    /// A core builder rejected the gains.
    Rejected,
    /// A metric is NaN or infinite.
    NotFinite,
    /// The torque was at its limit at t ≥ 5 s more often than allowed.
    Saturates,
    /// |s| never stayed within Φ = 0.1 rad/s for 1 s, or only after t_conv_max_s.
    SlowConvergence,
}

impl Constraints {
    /// The first constraint `outcome` breaks, if any.
    pub fn violation(&self, outcome: &Outcome) -> Option<Violation> {
        let m = match outcome {
            Outcome::Rejected => return Some(Violation::Rejected),
            Outcome::Ran(m) => m,
        };
        let finite = [m.dev_rms, m.dev_max, m.hf_u, m.tv_u, m.sat_frac]
            .iter()
            .all(|v| v.is_finite());
        if !finite {
            return Some(Violation::NotFinite);
        }
        if m.sat_frac > self.sat_frac_max {
            return Some(Violation::Saturates);
        }
        match m.t_conv {
            Some(t) if t <= self.t_conv_max_s => None,
            _ => Some(Violation::SlowConvergence),
        }
    }
}

/// The means the cost divides by: those of the normalising gains on the same members.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Normaliser {
    /// D: mean dev_rms \[m\].
    pub dev_rms: f64,
    /// H: mean hf_u \[N m\].
    pub hf_u: f64,
}

impl Normaliser {
    /// The means of `outcomes`, when every member ran and both means are finite and > 0.
    pub fn of(outcomes: &[Outcome]) -> Option<Self> {
        let (d, h) = means(outcomes)?;
        (d.is_finite() && h.is_finite() && d > 0.0 && h > 0.0).then_some(Self {
            dev_rms: d,
            hf_u: h,
        })
    }
}

/// Mean dev_rms \[m\] and mean hf_u \[N m\] of `outcomes`; `None` if one was rejected or
/// there are none. Summed in index order, so the result does not depend on threads.
pub fn means(outcomes: &[Outcome]) -> Option<(f64, f64)> {
    let ran: Vec<&Metrics> = outcomes
        .iter()
        .map(|o| match o {
            Outcome::Ran(m) => Some(m),
            Outcome::Rejected => None,
        })
        .collect::<Option<_>>()?;
    if ran.is_empty() {
        return None;
    }
    let n = ran.len() as f64;
    let d = ran.iter().map(|m| m.dev_rms).sum::<f64>() / n;
    let h = ran.iter().map(|m| m.hf_u).sum::<f64>() / n;
    Some((d, h))
}

/// How many members broke each constraint (a member counts once, for the first it breaks).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Reasons {
    /// A core builder rejected the gains.
    pub rejected: usize,
    /// A metric was not finite.
    pub not_finite: usize,
    /// The torque saturated more often than `sat_frac_max`.
    pub saturates: usize,
    /// t_conv missing or above `t_conv_max_s`.
    pub slow_convergence: usize,
}

impl Reasons {
    /// The reasons `outcomes` break `c`.
    pub fn of(outcomes: &[Outcome], c: &Constraints) -> Self {
        let mut reasons = Self::default();
        for v in outcomes.iter().filter_map(|o| c.violation(o)) {
            reasons.count(v);
        }
        reasons
    }

    fn count(&mut self, v: Violation) {
        let n = match v {
            Violation::Rejected => &mut self.rejected,
            Violation::NotFinite => &mut self.not_finite,
            Violation::Saturates => &mut self.saturates,
            Violation::SlowConvergence => &mut self.slow_convergence,
        };
        *n += 1;
    }

    /// Each reason with its count, in words (empty when none), against `c`'s limits.
    pub fn describe(&self, c: &Constraints) -> String {
        let parts = [
            (self.rejected, "rejected by a core builder".to_string()),
            (self.not_finite, "a metric not finite".to_string()),
            (
                self.saturates,
                format!(
                    "torque at its limit beyond sat_frac_max = {}",
                    c.sat_frac_max
                ),
            ),
            (
                self.slow_convergence,
                format!(
                    "|s| never within Φ for 1 s before t_conv_max_s = {} s",
                    c.t_conv_max_s
                ),
            ),
        ];
        parts
            .iter()
            .filter(|(n, _)| *n > 0)
            .map(|(n, what)| format!("{n} member(s): {what}"))
            .collect::<Vec<_>>()
            .join("; ")
    }
}

/// One candidate judged on one set of members.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Score {
    /// J, or the infeasible cost.
    pub cost: f64,
    /// Every member met every constraint.
    pub feasible: bool,
    /// Members that broke a constraint.
    pub violations: usize,
    /// Which constraints they broke.
    pub reasons: Reasons,
    /// Mean dev_rms \[m\] (`None` when a builder rejected the gains).
    pub dev_rms: Option<f64>,
    /// Mean hf_u \[N m\].
    pub hf_u: Option<f64>,
}

/// The score of `outcomes` with weight `w` on hf_u.
pub fn score(outcomes: &[Outcome], norm: &Normaliser, w: f64, c: &Constraints) -> Score {
    let reasons = Reasons::of(outcomes, c);
    let violations = outcomes.iter().filter(|o| c.violation(o).is_some()).count();
    let means = means(outcomes);
    let share = violations as f64 / outcomes.len().max(1) as f64;
    let cost = match means {
        None => 2.0 * INFEASIBLE,
        Some(_) if violations > 0 => INFEASIBLE * (1.0 + share),
        Some((d, h)) => (d / norm.dev_rms + w * h / norm.hf_u).min(INFEASIBLE),
    };
    Score {
        cost,
        feasible: violations == 0 && means.is_some(),
        violations,
        reasons,
        dev_rms: means.map(|m| m.0),
        hf_u: means.map(|m| m.1),
    }
}
