//! The binary, as a user runs it.

use std::process::Command;

fn sil(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_ndo-smc-sil"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn a_bad_scenario_is_rejected_with_path_and_line_before_anything_runs() {
    let dir = std::env::temp_dir().join(format!("ndo-smc-sil-cli-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("bad.toml");
    std::fs::write(
        &file,
        "presets = [\"paper-figures\"]\n\n[smc]\nlambda = -1.0\n",
    )
    .unwrap();
    let out_dir = dir.join("out");
    let out = sil(&[
        "--scenario",
        file.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("smc.lambda (line 4): must not be negative"),
        "{err}"
    );
    assert!(!out_dir.exists(), "nothing written");
}

#[test]
fn bad_arguments_fail_with_usage() {
    let out = sil(&["--controller", "lqr"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("invalid value 'lqr'"), "{err}");
}

#[test]
fn help_lists_every_option() {
    let out = sil(&["--help"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for opt in [
        "--out",
        "--check",
        "--bless",
        "--scenario",
        "--controller",
        "--preset",
        "--runs",
        "--no-studies",
    ] {
        assert!(text.contains(opt), "help lacks {opt}");
    }
}
