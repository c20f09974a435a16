//! How a finding is shown in report.md and on the terminal: a failure the scenario lists
//! as a known deviation is shown as that, never as a bare "fails".

use crate::scenario::KnownDeviation;
use crate::verdict::finding::{Finding, Verdict};

/// What a reader is told about one finding (or a group of them).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status<'a> {
    /// The statement holds.
    Holds,
    /// It fails and the scenario does not list it.
    Fails,
    /// It fails as the scenario's `known_deviations` says it does.
    Known(&'a KnownDeviation),
    /// The scenario lists it as a known deviation, but it holds (`--check` fails on this).
    ListedButHolds(&'a KnownDeviation),
    /// Something it needs did not run.
    NotEvaluated,
}

impl<'a> Status<'a> {
    /// The status of `f` given the scenario's known deviations. A list entry names a
    /// finding and a preset, not a controller: a reported-only finding (a baseline's)
    /// that holds is not flagged by it, as `--check` does not flag it either.
    pub fn of(f: &Finding, known: &'a [KnownDeviation]) -> Self {
        match (f.verdict, f.known(known)) {
            (Verdict::Holds, Some(k)) if f.enforced => Self::ListedButHolds(k),
            (Verdict::Holds, _) => Self::Holds,
            (Verdict::Fails, None) => Self::Fails,
            (Verdict::Fails, Some(k)) => Self::Known(k),
            (Verdict::NotEvaluated, _) => Self::NotEvaluated,
        }
    }

    /// The status of a group (a soak run, a preset's claims): the most serious member's,
    /// in the order unlisted failure, listed-but-holds, known deviation, not evaluated,
    /// holds; `Holds` for an empty group.
    pub fn worst(all: impl IntoIterator<Item = Self>) -> Self {
        all.into_iter()
            .max_by_key(Self::rank)
            .unwrap_or(Self::Holds)
    }

    fn rank(&self) -> u8 {
        match self {
            Self::Holds => 0,
            Self::NotEvaluated => 1,
            Self::Known(_) => 2,
            Self::ListedButHolds(_) => 3,
            Self::Fails => 4,
        }
    }

    /// Plain text, for the terminal: `holds`, `fails`, `known deviation: <id>`, ….
    pub fn text(&self) -> String {
        match self {
            Self::Holds => "holds".to_string(),
            Self::Fails => "fails".to_string(),
            Self::Known(k) => format!("known deviation: {}", k.claim),
            Self::ListedButHolds(k) => format!("holds, but listed as known deviation {}", k.claim),
            Self::NotEvaluated => "not evaluated".to_string(),
        }
    }

    /// Markdown for a table cell (no `|`): failures in bold, known deviations named.
    pub fn markdown(&self) -> String {
        match self {
            Self::Holds => "✅ holds".to_string(),
            Self::Fails => "❌ **fails**".to_string(),
            Self::Known(k) => format!("⚠️ known deviation (`{}`)", k.claim),
            Self::ListedButHolds(k) => format!(
                "❌ **holds, but listed as known deviation** `{}`: remove it from the scenario",
                k.claim
            ),
            Self::NotEvaluated => "➖ not evaluated".to_string(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn listed(claim: &str) -> KnownDeviation {
        KnownDeviation {
            preset: "p".into(),
            claim: claim.into(),
            reason: "why".into(),
        }
    }

    #[test]
    fn a_listed_failure_is_a_known_deviation_and_never_a_bare_failure() {
        let known = [listed("soak.deviation_max")];
        let fails = Finding::new("soak.deviation_max", "deviation max", false).on("p");
        let s = Status::of(&fails, &known);
        assert_eq!(s, Status::Known(&known[0]));
        assert_eq!(s.text(), "known deviation: soak.deviation_max");
        assert!(!s.markdown().contains("fails"), "{}", s.markdown());
        // Another preset's list entry does not cover it.
        let other = Finding::new("soak.deviation_max", "deviation max", false).on("q");
        assert_eq!(Status::of(&other, &known), Status::Fails);
        let holds = Finding::new("soak.deviation_max", "deviation max", true).on("p");
        assert_eq!(
            Status::of(&holds, &known),
            Status::ListedButHolds(&known[0])
        );
        assert_eq!(Status::of(&holds.reported_only(), &known), Status::Holds);
    }

    #[test]
    fn a_group_shows_its_most_serious_member() {
        let k = listed("a");
        assert_eq!(Status::worst([]), Status::Holds);
        assert_eq!(
            Status::worst([Status::Holds, Status::Known(&k)]),
            Status::Known(&k)
        );
        assert_eq!(
            Status::worst([Status::Known(&k), Status::Fails, Status::Holds]),
            Status::Fails
        );
    }
}
