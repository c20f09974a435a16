//! Running one program: where it runs from, and its exit status as xtask's own.
//!
//! Every command returns an exit status (`u8`, 0 for success) instead of a bare
//! failure flag, so that a program's own status reaches the caller unchanged: a
//! usage error of the SIL harness (2) stays 2.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};

/// Exit status of a program that could not be started.
pub const NOT_STARTED: u8 = 1;

/// The repository root: the parent of this crate's manifest directory.
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

/// Runs `command` to completion with the terminal attached and returns its exit status.
pub fn status(command: &mut Command) -> u8 {
    match command.status() {
        Ok(status) => exit_code(status),
        Err(e) => {
            eprintln!(
                "xtask: could not start `{}`: {e}",
                command.get_program().to_string_lossy()
            );
            NOT_STARTED
        }
    }
}

/// Whether `program args…` starts and succeeds, its output discarded: a probe for
/// installed tools.
pub fn succeeds(program: &str, args: &[&str]) -> bool {
    Command::new(program)
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// xtask's exit status for a finished program: the program's own, or 128 + the
/// signal that ended it (the shell's convention), never 0 for a failure.
pub fn exit_code(status: ExitStatus) -> u8 {
    if status.success() {
        return 0;
    }
    let code = status.code().or_else(|| signal(status).map(|s| 128 + s));
    code.and_then(|c| u8::try_from(c).ok())
        .filter(|c| *c != 0)
        .unwrap_or(1)
}

#[cfg(unix)]
fn signal(status: ExitStatus) -> Option<i32> {
    std::os::unix::process::ExitStatusExt::signal(&status)
}

#[cfg(not(unix))]
fn signal(_: ExitStatus) -> Option<i32> {
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sh(script: &str) -> u8 {
        status(Command::new("sh").args(["-c", script]))
    }

    #[test]
    fn a_programs_own_exit_status_passes_through() {
        assert_eq!(sh("exit 0"), 0);
        assert_eq!(sh("exit 2"), 2);
        assert_eq!(sh("exit 101"), 101);
    }

    #[test]
    fn a_signal_is_128_plus_its_number_and_a_missing_program_fails() {
        assert_eq!(sh("kill -TERM $$"), 128 + 15);
        assert_eq!(
            status(&mut Command::new("/nonexistent/xtask-probe")),
            NOT_STARTED
        );
        assert!(succeeds("sh", &["-c", "true"]));
        assert!(!succeeds("sh", &["-c", "false"]));
    }
}
