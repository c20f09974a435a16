//! `cargo xtask sil [args…]`: the software-in-the-loop job, i.e. the SIL harness
//! `ndo-smc-sil` built in release (it simulates 10 × 40 s) and run with `args`,
//! `--help` included, so that asking for help never costs a build in a second
//! profile. The harness's exit status is xtask's.
//!
//! The harness is built first in its own cargo call, so that a first build (minutes)
//! shows cargo's progress while a warm one prints nothing; it then runs through
//! `cargo run --quiet`, which finds it fresh and says nothing either.

use crate::plan::Step;
use crate::run;
use std::io::{self, BufRead, BufReader, IsTerminal, Write};
use std::path::PathBuf;
use std::process::{Command, Stdio};

/// The release build of the harness.
const BUILD: [&str; 4] = ["build", "--release", "--package", "ndo-smc-sil"];
/// Runs the release harness with the arguments that follow.
const RUN: [&str; 6] = [
    "run",
    "--quiet",
    "--release",
    "--package",
    "ndo-smc-sil",
    "--",
];

/// `cargo xtask sil`'s arguments: all of them go to the harness.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Arguments of ndo-smc-sil (`cargo xtask sil --help` lists them)
    #[arg(
        trailing_var_arg = true,
        allow_hyphen_values = true,
        value_name = "ARGS"
    )]
    pub harness: Vec<String>,
}

/// Builds the release harness, then runs it with `args`.
pub fn run(args: &Args) -> u8 {
    let status = build_release();
    if status != 0 {
        return status;
    }
    run::status(
        Command::new("cargo")
            .args(RUN)
            .args(&args.harness)
            .current_dir(run::repo_root()),
    )
}

/// The SIL job's steps of `cargo xtask test`: the release build (its own step, so
/// its progress shows), then `--check`.
pub fn check_steps() -> Vec<Step> {
    let mut run_check = RUN.to_vec();
    run_check.push("--check");
    vec![
        Step::new("SIL harness (release build)", "cargo", &BUILD),
        Step::new("software-in-the-loop run, --check", "cargo", &run_check),
    ]
}

/// The second shipped scenario, `scenarios/course.toml`, judged by its own criteria.
pub fn course_step() -> Step {
    let mut course = RUN.to_vec();
    course.extend([
        "--scenario",
        "scenarios/course.toml",
        "--out",
        "target/sil-course",
        "--check",
    ]);
    Step::new(
        "the figure-eight course across all three terrains, its own criteria, --check",
        "cargo",
        &course,
    )
}

/// Said before the build's first message when there is no harness yet.
const FIRST_BUILD: &str = "xtask sil: first release build of the SIL harness; this takes minutes";

/// Where the default target directory keeps the release harness (only for
/// [`FIRST_BUILD`]: with a target directory set in a cargo config instead, any
/// rebuild is announced as the first).
fn release_binary() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| run::repo_root().join("target"))
        .join("release/ndo-smc-sil")
}

/// `cargo build --release -p ndo-smc-sil`, its messages shown as they come except
/// a lone `Finished` line (nothing was compiled, so nothing to say), and announced
/// when it is the first.
fn build_release() -> u8 {
    let mut cargo = Command::new("cargo");
    cargo
        .args(BUILD)
        .current_dir(run::repo_root())
        .stderr(Stdio::piped());
    // Piped, cargo would drop its colours.
    if io::stderr().is_terminal() && std::env::var_os("CARGO_TERM_COLOR").is_none() {
        cargo.arg("--color=always");
    }
    let mut child = match cargo.spawn() {
        Ok(child) => child,
        Err(e) => {
            eprintln!("xtask sil: could not start cargo: {e}");
            return run::NOT_STARTED;
        }
    };
    if let Some(messages) = child.stderr.take() {
        // A closed terminal is no reason to stop; the build's status still counts.
        let notice = (!release_binary().exists()).then_some(FIRST_BUILD);
        let _ = forward_unless_fresh(BufReader::new(messages), &mut io::stderr(), notice);
    }
    match child.wait() {
        Ok(status) => run::exit_code(status),
        Err(e) => {
            eprintln!("xtask sil: cargo did not finish: {e}");
            1
        }
    }
}

/// Copies cargo's messages from `input` to `out` line by line, leaving out a
/// `Finished` line that comes first: a build that had nothing to do. Anything else
/// is preceded by `notice`, if given. Reads `input` to its end even when `out`
/// fails, since a closed pipe would stop the build.
fn forward_unless_fresh(
    input: impl BufRead,
    out: &mut impl Write,
    notice: Option<&str>,
) -> io::Result<()> {
    let mut first = true;
    let mut written = Ok(());
    for line in input.split(b'\n') {
        let line = line?;
        if first && is_finished(&line) {
            continue;
        }
        if written.is_ok() {
            written = write_line(out, notice.filter(|_| first), &line);
        }
        first = false;
    }
    written
}

/// `line` and a newline, after `before` on a line of its own if given.
fn write_line(out: &mut impl Write, before: Option<&str>, line: &[u8]) -> io::Result<()> {
    if let Some(before) = before {
        writeln!(out, "{before}")?;
    }
    out.write_all(line)?;
    out.write_all(b"\n")?;
    out.flush()
}

/// Whether a cargo message is its `Finished` line, with or without colours.
fn is_finished(line: &[u8]) -> bool {
    let text = String::from_utf8_lossy(line);
    let mut plain = String::new();
    let mut chars = text.chars();
    while let Some(c) = chars.next() {
        if c == '\x1b' {
            // An SGR sequence, `ESC [ … m`.
            chars.by_ref().find(|c| *c == 'm');
        } else {
            plain.push(c);
        }
    }
    plain.trim_start().starts_with("Finished ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn forwarded(messages: &str) -> String {
        let mut out = Vec::new();
        forward_unless_fresh(messages.as_bytes(), &mut out, None).unwrap();
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn a_fresh_build_says_nothing() {
        let finished =
            "    Finished `release` profile [optimized + debuginfo] target(s) in 0.12s\n";
        assert_eq!(forwarded(finished), "");
        let coloured =
            "\x1b[1m\x1b[92m    Finished\x1b[0m `release` profile [optimized] target(s) in 0.1s\n";
        assert_eq!(forwarded(coloured), "");
    }

    #[test]
    fn a_build_that_compiles_shows_everything() {
        let messages = "   Compiling ndo-smc-sil v0.1.0\n    Finished `release` profile in 61s\n";
        assert_eq!(forwarded(messages), messages);
        let warning = "warning: unused variable\n    Finished `release` profile in 0.1s\n";
        assert_eq!(forwarded(warning), warning);
    }

    #[test]
    fn the_first_build_is_announced_before_cargo_speaks() {
        let announce = |messages: &str| {
            let mut out = Vec::new();
            forward_unless_fresh(messages.as_bytes(), &mut out, Some("first")).unwrap();
            String::from_utf8(out).unwrap()
        };
        assert_eq!(announce("    Finished in 0.1s\n"), "");
        assert_eq!(
            announce("   Compiling a\n    Finished in 9s\n"),
            "first\n   Compiling a\n    Finished in 9s\n"
        );
    }

    #[test]
    fn cargo_is_read_to_the_end_when_the_terminal_is_gone() {
        struct Closed;
        impl Write for Closed {
            fn write(&mut self, _: &[u8]) -> io::Result<usize> {
                Err(io::ErrorKind::BrokenPipe.into())
            }
            fn flush(&mut self) -> io::Result<()> {
                Ok(())
            }
        }
        let messages = "   Compiling a\n   Compiling b\n    Finished in 1s\n";
        let mut input = io::Cursor::new(messages.as_bytes());
        assert!(forward_unless_fresh(&mut input, &mut Closed, None).is_err());
        assert_eq!(input.position() as usize, messages.len());
    }
}
