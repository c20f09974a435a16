//! `cargo xtask`: the project's one entry point for checks and jobs. It sequences
//! `cargo`, `rustup`, QEMU and the project's own binaries, and reports what ran.
//!
//! Read bottom up: `run` and `plan` (steps and their summary), the firmware's shared
//! steps, one module per command, `test` (the CI plan), this file (the command line).
//! The layer table is in `docs/design.md` ("Layers"), which the tests below read.

#[cfg(test)]
mod code_map;
#[cfg(test)]
mod layer_table;
#[cfg(test)]
mod layers;

mod budget;
mod docs;
mod firmware;
mod fuzz;
mod fw;
mod pil;
mod plan;
mod preflight;
mod run;
mod sil;
mod test;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// The project's checks and jobs.
#[derive(Parser, Debug)]
#[command(
    name = "cargo xtask",
    bin_name = "cargo xtask",
    version,
    arg_required_else_help = true
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// The full test suite, what CI runs
    ///
    /// Toolchain, fmt, clippy, tests, thumb builds of the core, PIL on QEMU and the
    /// instruction budget, `sil --check`, the independent cross-check of its metrics,
    /// the board image budget. Stops at the first failure, with a summary.
    Test,
    /// The software-in-the-loop job (the SIL harness, release build)
    ///
    /// Every argument goes to the harness, ndo-smc-sil: `cargo xtask sil --help`
    /// prints its options. Its exit status is xtask's.
    #[command(disable_help_flag = true)]
    Sil(sil::Args),
    /// Processor-in-the-loop on QEMU
    ///
    /// Firmware images, trace replay and lockstep closed loop bit for bit against
    /// the host build, fault cases, instruction counts, panic-freedom link check.
    Pil,
    /// Instruction counts of the control steps on QEMU, against their budget
    ///
    /// Measured on the emulated Cortex-M4F and M0 against crates/firmware/budget.toml;
    /// writes target/budget/counts.json, which the SIL report shows.
    Budget,
    /// STM32F405 board firmware: release build within its flash/RAM budget
    ///
    /// Prints the image's flash and RAM use; fails if either is over budget or
    /// anything allocates.
    Fw(fw::Args),
    /// cargo-fuzz the core's steps and builders and the config parsers
    ///
    /// Needs nightly (cargo-fuzz is installed when missing); host only, not part of
    /// `test` or CI.
    Fuzz(fuzz::Args),
    /// Run the shell blocks of README.md and docs/*.md as written
    ///
    /// Each block marked `<!-- doc-test: run -->` runs in a fresh folder against the
    /// built binaries and must exit 0 and print what its markers expect; every other
    /// shell block must say why it is not run.
    Docs,
}

fn main() -> ExitCode {
    // Usage errors exit with 2, `--help` and `--version` with 0.
    let cli = Cli::parse();
    ExitCode::from(match &cli.command {
        Command::Test => test::run(),
        Command::Sil(args) => sil::run(args),
        Command::Pil => pil::run(),
        Command::Budget => budget::run(),
        Command::Fw(args) => fw::run(args),
        Command::Fuzz(args) => fuzz::run(args),
        Command::Docs => docs::run(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;
    use std::path::Path;

    fn src() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
    }

    /// The layer table of `src` (a source folder from the repository root), from
    /// `docs/design.md`.
    fn table(src: &str) -> Vec<(String, usize)> {
        let design = std::fs::read_to_string(run::repo_root().join("docs/design.md")).unwrap();
        layer_table::read(&design, src).unwrap_or_else(|e| panic!("docs/design.md: {e}"))
    }

    /// The layer check of the crate whose sources are in `src`, against its table.
    fn violations(src: &str) -> Vec<String> {
        let owned = table(src);
        let layers: Vec<(&str, usize)> = owned.iter().map(|(m, l)| (m.as_str(), *l)).collect();
        layers::layer_violations(&run::repo_root().join(src), &layers)
    }

    #[test]
    fn the_command_line_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn modules_use_only_lower_layers() {
        assert_eq!(violations("xtask/src"), Vec::<String>::new());
    }

    #[test]
    fn the_sil_harness_keeps_to_its_layers() {
        assert_eq!(violations("crates/sil/src"), Vec::<String>::new());
    }

    #[test]
    fn the_ros_node_keeps_to_its_layers() {
        assert_eq!(violations("crates/ros/src"), Vec::<String>::new());
    }

    #[test]
    fn the_layer_check_sees_this_crate_s_uses() {
        // `plan` uses `run`: with the two swapped that is an upward use.
        let owned = table("xtask/src");
        let rank = |name: &str| owned.iter().find(|(m, _)| m == name).map(|e| e.1);
        let (run, plan) = (rank("run").unwrap(), rank("plan").unwrap());
        let swapped: Vec<_> = owned
            .iter()
            .map(|(m, l)| match m.as_str() {
                "run" => (m.as_str(), plan),
                "plan" => (m.as_str(), run),
                _ => (m.as_str(), *l),
            })
            .collect();
        let found = layers::layer_violations(&src(), &swapped);
        assert!(
            found
                .iter()
                .any(|p| p.contains(&format!("`plan` (layer {run}) uses `crate::run`"))),
            "{found:?}"
        );
    }

    #[test]
    fn sil_passes_every_argument_to_the_harness() {
        let cli = Cli::try_parse_from(["xtask", "sil", "--help", "--check", "-x"]).unwrap();
        let Command::Sil(args) = cli.command else {
            panic!("not sil: {cli:?}");
        };
        assert_eq!(args.harness, ["--help", "--check", "-x"]);
    }

    #[test]
    fn fw_and_fuzz_arguments_are_validated_by_name() {
        let err = Cli::try_parse_from(["xtask", "fw", "--control-hz", "20000"]).unwrap_err();
        assert_eq!(err.exit_code(), 2);
        assert!(err.to_string().contains("--control-hz"), "{err}");
        let cli = Cli::try_parse_from(["xtask", "fw", "--control-hz", "10000"]).unwrap();
        assert!(matches!(
            cli.command,
            Command::Fw(fw::Args {
                control_hz: Some(10_000)
            })
        ));
        for seconds in ["0", "86401"] {
            let err = Cli::try_parse_from(["xtask", "fuzz", "--seconds", seconds]).unwrap_err();
            assert!(err.to_string().contains("--seconds <N>"), "{err}");
            assert!(err.to_string().contains("1..=86400"), "{err}");
        }
        let err = Cli::try_parse_from(["xtask", "fuzz", "no_such_target"]).unwrap_err();
        assert!(err.to_string().contains("velocity_steps"), "{err}");
        let cli = Cli::try_parse_from(["xtask", "fuzz", "scenario"]).unwrap();
        let Command::Fuzz(args) = cli.command else {
            panic!("not fuzz: {cli:?}");
        };
        assert_eq!(
            (args.seconds, args.targets),
            (30, vec!["scenario".to_owned()])
        );
    }
}
