//! `cargo xtask`: the project's one entry point for checks and jobs.
//!
//! Kept dependency-free on purpose: it only sequences `cargo`, `rustup` and
//! the project's own binaries, and reports what ran.

mod firmware;
mod steps;

use std::process::ExitCode;

const USAGE: &str = "\
usage: cargo xtask <command> [args]

commands:
  test            the project's full test suite: toolchain, fmt, clippy, tests,
                  thumb builds of the core (what CI runs)
  sil [args]      run the software-in-the-loop job (args go to ndo-smc-sil;
                  `cargo xtask sil --help` lists them)
  pil             processor-in-the-loop on QEMU: firmware images, trace replay
                  against the host build, instruction counts, panic-freedom link check
  help            this text
";

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let command = args.next();
    let rest: Vec<String> = args.collect();
    match command.as_deref() {
        Some("test") => steps::run_plan("test", &steps::test_plan()),
        Some("sil") => steps::run_plan("sil", &[steps::sil(&rest)]),
        Some("pil") => firmware::pil(&rest),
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
