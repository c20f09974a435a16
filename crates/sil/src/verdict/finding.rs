//! One verdict type for everything the harness judges: the paper's claims, the agreement
//! checks, the fault cases and the soak checks are all [`Finding`]s, and one function,
//! [`unexpected`], decides what `--check` makes of them given the scenario's
//! `known_deviations`.

use crate::controller::Controller;
use crate::scenario::KnownDeviation;
use serde::Serialize;

/// The outcome of one finding.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// The statement is true of this run.
    Holds,
    /// The statement is false (a NaN metric also fails).
    Fails,
    /// Something it needs did not run (e.g. a controller excluded with `--controller`).
    NotEvaluated,
}

impl Verdict {
    /// `Holds` when `ok`, else `Fails`.
    pub fn of(ok: bool) -> Self {
        if ok { Self::Holds } else { Self::Fails }
    }

    /// `"holds"`, `"fails"` or `"not evaluated"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Holds => "holds",
            Self::Fails => "fails",
            Self::NotEvaluated => "not evaluated",
        }
    }
}

/// One judged statement about a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Finding {
    /// Stable id, as a scenario's `known_deviations` names it: a claim id
    /// (`smc_ndo_dev_max_below_1mm`), `fault.<case>`, `soak.<check>` or `agreement.<check>`.
    pub id: String,
    /// The robot preset it is about, when it is about one.
    pub preset: Option<String>,
    /// The controller it is about, when it is about one.
    pub controller: Option<Controller>,
    /// What is claimed or checked, in words.
    pub statement: String,
    /// Whether it holds.
    pub verdict: Verdict,
    /// The numbers behind the verdict, in display units.
    pub detail: String,
    /// Whether `--check` judges it (the baselines' fault cases and soak checks are
    /// reported only).
    pub enforced: bool,
}

impl Finding {
    /// An enforced finding.
    pub fn new(id: impl Into<String>, statement: impl Into<String>, ok: bool) -> Self {
        Self {
            id: id.into(),
            preset: None,
            controller: None,
            statement: statement.into(),
            verdict: Verdict::of(ok),
            detail: String::new(),
            enforced: true,
        }
    }

    /// The same finding about `preset`.
    pub fn on(mut self, preset: impl Into<String>) -> Self {
        self.preset = Some(preset.into());
        self
    }

    /// The same finding about `controller`.
    pub fn of(mut self, controller: Controller) -> Self {
        self.controller = Some(controller);
        self
    }

    /// The same finding with `detail`.
    pub fn with_detail(mut self, detail: impl Into<String>) -> Self {
        self.detail = detail.into();
        self
    }

    /// The same finding with `verdict`.
    pub fn with_verdict(mut self, verdict: Verdict) -> Self {
        self.verdict = verdict;
        self
    }

    /// The same finding, reported but not judged by `--check`.
    pub fn reported_only(mut self) -> Self {
        self.enforced = false;
        self
    }

    /// Whether it holds.
    pub fn passed(&self) -> bool {
        self.verdict == Verdict::Holds
    }

    /// The scenario's known deviation for this finding, if it lists one.
    pub fn known<'a>(&self, known: &'a [KnownDeviation]) -> Option<&'a KnownDeviation> {
        known
            .iter()
            .find(|k| k.claim == self.id && self.preset.as_deref().is_none_or(|p| p == k.preset))
    }
}

/// What `--check` fails on, one line each: an enforced finding that fails and is not a
/// listed known deviation, or a listed one that now holds (the list must follow the
/// findings both ways). Findings that were not evaluated count as neither.
pub fn unexpected(findings: &[Finding], known: &[KnownDeviation]) -> Vec<String> {
    let mut out = Vec::new();
    for f in findings.iter().filter(|f| f.enforced) {
        let place = match (&f.preset, f.controller) {
            (Some(p), Some(c)) => format!("{p}/{c}: "),
            (Some(p), None) => format!("{p}: "),
            (None, Some(c)) => format!("{c}: "),
            (None, None) => String::new(),
        };
        match (f.verdict, f.known(known).is_some()) {
            (Verdict::Fails, false) => {
                out.push(format!("{place}{} fails: {}", f.id, f.detail));
            }
            (Verdict::Holds, true) => out.push(format!(
                "{place}{} is listed in known_deviations but now holds ({}): remove it from \
                 the scenario and from docs/results.md",
                f.id, f.detail
            )),
            _ => {}
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn known(preset: &str, id: &str) -> KnownDeviation {
        KnownDeviation {
            preset: preset.into(),
            claim: id.into(),
            reason: "because".into(),
        }
    }

    #[test]
    fn an_unlisted_failure_and_a_listed_success_are_unexpected() {
        let fails = Finding::new("a", "A", false).on("p").with_detail("1 > 0");
        let holds = Finding::new("b", "B", true).on("p");
        let list = [known("p", "b")];
        let u = unexpected(&[fails.clone(), holds.clone()], &list);
        assert_eq!(u.len(), 2, "{u:?}");
        assert!(u[0].starts_with("p: a fails: 1 > 0"), "{u:?}");
        assert!(u[1].contains("b is listed in known_deviations but now holds"));
        // Listed the other way round, both are as expected.
        assert!(unexpected(&[fails, holds], &[known("p", "a")]).is_empty());
    }

    #[test]
    fn the_preset_must_match_and_reported_findings_never_count() {
        let fails = Finding::new("a", "A", false).on("p");
        assert_eq!(
            unexpected(std::slice::from_ref(&fails), &[known("q", "a")]).len(),
            1
        );
        assert!(unexpected(&[fails.reported_only()], &[]).is_empty());
        let skipped = Finding::new("a", "A", false).with_verdict(Verdict::NotEvaluated);
        assert!(unexpected(&[skipped], &[known("p", "a")]).is_empty());
    }
}
