//! The Summary at the top of report.md: one line per kind of finding (claims, known
//! deviations, agreement, faults, soak), the budget and `--check`'s verdict, each linking
//! to its section.

use super::anchor::Toc;
use super::status::Status;
use crate::controller::Controller;
use crate::scenario::KnownDeviation;
use crate::verdict::finding::{Finding, unexpected};
use std::fmt::Write;

/// How many findings of a group have each status.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct Tally {
    /// Hold.
    pub holds: usize,
    /// Fail, unlisted.
    pub fails: usize,
    /// Fail as listed in `known_deviations`.
    pub known: usize,
    /// Listed in `known_deviations` but hold.
    pub listed_but_hold: usize,
    /// Not evaluated.
    pub not_evaluated: usize,
}

impl Tally {
    /// The tally of `findings`.
    pub fn of<'a>(
        findings: impl IntoIterator<Item = &'a Finding>,
        known: &[KnownDeviation],
    ) -> Self {
        let mut t = Self::default();
        for f in findings {
            match Status::of(f, known) {
                Status::Holds => t.holds += 1,
                Status::Fails => t.fails += 1,
                Status::Known(_) => t.known += 1,
                Status::ListedButHolds(_) => t.listed_but_hold += 1,
                Status::NotEvaluated => t.not_evaluated += 1,
            }
        }
        t
    }

    /// Findings counted.
    pub fn total(&self) -> usize {
        self.holds + self.fails + self.known + self.listed_but_hold + self.not_evaluated
    }

    /// E.g. `12 hold, **1 fail**, 1 known deviation` (failures in bold when `enforced`);
    /// zero counts of the rarer kinds are left out.
    pub fn words(&self, enforced: bool) -> String {
        let mut w = vec![format!("{} hold", self.holds)];
        w.push(if self.fails > 0 && enforced {
            format!("**{} fail**", self.fails)
        } else {
            format!("{} fail", self.fails)
        });
        if self.known > 0 {
            w.push(plural(self.known, "known deviation"));
        }
        if self.listed_but_hold > 0 {
            w.push(format!(
                "**{} listed as known deviation but hold{}**",
                self.listed_but_hold,
                if self.listed_but_hold == 1 { "s" } else { "" }
            ));
        }
        if self.not_evaluated > 0 {
            w.push(format!("{} not evaluated", self.not_evaluated));
        }
        w.join(", ")
    }
}

fn plural(n: usize, what: &str) -> String {
    format!("{n} {what}{}", if n == 1 { "" } else { "s" })
}

/// `[text](#anchor)`, or `text` alone when the heading is missing.
fn link(text: &str, anchor: Option<&str>) -> String {
    match anchor {
        Some(a) => format!("[{text}](#{a})"),
        None => text.to_string(),
    }
}

/// Where a finding is reported: its section's heading.
fn section_of(f: &Finding) -> &'static str {
    if f.id.starts_with("fault.") {
        "Faults"
    } else if f.id.starts_with("soak.") {
        "Soak"
    } else if f.id.starts_with("agreement.") {
        "Agreement checks"
    } else {
        "Claims (spec §6)"
    }
}

/// The anchor of the section reporting `f` (a claim: its preset's claims table).
fn anchor_of<'t>(toc: &'t Toc, f: &Finding) -> Option<&'t str> {
    match (section_of(f), &f.preset) {
        ("Claims (spec §6)", Some(p)) => {
            toc.find(Some(&format!("Preset `{p}`")), "Claims (spec §6)")
        }
        (s, _) => toc.find(None, s),
    }
}

/// What the Summary sums up.
#[derive(Debug, Clone, Copy)]
pub struct SummaryInput<'a> {
    /// Per preset, its name and its claims.
    pub presets: &'a [(&'a str, &'a [Finding])],
    /// Every finding beyond the claims (agreement, faults, soak).
    pub findings: &'a [Finding],
    /// The scenario's known deviations.
    pub known: &'a [KnownDeviation],
    /// The budget in one line, when it was measured.
    pub budget: Option<&'a str>,
}

/// The Summary's lines (Markdown list items); `toc` holds the report's headings.
pub fn summary_markdown(input: &SummaryInput<'_>, toc: &Toc) -> String {
    let known = input.known;
    let all: Vec<&Finding> = input
        .presets
        .iter()
        .flat_map(|(_, claims)| claims.iter())
        .chain(input.findings)
        .collect();
    let mut md = String::new();

    // The scenario's own pass criteria first: they are what a user's `--check` is about.
    let criteria: Vec<&Finding> = all
        .iter()
        .copied()
        .filter(|f| f.id.starts_with("criterion."))
        .collect();
    if !criteria.is_empty() {
        let _ = writeln!(md, "- **Criteria** (`[[criteria]]`):");
        for f in criteria {
            let place = match (&f.preset, f.controller) {
                (Some(p), Some(c)) => format!(" on `{p}`/`{c}`"),
                (Some(p), None) => format!(" on `{p}`"),
                _ => String::new(),
            };
            // The statement starts with the criterion's name when it has one.
            let _ = writeln!(
                md,
                "  - {}{place}: {}: {}",
                f.statement,
                f.detail,
                Status::of(f, known).markdown()
            );
        }
    }

    let claims = Tally::of(input.presets.iter().flat_map(|(_, c)| c.iter()), known);
    let per_preset: Vec<String> = input
        .presets
        .iter()
        .map(|(preset, _)| {
            link(
                &format!("`{preset}`"),
                toc.find(Some(&format!("Preset `{preset}`")), "Claims (spec §6)"),
            )
        })
        .collect();
    let _ = writeln!(
        md,
        "- **Claims** (spec §6): {}: {}",
        claims.words(true),
        if per_preset.is_empty() {
            "none run".to_string()
        } else {
            per_preset.join(", ")
        }
    );

    let listed: Vec<String> = all
        .iter()
        .filter_map(|f| match Status::of(f, known) {
            Status::Known(k) | Status::ListedButHolds(k) if f.enforced => Some((f, k)),
            _ => None,
        })
        .map(|(f, k)| {
            let place = f.controller.map_or_else(String::new, |c| format!("/{c}"));
            link(
                &format!("`{}` ({}{place})", k.claim, k.preset),
                anchor_of(toc, f),
            )
        })
        .collect();
    let _ = writeln!(
        md,
        "- **Known deviations**: {} listed in the scenario; enforced findings they cover: {}",
        known.len(),
        if listed.is_empty() {
            "none".to_string()
        } else {
            listed.join(", ")
        }
    );

    let agreement = Tally::of(
        all.iter()
            .copied()
            .filter(|f| f.id.starts_with("agreement.")),
        known,
    );
    let _ = writeln!(
        md,
        "- **Agreement** (f32 vs fixed point, golden traces): {} checks, {}: {}",
        agreement.total(),
        agreement.words(true),
        link("Agreement checks", toc.find(None, "Agreement checks"))
    );

    let faults: Vec<&Finding> = all
        .iter()
        .copied()
        .filter(|f| f.id.starts_with("fault."))
        .collect();
    let enforced = Tally::of(faults.iter().copied().filter(|f| f.enforced), known);
    let baselines = Tally::of(faults.iter().copied().filter(|f| !f.enforced), known);
    let _ = writeln!(
        md,
        "- **Faults**: `smc_ndo` (enforced): {} cases, {}; baselines (reported only): {} \
         runs, {}: {}",
        enforced.total(),
        enforced.words(true),
        baselines.total(),
        baselines.words(false),
        link("Faults", toc.find(None, "Faults"))
    );

    let soak: Vec<&Finding> = all
        .iter()
        .copied()
        .filter(|f| f.id.starts_with("soak."))
        .collect();
    let mut controllers: Vec<Controller> = soak.iter().filter_map(|f| f.controller).collect();
    controllers.dedup();
    let runs: Vec<String> = controllers
        .iter()
        .map(|&c| {
            let s = Status::worst(
                soak.iter()
                    .filter(|f| f.controller == Some(c))
                    .map(|f| Status::of(f, known)),
            );
            let words = match s {
                Status::Holds => "passes".to_string(),
                Status::Fails => "**fails**".to_string(),
                other => other.text(),
            };
            format!("`{c}` {words}")
        })
        .collect();
    let _ = writeln!(
        md,
        "- **Soak**: {}: {}",
        if runs.is_empty() {
            "not run".to_string()
        } else {
            runs.join("; ")
        },
        link("Soak", toc.find(None, "Soak"))
    );

    let _ = writeln!(
        md,
        "- **Budget**: {}: {}",
        input.budget.unwrap_or("not measured by this run"),
        link("Cycle-time budget", toc.find(None, "Cycle-time budget"))
    );

    let owned: Vec<Finding> = all.iter().map(|f| (*f).clone()).collect();
    let u = unexpected(&owned, known);
    let _ = writeln!(
        md,
        "- **`--check`**: {}",
        if u.is_empty() {
            "would pass: every enforced finding holds or fails as listed".to_string()
        } else {
            format!(
                "**would fail on {}** (listed in findings.json, `unexpected`)",
                plural(u.len(), "finding")
            )
        }
    );
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_summary_lists_every_criterion_with_its_value_and_verdict_first() {
        let findings = [
            Finding::new("criterion.tracks", "tracks: smc_ndo dev_max ≤ 0.02", true)
                .on("bot")
                .of(Controller::SmcNdo)
                .with_detail("0.0042 (dev_max ≤ 0.02)"),
            Finding::new(
                "criterion.rarely_saturated",
                "rarely_saturated: smc_ndo sat_frac ≤ 0.001",
                false,
            )
            .on("bot")
            .of(Controller::SmcNdo)
            .with_detail("0.31 (sat_frac ≤ 0.001)"),
        ];
        let input = SummaryInput {
            presets: &[],
            findings: &findings,
            known: &[],
            budget: None,
        };
        let md = summary_markdown(&input, &Toc::of(""));
        let lines: Vec<&str> = md.lines().collect();
        assert_eq!(lines[0], "- **Criteria** (`[[criteria]]`):", "{md}");
        assert!(
            lines[1].contains("tracks: smc_ndo dev_max ≤ 0.02 on `bot`/`smc_ndo`")
                && lines[1].contains("0.0042")
                && lines[1].contains("holds"),
            "{md}"
        );
        assert!(
            lines[2].contains("rarely_saturated")
                && lines[2].contains("0.31")
                && lines[2].contains("**fails**"),
            "{md}"
        );
    }

    #[test]
    fn the_summary_names_known_deviations_and_counts_unlisted_failures() {
        let known = [KnownDeviation {
            preset: "p".into(),
            claim: "soak.deviation_max".into(),
            reason: "one window's extreme".into(),
        }];
        let claims = [
            Finding::new("a", "A", true).on("p"),
            Finding::new("b", "B", false).on("p"),
        ];
        let soak = [Finding::new("soak.deviation_max", "deviation max", false)
            .on("p")
            .of(Controller::SmcNdo)];
        let presets = [("p", &claims[..])];
        let input = SummaryInput {
            presets: &presets,
            findings: &soak,
            known: &known,
            budget: Some("250 µs per control step"),
        };
        let toc = Toc::of("## Preset `p`\n### Claims (spec §6)\n## Soak\n");
        let md = summary_markdown(&input, &toc);
        assert!(
            md.contains("- **Claims** (spec §6): 1 hold, **1 fail**: [`p`](#claims-spec-6)"),
            "{md}"
        );
        assert!(
            md.contains("`smc_ndo` known deviation: soak.deviation_max: [Soak](#soak)"),
            "{md}"
        );
        assert!(
            md.contains("250 µs per control step: Cycle-time budget"),
            "{md}"
        );
        assert!(md.contains("**would fail on 1 finding**"), "{md}");
        assert_eq!(md.lines().count(), 7, "one line each: {md}");
    }
}
