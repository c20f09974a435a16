//! `cargo xtask fuzz [--seconds N] [target…]`: runs the cargo-fuzz targets in `fuzz/` for
//! N seconds each, one after the other (the machine has two cores).
//!
//! Not part of `cargo xtask test` or CI: it needs a nightly toolchain and cargo-fuzz
//! (installed here with `cargo install cargo-fuzz --locked` when missing), and its
//! result depends on how long it runs. Each run reads the committed seeds in
//! `fuzz/seeds/<target>` and grows a working corpus in `fuzz/corpus/<target>`
//! (git-ignored); crashes land in `fuzz/artifacts/<target>/`.

use crate::plan::{self, Step};
use crate::run;
use std::process::Command;

/// The fuzz project, relative to the repository root.
const DIR: &str = "fuzz";

/// Every target in `fuzz/Cargo.toml`, in the order they run.
const TARGETS: [&str; 5] = [
    "velocity_steps",
    "outer_loop",
    "builders",
    "plant_config",
    "scenario",
];

/// Seconds per target when `--seconds` is not given.
const DEFAULT_SECONDS: u64 = 30;
/// The longest run per target that `--seconds` accepts [s]: a day.
const MAX_SECONDS: u64 = 86_400;

/// `cargo xtask fuzz`'s arguments.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Run time per target [s], 1..=86400
    #[arg(
        long,
        value_name = "N",
        default_value_t = DEFAULT_SECONDS,
        value_parser = clap::value_parser!(u64).range(1..=MAX_SECONDS)
    )]
    pub seconds: u64,
    /// Targets to run, in this order (default: all)
    #[arg(
        value_name = "TARGET",
        value_parser = clap::builder::PossibleValuesParser::new(TARGETS)
    )]
    pub targets: Vec<String>,
}

/// Makes sure cargo-fuzz is there, then runs [`plan`].
pub fn run(args: &Args) -> u8 {
    let targets = if args.targets.is_empty() {
        TARGETS.iter().map(|t| (*t).to_owned()).collect()
    } else {
        args.targets.clone()
    };
    if let Err(e) = ensure_cargo_fuzz() {
        eprintln!("xtask fuzz: {e}");
        return 1;
    }
    let root = run::repo_root();
    for t in &targets {
        // libFuzzer writes new inputs into the first corpus folder; it must exist.
        if let Err(e) = std::fs::create_dir_all(root.join(DIR).join("corpus").join(t)) {
            eprintln!("xtask fuzz: cannot create fuzz/corpus/{t}: {e}");
            return 1;
        }
    }
    plan::run("fuzz", &plan(args.seconds, &targets))
}

/// One step per target: `cargo +nightly fuzz run <t> corpus/<t> seeds/<t> --
/// -max_total_time=N`, from `fuzz/`. Builds go to `fuzz/target` whatever
/// `CARGO_TARGET_DIR` says, so the runs do not rebuild another tree's artefacts.
fn plan(seconds: u64, targets: &[String]) -> Vec<Step> {
    let time = format!("-max_total_time={seconds}");
    targets
        .iter()
        .map(|t| {
            let corpus = format!("corpus/{t}");
            let seeds = format!("seeds/{t}");
            Step::new(
                &format!("fuzz {t} for {seconds} s"),
                "cargo",
                &[
                    "+nightly",
                    "fuzz",
                    "run",
                    "--target-dir",
                    "target",
                    t,
                    &corpus,
                    &seeds,
                    "--",
                    &time,
                ],
            )
            .in_dir(DIR)
        })
        .collect()
}

/// Checks for the nightly toolchain and installs cargo-fuzz if `cargo fuzz` is missing.
fn ensure_cargo_fuzz() -> Result<(), String> {
    if !run::succeeds("rustup", &["run", "nightly", "rustc", "--version"]) {
        return Err(
            "cargo-fuzz needs a nightly toolchain (`rustup toolchain install nightly`)".into(),
        );
    }
    if run::succeeds("cargo", &["+nightly", "fuzz", "--version"]) {
        return Ok(());
    }
    eprintln!("xtask fuzz: installing cargo-fuzz (cargo install cargo-fuzz --locked)");
    match run::status(Command::new("cargo").args(["install", "cargo-fuzz", "--locked"])) {
        0 => Ok(()),
        status => Err(format!(
            "`cargo install cargo-fuzz --locked` failed (exit status {status})"
        )),
    }
}
