//! The command-line conventions of the built `xtask` binary: `--help`/`-h` and
//! `--version` exit 0 on stdout, usage errors exit 2 with the usage on stderr. Only
//! arguments that stop before any command runs, so nothing is built here.

use std::process::{Command, Output};

fn xtask(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(args)
        .output()
        .expect("the xtask binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Exits 0 and prints `expected` on stdout, nothing on stderr.
fn answers(args: &[&str], expected: &[&str]) {
    let out = xtask(args);
    let stdout = text(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{args:?}: {}",
        text(&out.stderr)
    );
    for e in expected {
        assert!(stdout.contains(e), "{args:?}: no `{e}` in\n{stdout}");
    }
    assert!(out.stderr.is_empty(), "{args:?}: {}", text(&out.stderr));
}

/// Exits 2 with `expected` and a pointer to `--help` on stderr, nothing on stdout;
/// returns stderr.
fn refuses(args: &[&str], expected: &str) -> String {
    let out = xtask(args);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(
        stderr.contains(expected),
        "{args:?}: no `{expected}` in\n{stderr}"
    );
    assert!(stderr.contains("try '--help'"), "{args:?}: {stderr}");
    assert!(out.stdout.is_empty(), "{args:?}: {}", text(&out.stdout));
    stderr
}

/// [`refuses`], with the command's usage line.
fn refuses_with_usage(args: &[&str], expected: &str, usage: &str) {
    let stderr = refuses(args, expected);
    assert!(
        stderr.contains(usage),
        "{args:?}: no `{usage}` in\n{stderr}"
    );
}

#[test]
fn help_lists_every_command() {
    let commands = ["test", "sil", "pil", "budget", "fw", "fuzz"];
    for flag in ["--help", "-h"] {
        answers(&[flag], &["Usage: cargo xtask <COMMAND>"]);
        answers(&[flag], &commands);
    }
    answers(&["help"], &commands);
}

#[test]
fn every_command_answers_help_with_its_own_usage() {
    for flag in ["--help", "-h"] {
        answers(&["test", flag], &["Usage: cargo xtask test"]);
        answers(&["pil", flag], &["Usage: cargo xtask pil"]);
        answers(&["budget", flag], &["Usage: cargo xtask budget"]);
        answers(
            &["fw", flag],
            &["Usage: cargo xtask fw", "--control-hz <HZ>"],
        );
        answers(
            &["fuzz", flag],
            &["Usage: cargo xtask fuzz", "--seconds <N>"],
        );
    }
    // `sil --help` is the harness's own help; xtask's view of `sil` is here.
    answers(&["help", "sil"], &["Usage: cargo xtask sil [ARGS]..."]);
}

#[test]
fn version() {
    let expected = format!("cargo xtask {}\n", env!("CARGO_PKG_VERSION"));
    for flag in ["--version", "-V"] {
        let out = xtask(&[flag]);
        assert_eq!(out.status.code(), Some(0));
        assert_eq!(text(&out.stdout), expected);
    }
}

#[test]
fn unknown_commands_and_arguments_are_usage_errors() {
    let top = "Usage: cargo xtask <COMMAND>";
    refuses_with_usage(&["frobnicate"], "unrecognized subcommand 'frobnicate'", top);
    refuses_with_usage(&["--frobnicate"], "unexpected argument '--frobnicate'", top);
    let pil = "Usage: cargo xtask pil";
    refuses_with_usage(
        &["pil", "--release"],
        "unexpected argument '--release'",
        pil,
    );
    let budget = "Usage: cargo xtask budget";
    refuses_with_usage(&["budget", "extra"], "unexpected argument 'extra'", budget);
    let test = "Usage: cargo xtask test";
    refuses_with_usage(&["test", "--fast"], "unexpected argument '--fast'", test);
    let fw = "Usage: cargo xtask fw [OPTIONS]";
    refuses_with_usage(
        &["fw", "--frobnicate"],
        "unexpected argument '--frobnicate'",
        fw,
    );
    refuses(
        &["fuzz", "no_such_target"],
        "invalid value 'no_such_target'",
    );
}

#[test]
fn bad_values_name_their_flag() {
    refuses(&["fw", "--control-hz", "20000"], "'--control-hz <HZ>'");
    refuses(&["fw", "--control-hz", "fast"], "'--control-hz <HZ>'");
    // 199 Hz and 1010 Hz build no image: the app rejects the first, the timer the second.
    refuses(
        &["fw", "--control-hz", "199"],
        "200..=10000 Hz in steps of 50",
    );
    refuses(
        &["fw", "--control-hz", "1010"],
        "200..=10000 Hz in steps of 50",
    );
    refuses(&["fw", "--control-hz"], "'--control-hz <HZ>'");
    refuses(&["fuzz", "--seconds", "0"], "'--seconds <N>'");
}

#[test]
fn no_command_prints_the_usage_and_fails() {
    let out = xtask(&[]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("Usage: cargo xtask <COMMAND>"));
}
