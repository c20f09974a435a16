//! `report.md`, `metrics.json`, `findings.json` and the terminal headline table.

use super::anchor::Toc;
use super::status::Status;
use super::summary::{SummaryInput, summary_markdown};
use super::table::cell as cell_text;
use crate::controller::Controller;
use crate::format::sig;
use crate::scenario::KnownDeviation;
use crate::verdict::finding::{Finding, unexpected};
use crate::verdict::metrics::{ControllerMetrics, Metrics};
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::PathBuf;

/// Everything reported for one robot preset.
#[derive(Debug, Clone, PartialEq)]
pub struct PresetReport {
    /// Preset name (`paper-figures`, `paper-table`).
    pub preset: String,
    /// Metrics per controller that ran.
    pub metrics: ControllerMetrics,
    /// The claims of spec §6 on these metrics.
    pub claims: Vec<Finding>,
    /// Figures, as paths relative to the report's directory.
    pub figures: Vec<(String, PathBuf)>,
}

/// The whole report. Sections that were not produced (a caller that only scores
/// recorded traces) are `None` and render as a visible placeholder.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Report {
    /// One entry per preset, in run order.
    pub presets: Vec<PresetReport>,
    /// Agreement checks (f32 vs fixed point, golden traces, scheduling), as Markdown.
    pub agreement: Option<String>,
    /// Studies (measurement noise, equal tracking accuracy, robustness sweep), as Markdown.
    pub studies: Option<String>,
    /// Fault cases (one row per case × controller), as Markdown.
    pub faults: Option<String>,
    /// The soak run, as Markdown.
    pub soak: Option<String>,
    /// Cycle-time budget (host step timing, Cortex-M counts), as Markdown.
    pub cycle_budget: Option<String>,
    /// The budget in one line, for the Summary (Markdown, no line break).
    pub budget_summary: Option<String>,
    /// Where the run's wall time went, as Markdown.
    pub run_time: Option<String>,
    /// Findings the scenario expects to fail, with the reasons (shown under the claims).
    pub known_deviations: Vec<KnownDeviation>,
    /// Every finding beyond the presets' claims (agreement, faults, soak).
    pub findings: Vec<Finding>,
}

impl Report {
    /// Every finding of the report: the presets' claims, then the others.
    pub fn all_findings(&self) -> impl Iterator<Item = &Finding> {
        self.presets
            .iter()
            .flat_map(|p| &p.claims)
            .chain(&self.findings)
    }
}

/// Text shown for a section that nothing has filled yet.
pub const PLACEHOLDER: &str = "_Not produced by this run._";

/// A metric column of the Markdown table: header with display unit, value in that unit.
struct Column {
    header: &'static str,
    value: fn(&Metrics) -> Option<f64>,
}

const COLUMNS: [Column; 15] = [
    Column {
        header: "dev_rms [mm]",
        value: |m| Some(m.dev_rms * 1e3),
    },
    Column {
        header: "dev_max [mm]",
        value: |m| Some(m.dev_max * 1e3),
    },
    Column {
        header: "dev_max_all [mm]",
        value: |m| Some(m.dev_max_all * 1e3),
    },
    Column {
        header: "iae_ex [m s]",
        value: |m| Some(m.iae_ex),
    },
    Column {
        header: "iae_ey [m s]",
        value: |m| Some(m.iae_ey),
    },
    Column {
        header: "iae_eth [rad s]",
        value: |m| Some(m.iae_eth),
    },
    Column {
        header: "tv_u [N m/s]",
        value: |m| Some(m.tv_u),
    },
    Column {
        header: "hf_u [N m]",
        value: |m| Some(m.hf_u),
    },
    Column {
        header: "s_rms [rad/s]",
        value: |m| Some(m.s_rms),
    },
    Column {
        header: "t_conv [s]",
        value: |m| m.t_conv,
    },
    Column {
        header: "ndo_rms [rad/s²]",
        value: |m| m.ndo_rms,
    },
    Column {
        header: "d_rms [rad/s²]",
        value: |m| Some(m.d_rms),
    },
    Column {
        header: "d_peak [rad/s²]",
        value: |m| Some(m.d_peak),
    },
    Column {
        header: "energy_u2 [N² m² s]",
        value: |m| Some(m.energy_u2),
    },
    Column {
        header: "sat_frac",
        value: |m| Some(m.sat_frac),
    },
];

fn cell(v: Option<f64>) -> String {
    v.map_or_else(|| "—".to_string(), sig)
}

/// Renders `report.md`: the title, the Summary (linking to the sections), the body.
pub fn render_markdown(r: &Report) -> String {
    const TITLE: &str = "# SIL report: SMC-NDO wheel-velocity control on mixed terrain\n\n";
    const SUMMARY: &str = "## Summary\n\n";
    let body = render_body(r);
    let toc = Toc::of(&format!("{TITLE}{SUMMARY}{body}"));
    let presets: Vec<(&str, &[Finding])> = r
        .presets
        .iter()
        .map(|p| (p.preset.as_str(), p.claims.as_slice()))
        .collect();
    let input = SummaryInput {
        presets: &presets,
        findings: &r.findings,
        known: &r.known_deviations,
        budget: r.budget_summary.as_deref(),
    };
    format!("{TITLE}{SUMMARY}{}\n{body}", summary_markdown(&input, &toc))
}

/// Everything of report.md below the Summary.
fn render_body(r: &Report) -> String {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "Metrics as defined in `docs/sil.md` (spec §5): window t ≥ 5 s unless the name says \
         otherwise; — marks a metric that does not apply (`ndo_rms` without an observer) or \
         never occurred (`t_conv` when |s| never stays within Φ for 1 s).\n"
    );
    for p in &r.presets {
        let _ = writeln!(md, "## Preset `{}`\n", p.preset);
        let _ = writeln!(md, "### Metrics\n");
        let mut head = String::from("| controller |");
        let mut rule = String::from("|---|");
        for c in &COLUMNS {
            let _ = write!(head, " {} |", c.header);
            rule.push_str("---:|");
        }
        let _ = writeln!(md, "{head}\n{rule}");
        for (ctrl, m) in &p.metrics {
            let mut row = format!("| `{ctrl}` |");
            for c in &COLUMNS {
                let _ = write!(row, " {} |", cell((c.value)(m)));
            }
            let _ = writeln!(md, "{row}");
        }
        let _ = writeln!(md, "\n### Claims (spec §6)\n");
        let _ = writeln!(md, "| claim | verdict | numbers |\n|---|---|---|");
        let known: Vec<&KnownDeviation> = r
            .known_deviations
            .iter()
            .filter(|k| k.preset == p.preset)
            .collect();
        for c in &p.claims {
            let _ = writeln!(
                md,
                "| {} | {} | {} |",
                cell_text(&c.statement),
                Status::of(c, &r.known_deviations).markdown(),
                cell_text(&c.detail)
            );
        }
        for k in &known {
            let _ = writeln!(md, "\n**Known deviation** `{}`: {}", k.claim, k.reason);
        }
        if !p.figures.is_empty() {
            let _ = writeln!(md, "\n### Figures\n");
            for (caption, path) in &p.figures {
                let _ = writeln!(md, "![{caption}]({})\n", path.display());
            }
        }
        md.push('\n');
    }
    for (title, body) in [
        ("Agreement checks", &r.agreement),
        ("Studies", &r.studies),
        ("Faults", &r.faults),
        ("Soak", &r.soak),
        ("Cycle-time budget", &r.cycle_budget),
        ("Run time", &r.run_time),
    ] {
        let _ = writeln!(
            md,
            "## {title}\n\n{}\n",
            body.as_deref().unwrap_or(PLACEHOLDER)
        );
    }
    md
}

/// `metrics.json`: `{ "<preset>": { "<controller>": { "<metric>": number, … } } }`.
pub fn metrics_json(r: &Report) -> Result<String, serde_json::Error> {
    let all: BTreeMap<&str, &ControllerMetrics> = r
        .presets
        .iter()
        .map(|p| (p.preset.as_str(), &p.metrics))
        .collect();
    serde_json::to_string_pretty(&all)
}

/// `findings.json`: every finding with its verdict, whether the scenario lists it as a
/// known deviation, and the lines `--check` fails on.
pub fn findings_json(r: &Report) -> Result<String, serde_json::Error> {
    let findings: Vec<serde_json::Value> = r
        .all_findings()
        .map(|f| {
            let mut v = serde_json::to_value(f).unwrap_or_default();
            if let Some(o) = v.as_object_mut() {
                o.insert(
                    "known_deviation".into(),
                    f.known(&r.known_deviations).is_some().into(),
                );
            }
            v
        })
        .collect();
    let all: Vec<Finding> = r.all_findings().cloned().collect();
    serde_json::to_string_pretty(&serde_json::json!({
        "findings": findings,
        "unexpected": unexpected(&all, &r.known_deviations),
    }))
}

/// The compact terminal table: preset × controller with the headline metrics.
pub fn headline_table(r: &Report) -> String {
    let head = [
        "preset",
        "controller",
        "dev_rms mm",
        "dev_max mm",
        "t_conv s",
        "tv_u N m/s",
        "hf_u N m",
        "ndo_rms",
        "sat_frac %",
    ];
    let mut rows: Vec<[String; 9]> = vec![head.map(str::to_string)];
    for p in &r.presets {
        for (c, m) in &p.metrics {
            rows.push([
                p.preset.clone(),
                Controller::name(*c).to_string(),
                sig(m.dev_rms * 1e3),
                sig(m.dev_max * 1e3),
                cell(m.t_conv),
                sig(m.tv_u),
                sig(m.hf_u),
                cell(m.ndo_rms),
                sig(m.sat_frac * 100.0),
            ]);
        }
    }
    let mut width = [0usize; 9];
    for row in &rows {
        for (w, c) in width.iter_mut().zip(row) {
            *w = (*w).max(c.chars().count());
        }
    }
    let mut out = String::new();
    for (i, row) in rows.iter().enumerate() {
        let line: Vec<String> = row
            .iter()
            .zip(width)
            .enumerate()
            .map(|(j, (c, w))| {
                let pad = w - c.chars().count();
                // Text columns left-aligned, numbers right-aligned.
                if j < 2 {
                    format!("{c}{}", " ".repeat(pad))
                } else {
                    format!("{}{c}", " ".repeat(pad))
                }
            })
            .collect();
        let _ = writeln!(out, "{}", line.join("  ").trim_end());
        if i == 0 {
            let total = width.iter().sum::<usize>() + 2 * (width.len() - 1);
            let _ = writeln!(out, "{}", "-".repeat(total));
        }
    }
    out
}

#[cfg(test)]
mod tests;
