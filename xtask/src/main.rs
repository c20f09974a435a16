//! `cargo xtask`: the project's one entry point for checks and jobs.
//!
//! Kept dependency-free on purpose: it only sequences `cargo`, `rustup` and
//! the project's own binaries, and reports what ran.

mod board;
mod firmware;
mod fuzz;
mod steps;

use std::process::ExitCode;

const USAGE: &str = "\
usage: cargo xtask <command> [args]

commands:
  test            the project's full test suite (what CI runs): toolchain, fmt,
                  clippy, tests, thumb builds of the core, PIL on QEMU and the
                  instruction budget, `sil --check`, the independent
                  cross-check, the board image budget
  sil [args]      run the software-in-the-loop job (args go to ndo-smc-sil;
                  `cargo xtask sil --help` lists them)
  pil             processor-in-the-loop on QEMU: firmware images, trace replay
                  against the host build, instruction counts, panic-freedom link check
  budget          Cortex-M instruction counts of the control steps on QEMU against
                  crates/firmware/budget.toml (writes target/budget/counts.json)
  fw [--control-hz HZ]
                  STM32F405 board firmware: release build, flash/RAM/heap budget
  fuzz [--seconds N] [target...]
                  cargo-fuzz the core's steps and builders and the plant's config
                  parser (nightly, host only; not part of `test`/CI)
  help            this text
";

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let command = args.next();
    let rest: Vec<String> = args.collect();
    match command.as_deref() {
        Some("test") => {
            // QEMU is a system package: install it (or say how) before anything runs.
            if let Err(e) = firmware::ensure_qemu() {
                eprintln!("xtask test: {e}");
                return ExitCode::FAILURE;
            }
            steps::run_plan("test", &steps::test_plan())
        }
        Some("sil") => steps::run_plan("sil", &[steps::sil(&rest)]),
        Some("pil") => firmware::pil(&rest),
        Some("budget") => firmware::budget(&rest),
        Some("fw") => board::fw(&rest),
        Some("fuzz") => fuzz::fuzz(&rest),
        Some("help") | Some("--help") | Some("-h") | None => {
            print!("{USAGE}");
            ExitCode::SUCCESS
        }
        Some(other) => {
            eprintln!("xtask: unknown command `{other}`\n\n{USAGE}");
            ExitCode::from(2)
        }
    }
}
