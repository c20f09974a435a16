//! `cargo xtask`: the project's one entry point for checks and jobs. It sequences
//! `cargo`, `rustup`, QEMU and the project's own binaries, and reports what ran.
//!
//! Layers, lowest first; a module uses only modules of lower layers (checked by
//! [`LAYERS`]' test):
//! 0. `run`: starting a program, its exit status as xtask's; `layers`: the check.
//! 1. `plan`: steps run in order, the summary.
//! 2. `preflight`: QEMU installed; `firmware`: the firmware workspace's shared steps.
//! 3. One module per command: `sil`, `pil`, `budget`, `fw`, `fuzz`, `docs`.
//! 4. `test`: the CI plan, made of the commands' steps.
//! 5. This file: the command line.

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

/// The layer of each module, as the module doc lists them.
#[cfg(test)]
const LAYERS: &layers::Layers = &[
    ("run", 0),
    ("layers", 0),
    ("plan", 1),
    ("preflight", 2),
    ("firmware", 2),
    ("sil", 3),
    ("pil", 3),
    ("budget", 3),
    ("docs", 3),
    ("fw", 3),
    ("fuzz", 3),
    ("test", 4),
    ("", 5),
];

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

    #[test]
    fn the_command_line_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn modules_use_only_lower_layers() {
        assert_eq!(
            layers::layer_violations(&src(), LAYERS),
            Vec::<String>::new()
        );
    }

    /// `crates/sil/src` bottom up, as its `lib.rs` and `docs/design.md` document the
    /// layers; inside `sim`, `verdict` and `report` each module has its own rank, so a
    /// module uses only those before it in its parent's reading order.
    const SIL_LAYERS: &layers::Layers = &[
        ("controller", 0),
        ("format", 0),
        ("output", 0),
        ("progress", 0),
        ("batch::shard", 5),
        ("batch::fingerprint", 5),
        ("batch::part", 6),
        ("batch::merge", 7),
        ("scenario", 10),
        ("sim::path", 19),
        ("sim::trace", 20),
        ("sim::law", 21),
        ("sim::closed_loop", 22),
        ("sim::inject", 23),
        ("sim", 24),
        ("plan", 30),
        ("verdict::finding", 40),
        ("verdict::metrics", 41),
        ("verdict::error", 42),
        ("verdict::score", 43),
        ("verdict::rejected", 43),
        ("verdict::claims", 44),
        ("verdict::criteria", 44),
        ("verdict::golden", 45),
        ("verdict::agreement", 46),
        ("verdict::faults", 47),
        ("verdict::soak", 48),
        ("verdict::studies", 49),
        ("verdict::budget", 50),
        ("verdict::firmware", 51),
        ("verdict::known", 52),
        ("verdict", 53),
        ("batch::error", 54),
        ("batch::job", 55),
        ("batch", 56),
        ("report::status", 56),
        ("report::table", 56),
        ("report::anchor", 57),
        ("report::summary", 58),
        ("report::markdown", 60),
        ("report::agreement", 61),
        ("report::faults", 62),
        ("report::firmware", 63),
        ("report::soak", 64),
        ("report::studies", 65),
        ("report::budget", 66),
        ("report::plots", 67),
        ("report::replay", 68),
        ("report::write", 69),
        ("report", 70),
        ("sweep", 71),
        ("identify::log", 71),
        ("identify::filter", 71),
        ("identify::excite", 71),
        ("identify::fit", 71),
        ("identify::regress", 72),
        ("identify::bounded", 72),
        ("identify::whiten", 72),
        ("identify::model", 73),
        ("identify::figure", 73),
        ("identify::pipeline", 74),
        ("identify::record", 74),
        ("identify::accuracy", 75),
        ("identify::command", 76),
        ("identify", 77),
        ("export::board", 71),
        ("export", 72),
        ("tune", 77),
        ("tune::space", 77),
        ("tune::ensemble", 77),
        ("tune::optimise", 77),
        ("tune::cost", 78),
        ("tune::figure", 78),
        ("tune::record", 79),
        ("tune::summary", 80),
        ("tune::job", 81),
        ("evaluate", 79),
        ("cli", 85),
        ("run", 86),
        ("", 90),
    ];

    #[test]
    fn the_sil_harness_keeps_to_its_layers() {
        let sil = run::repo_root().join("crates/sil/src");
        assert_eq!(
            layers::layer_violations(&sil, SIL_LAYERS),
            Vec::<String>::new()
        );
    }

    /// `crates/ros/src`, as its `lib.rs` lists them.
    const ROS_LAYERS: &layers::Layers = &[
        ("msg", 0),
        ("latency", 1),
        ("limits", 1),
        ("odometry", 1),
        ("params", 1),
        ("messages", 2),
        ("dds", 2),
        ("topics", 2),
        ("backend", 2),
        ("node", 3),
        ("cli", 4),
        ("app", 5),
        // The crate roots, `lib.rs` and `main.rs`.
        ("", 6),
    ];

    #[test]
    fn the_ros_node_keeps_to_its_layers() {
        let ros = run::repo_root().join("crates/ros/src");
        assert_eq!(
            layers::layer_violations(&ros, ROS_LAYERS),
            Vec::<String>::new()
        );
    }

    #[test]
    fn the_layer_check_sees_this_crate_s_uses() {
        // `plan` uses `run`: with the two swapped that is an upward use.
        let swapped: Vec<_> = LAYERS
            .iter()
            .map(|&(m, l)| match m {
                "run" => (m, 1),
                "plan" => (m, 0),
                _ => (m, l),
            })
            .collect();
        let found = layers::layer_violations(&src(), &swapped);
        assert!(
            found
                .iter()
                .any(|p| p.contains("`plan` (layer 0) uses `crate::run`")),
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
