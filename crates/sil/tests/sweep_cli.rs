//! `ndo-smc-sil sweep` and `merge` as a user runs them.

mod common;

use common::{s, scratch, sil};

const SMALL: &str = "presets = [\"paper-table\"]\ncontrollers = [\"smc_ndo\"]\n\
                     [run]\nduration_s = 5.1\n[studies]\n";

#[test]
fn two_shards_merged_by_the_binary_write_the_whole_sweep_s_files() {
    let dir = scratch("sweep-cli");
    let scenario = dir.join("small.toml");
    std::fs::write(&scenario, SMALL).unwrap();
    let common = ["sweep", "--scenario", s(&scenario), "--runs", "3"];
    let whole = dir.join("whole");
    let out = sil(&[&common[..], &["--out", s(&whole)]].concat());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("smc_ndo: dev_max median"), "{stdout}");

    let parts = dir.join("parts");
    for shard in ["1/2", "0/2"] {
        let out = sil(&[&common[..], &["--shard", shard, "--out", s(&parts)]].concat());
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let merged = dir.join("merged");
    let out = sil(&[
        "merge",
        s(&parts.join("sweep-part-1-of-2.json")),
        s(&parts.join("sweep-part-0-of-2.json")),
        "--out",
        s(&merged),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for name in ["sweep.json", "sweep.md"] {
        let a = std::fs::read(whole.join(name)).unwrap();
        assert!(a == std::fs::read(merged.join(name)).unwrap(), "{name}");
    }

    // One part alone: exit 1, the missing shard named; nothing written.
    let lonely = dir.join("lonely");
    let out = sil(&[
        "merge",
        s(&parts.join("sweep-part-0-of-2.json")),
        "--out",
        s(&lonely),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("ndo-smc-sil merge: error: 2 of 3 items are missing (items 1..3")
            && err.contains("1/2 missing"),
        "{err}"
    );
    assert!(!lonely.exists());
}

#[test]
fn a_bad_shard_exits_with_usage_naming_it() {
    let out = sil(&["sweep", "--shard", "5/4"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--shard") && err.contains("below the count 4"),
        "{err}"
    );
}
