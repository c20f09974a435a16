//! report.md as GitHub renders it: every table row has its header's column count (no
//! cell split by an unescaped `|`), every line that looks like a row is in a table, and
//! every link of the Summary points at a heading of the report.
//!
//! The report is a real one: the reference scenario on both presets with a short soak, a
//! firmware record and a counts file whose texts hold `|`, as the firmware jobs may write.

use clap::Parser;
use ndo_smc_sil::cli::Cli;
use ndo_smc_sil::report::anchor::Anchors;
use pulldown_cmark::{Event, HeadingLevel, Options, Parser as Markdown, Tag, TagEnd};
use std::ops::Range;
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ndo-smc-sil-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A scenario with a short soak (two windows of six laps each, as tests/cli.rs explains),
/// the firmware records and counts read from `dir`.
fn scenario(dir: &Path) -> PathBuf {
    let firmware = dir.join("firmware");
    std::fs::create_dir_all(&firmware).unwrap();
    std::fs::write(
        firmware.join("flood-microbit.json"),
        r#"{"format": 1, "command": "ndo-smc-pil-host flood | tee log", "check": "flood",
            "board": "microbit", "cases": [
            {"name": "junk", "injected": "12 junk bytes | period", "response": "dropped 3 | kept 7",
             "criterion": "|records| identical", "pass": true}]}"#,
    )
    .unwrap();
    let counts = dir.join("counts.json");
    std::fs::write(
        &counts,
        r#"{"format": 1, "unit": "instructions | call", "command": "cargo xtask budget | x",
            "items": {"outer+velocity|smc_ndo": {"what": "step | law", "board": "mps2|an386",
            "controller": "smc_ndo", "probe": "a|b", "calls": 10, "min": 1, "mean": 2.0,
            "max": 3, "budget_max": 4, "goal": 5, "goal_met": true}}}"#,
    )
    .unwrap();
    let file = dir.join("short-soak.toml");
    std::fs::write(
        &file,
        format!(
            "controllers = [\"smc_ndo\", \"smc\", \"pid_fwd\"]\n\
             [soak]\nduration_s = 188.496\nwindow_s = 94.248\ncontrollers = [\"smc_ndo\"]\n\
             [budget]\ncounts_file = {:?}\n[firmware]\nfaults_dir = {:?}\n",
            counts.display().to_string(),
            firmware.display().to_string()
        ),
    )
    .unwrap();
    file
}

/// Unescaped `|` in one source line of a table (a `\\` escapes the next character).
fn pipes(line: &str) -> usize {
    let mut n = 0;
    let mut escaped = false;
    for c in line.chars() {
        if c == '|' && !escaped {
            n += 1;
        }
        escaped = c == '\\' && !escaped;
    }
    n
}

#[test]
fn every_table_is_valid_gfm_and_every_summary_link_resolves() {
    let dir = scratch("report-md");
    let out = dir.join("out");
    let cli = Cli::parse_from([
        "ndo-smc-sil",
        "--no-studies",
        "--scenario",
        scenario(&dir).to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    ndo_smc_sil::run::run(&cli).unwrap();
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();

    let mut tables: Vec<(usize, Range<usize>)> = Vec::new();
    let mut rows: Vec<(usize, Range<usize>)> = Vec::new();
    let mut columns = 0;
    let mut headings: Vec<String> = Vec::new();
    let mut heading: Option<String> = None;
    let mut links: Vec<String> = Vec::new();
    let mut in_summary = false;
    let mut level = HeadingLevel::H1;
    for (event, range) in Markdown::new_ext(&md, Options::ENABLE_TABLES).into_offset_iter() {
        match event {
            Event::Start(Tag::Table(align)) => {
                columns = align.len();
                tables.push((columns, range));
            }
            Event::Start(Tag::TableHead | Tag::TableRow) => rows.push((columns, range)),
            Event::Start(Tag::Heading { level: l, .. }) => {
                level = l;
                heading = Some(String::new());
            }
            Event::Text(t) | Event::Code(t) => {
                if let Some(h) = heading.as_mut() {
                    h.push_str(&t);
                }
            }
            Event::End(TagEnd::Heading(_)) => {
                let h = heading.take().unwrap();
                if level == HeadingLevel::H2 {
                    in_summary = h == "Summary";
                }
                headings.push(h);
            }
            Event::Start(Tag::Link { dest_url, .. }) if in_summary => {
                links.push(dest_url.to_string());
            }
            _ => {}
        }
    }

    assert!(tables.len() >= 10, "{} tables", tables.len());
    for (columns, range) in &rows {
        let line = md[range.clone()].trim_end();
        assert_eq!(
            pipes(line),
            columns + 1,
            "row with {columns} columns split differently: {line}"
        );
    }
    // A line that looks like a row but is not in a table renders as text.
    let mut offset = 0;
    for line in md.split_inclusive('\n') {
        if line.starts_with('|') {
            assert!(
                tables.iter().any(|(_, r)| r.contains(&offset)),
                "not in a table: {line}"
            );
        }
        offset += line.len();
    }
    for f in ["Firmware faults", "Cycle-time budget", "Soak", "Faults"] {
        assert!(headings.iter().any(|h| h.starts_with(f)), "no {f} heading");
    }
    assert!(md.contains("dropped 3 \\| kept 7"), "firmware row escaped");
    assert!(
        md.contains("`outer+velocity\\|smc_ndo`"),
        "counts row escaped"
    );

    let mut anchors = Anchors::default();
    let targets: Vec<String> = headings.iter().map(|h| anchors.next(h)).collect();
    assert!(links.len() >= 6, "summary links: {links:?}");
    for l in &links {
        let anchor = l
            .strip_prefix('#')
            .unwrap_or_else(|| panic!("not local: {l}"));
        assert!(targets.iter().any(|t| t == anchor), "{l} in {targets:?}");
    }
    // The two presets' claims tables are told apart as GitHub numbers them.
    assert!(links.contains(&"#claims-spec-6".to_string()), "{links:?}");
    assert!(links.contains(&"#claims-spec-6-1".to_string()), "{links:?}");
}
