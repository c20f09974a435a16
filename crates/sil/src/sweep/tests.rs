//! A small sweep, whole and as shards merged: the same bytes.

use super::*;
use crate::batch::testing::{assert_same_bytes, read};
use crate::batch::{Part, read_part};
use crate::test_util::scratch_dir;

/// Two controllers on the lighter preset, 6 s runs (the metrics window starts at 5 s).
const SMALL: &str = r#"
presets = ["paper-table"]
controllers = ["smc", "smc_ndo"]
[run]
duration_s = 5.1
[studies]
"#;

fn small_plan(file: &Path) -> Plan {
    std::fs::write(file, SMALL).unwrap();
    prepare(Some(file), &[], &[]).unwrap()
}

#[test]
fn three_shards_merged_in_any_order_write_the_bytes_of_the_whole_sweep() {
    let dir = scratch_dir("sweep-shards");
    let plan = small_plan(&dir.join("small.toml"));
    let runs = 6;
    let whole = run(&plan, runs, None, &dir.join("whole")).unwrap();
    assert_eq!(whole.summary.len(), 2);
    assert!(whole.summary.iter().all(|s| s.runs == runs));

    let parts_dir = dir.join("parts");
    let mut parts = Vec::new();
    for i in [2, 0, 1] {
        let w = run(&plan, runs, Some(Shard::new(i, 3).unwrap()), &parts_dir).unwrap();
        assert_eq!(w.items.len(), 2, "shard {i}");
        parts.push(w.files[0].clone());
    }
    assert!(parts[0].ends_with("sweep-part-2-of-3.json"), "{parts:?}");
    parts.swap(0, 2); // 1, 0, 2
    let merged = merge(&parts, &dir.join("merged")).unwrap();
    assert_eq!(merged.summary, whole.summary);
    assert_same_bytes(
        &dir.join("whole"),
        &dir.join("merged"),
        &["sweep.json", "sweep.md"],
    );
    let json: serde_json::Value =
        serde_json::from_slice(&read(&dir.join("merged"), "sweep.json")).unwrap();
    assert_eq!(json["runs"].as_array().unwrap().len(), runs);
    assert_eq!(json["runs"][5]["index"], 5);
    assert!(json["runs"][5]["result"]["scores"][1]["metrics"]["dev_max"].is_f64());
}

#[test]
fn the_full_run_s_sweep_is_the_same_code_path() {
    // `studies::sweep` (the full run's study 3) gives the summary `sweep` writes.
    let dir = scratch_dir("sweep-full");
    let plan = small_plan(&dir.join("small.toml"));
    let section = plan.scenario.studies.unwrap().sweep;
    let (draws, summaries) = studies::sweep(&plan, &section, 3, &MetricsConfig::default()).unwrap();
    let w = run(&plan, 3, None, &dir).unwrap();
    assert_eq!(draws.len(), 3);
    assert_eq!(summaries, w.summary);
}

#[test]
fn more_shards_than_runs_gives_empty_parts_that_merge() {
    let dir = scratch_dir("sweep-empty-shards");
    let plan = small_plan(&dir.join("small.toml"));
    let parts: Vec<PathBuf> = (0..4)
        .map(|i| {
            run(&plan, 2, Some(Shard::new(i, 4).unwrap()), &dir)
                .unwrap()
                .files[0]
                .clone()
        })
        .collect();
    let empty = parts
        .iter()
        .filter(|p| {
            let part: Part<SweepHeader, SweepRun> = read_part(p, PART_KIND).unwrap();
            part.items.is_empty()
        })
        .count();
    assert_eq!(empty, 2);
    let w = merge(&parts, &dir.join("merged")).unwrap();
    assert_eq!(w.total, 2);
    assert!(w.summary.iter().all(|s| s.runs == 2));
}

#[test]
fn the_fingerprint_follows_the_scenario_the_selection_and_the_run_count() {
    let dir = scratch_dir("sweep-fingerprint");
    let plan = small_plan(&dir.join("small.toml"));
    let base = fingerprint(&plan, 6).unwrap();
    // The same scenario with a comment and another file name: the same batch.
    let other = dir.join("other.toml");
    std::fs::write(&other, format!("# a comment\n{SMALL}")).unwrap();
    assert_eq!(
        fingerprint(&prepare(Some(&other), &[], &[]).unwrap(), 6).unwrap(),
        base
    );
    assert_ne!(fingerprint(&plan, 7).unwrap(), base);
    let one = prepare(Some(&dir.join("small.toml")), &[], &[Controller::Smc]).unwrap();
    assert_ne!(fingerprint(&one, 6).unwrap(), base);
    std::fs::write(&other, format!("{SMALL}[studies.sweep]\nseed = 7\n")).unwrap();
    assert_ne!(
        fingerprint(&prepare(Some(&other), &[], &[]).unwrap(), 6).unwrap(),
        base
    );
}

#[test]
fn a_scenario_without_studies_is_refused_by_name() {
    let dir = scratch_dir("sweep-no-studies");
    let file = dir.join("bare.toml");
    std::fs::write(
        &file,
        "presets = [\"paper-table\"]\ncontrollers = [\"smc\"]\n",
    )
    .unwrap();
    let e = prepare(Some(&file), &[], &[]).unwrap_err().to_string();
    assert!(e.contains("studies") && e.contains("bare.toml"), "{e}");
}
