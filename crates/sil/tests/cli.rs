//! The binary, as a user runs it.

use std::process::Command;

fn sil(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_ndo-smc-sil"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn without_the_closed_loop_it_says_so_and_fails() {
    let out = sil(&["--out", "unused-dir", "--no-studies"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("closed loop not wired yet"), "{err}");
    assert!(
        !std::path::Path::new("unused-dir").exists(),
        "nothing written"
    );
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
