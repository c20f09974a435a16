//! `cargo xtask fw [--control-hz HZ]`: builds the STM32F405 wheel driver
//! (`crates/firmware/board-stm32f405`) in release and checks its flash and RAM use
//! against the budget. Also the board's steps of `cargo xtask test`: that image and
//! its host-testable crates (`app`, `protocol`).
//!
//! The board is built from its own folder: cargo reads `.cargo/config.toml` by
//! directory, and the board's (target `thumbv7em-none-eabihf`, runner `probe-rs run`)
//! overrides the firmware workspace's QEMU runner only there. Every board step passes
//! `--target-dir target`, i.e. `board-stm32f405/target`, so the image path below holds
//! even when the caller has set `CARGO_TARGET_DIR`.

#[cfg(test)]
mod fixture;
mod image;
mod usage;

use crate::firmware;
use crate::plan::Step;
use crate::run;
use std::path::Path;
use std::process::Command;
use usage::Usage;

/// The board package's folder, relative to the repository root.
const BOARD: &str = "crates/firmware/board-stm32f405";
/// The release image, relative to [`BOARD`].
const IMAGE: &str = "target/thumbv7em-none-eabihf/release/ndo-smc-board-stm32f405";

/// The control rate the board's firmware is built for when `--control-hz` is not given
/// [Hz] (its `NDO_SMC_CONTROL_HZ` default).
const DEFAULT_CONTROL_HZ: u32 = 1000;

/// `cargo xtask fw`'s arguments.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Control rate of the image [Hz], 10..=10000 (through NDO_SMC_CONTROL_HZ;
    /// default 1000)
    #[arg(long, value_name = "HZ", value_parser = clap::value_parser!(u32).range(10..=10_000))]
    pub control_hz: Option<u32>,
}

/// Builds the board firmware in release (at the control rate of `args`), prints its
/// flash and RAM use and fails if either is over budget or anything allocates.
pub fn run(args: &Args) -> u8 {
    let dir = run::repo_root().join(BOARD);
    let mut build = Command::new("cargo");
    build
        .args(["build", "--release", "--target-dir", "target"])
        .current_dir(&dir);
    match args.control_hz {
        Some(hz) => build.env("NDO_SMC_CONTROL_HZ", hz.to_string()),
        None => build.env_remove("NDO_SMC_CONTROL_HZ"),
    };
    eprintln!(
        "==> [fw] cargo build --release --target-dir target (in {BOARD}, {} Hz)",
        args.control_hz.unwrap_or(DEFAULT_CONTROL_HZ)
    );
    let status = run::status(&mut build);
    if status != 0 {
        eprintln!("xtask fw: the board build failed (exit status {status})");
        return status;
    }
    let path = dir.join(IMAGE);
    let usage = match measure(&path) {
        Ok(usage) => usage,
        Err(e) => {
            eprintln!("xtask fw: {}: {e}", path.display());
            return 1;
        }
    };
    print!("{}", usage.report(&format!("{BOARD}/{IMAGE}")));
    let over = usage.over_budget();
    for problem in &over {
        eprintln!("xtask fw: {problem}");
    }
    if over.is_empty() {
        println!("fw: within budget");
        0
    } else {
        1
    }
}

/// Reads the image and adds up its sections.
fn measure(path: &Path) -> Result<Usage, String> {
    let bytes = std::fs::read(path).map_err(|e| e.to_string())?;
    Ok(Usage::of(&image::read(&bytes)?))
}

/// The board steps for `cargo xtask test`: formatting and clippy of the three crates
/// (host and thumb), the host tests of `app` and `protocol`, and the release image at
/// 1 kHz and 10 kHz within budget.
pub fn steps() -> Vec<Step> {
    let host_crates = ["--package", "ndo-smc-app", "--package", "ndo-smc-protocol"];
    let with = |head: &[&'static str], tail: &[&'static str]| -> Vec<&'static str> {
        let mut v = head.to_vec();
        v.extend_from_slice(tail);
        v
    };
    vec![
        in_firmware(
            "board: formatting (app, protocol, board-stm32f405)",
            &[
                "fmt",
                "--check",
                "--package",
                "ndo-smc-app",
                "--package",
                "ndo-smc-protocol",
                "--package",
                "ndo-smc-board-stm32f405",
            ],
        ),
        in_firmware(
            "board: clippy, app and protocol on the host (all features, warnings denied)",
            &with(
                &["clippy", "--target-dir", "target"],
                &with(
                    &host_crates,
                    &["--all-targets", "--all-features", "--", "-D", "warnings"],
                ),
            ),
        ),
        in_firmware(
            "board: clippy, app and protocol for thumbv7em-none-eabihf (defmt)",
            &with(
                &["clippy", "--target-dir", "target"],
                &with(
                    &host_crates,
                    &[
                        "--target",
                        "thumbv7em-none-eabihf",
                        "--features",
                        "ndo-smc-app/defmt,ndo-smc-protocol/defmt",
                        "--",
                        "-D",
                        "warnings",
                    ],
                ),
            ),
        ),
        in_firmware(
            "board: host tests (app: encoder wrap, timeout ramp, latches, saturation; protocol)",
            &with(&["test", "--target-dir", "target"], &host_crates),
        ),
        Step::new(
            "board: clippy, STM32F405 firmware (release, warnings denied)",
            "cargo",
            &[
                "clippy",
                "--release",
                "--target-dir",
                "target",
                "--",
                "-D",
                "warnings",
            ],
        )
        .in_dir(BOARD),
        Step::new(
            "board: release image at 10 kHz within the flash/RAM budget",
            "cargo",
            &["xtask", "fw", "--control-hz", "10000"],
        ),
        Step::new(
            "board: release image at 1 kHz within the flash/RAM budget",
            "cargo",
            &["xtask", "fw"],
        ),
    ]
}

/// A cargo step in the firmware workspace.
fn in_firmware(name: &str, args: &[&str]) -> Step {
    Step::new(name, "cargo", args).in_dir(firmware::DIR)
}
