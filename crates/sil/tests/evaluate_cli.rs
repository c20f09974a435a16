//! `ndo-smc-sil evaluate` and `merge` of its parts as a user runs them.

mod common;

use common::{ok, s, scratch, sil};

/// One tuning and two held-out members, 5.1 s runs.
const SMALL: &str = "presets = [\"paper-table\"]\n[tune]\ntuning_members = 1\n\
                     held_out_members = 2\nduration_s = 5.1\n";

#[test]
fn two_shards_of_the_held_out_set_merged_by_the_binary_write_the_whole_evaluation() {
    let dir = scratch("evaluate-cli");
    let scenario = dir.join("small.toml");
    std::fs::write(&scenario, SMALL).unwrap();
    let gains = dir.join("gains.toml");
    std::fs::write(&gains, "[smc]\nlambda = 20.0\nswitching_gain = 10.0\n").unwrap();
    let common = [
        "evaluate",
        "--scenario",
        s(&scenario),
        "--controller",
        "smc",
        "--gains",
        s(&gains),
    ];
    let whole = dir.join("whole");
    let out = sil(&[&common[..], &["--out", s(&whole)]].concat());
    ok(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("held-out: 2 members, mean dev_rms"),
        "{stdout}"
    );

    let parts = dir.join("parts");
    for shard in ["1/2", "0/2"] {
        ok(&sil(&[
            &common[..],
            &["--shard", shard, "--out", s(&parts)],
        ]
        .concat()));
    }
    let merged = dir.join("merged");
    let out = sil(&[
        "merge",
        s(&parts.join("evaluation-part-1-of-2.json")),
        s(&parts.join("evaluation-part-0-of-2.json")),
        "--out",
        s(&merged),
    ]);
    ok(&out);
    for name in ["evaluation.json", "evaluation.md"] {
        let a = std::fs::read(whole.join(name)).unwrap();
        assert!(a == std::fs::read(merged.join(name)).unwrap(), "{name}");
    }
    let md = std::fs::read_to_string(merged.join("evaluation.md")).unwrap();
    assert!(md.contains("lambda = 20.0"), "{md}");

    // A gains file with a misspelt key: exit 1, the key and the file named.
    std::fs::write(&gains, "[smc]\nlamda = 20.0\n").unwrap();
    let out = sil(&[&common[..], &["--out", s(&dir.join("bad"))]].concat());
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("ndo-smc-sil evaluate: error:")
            && err.contains("gains.toml")
            && err.contains("lamda"),
        "{err}"
    );
}
