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
    /// Control rate of the image [Hz]: 200..=10000 and a multiple of 50, the rates the
    /// board's timer and the app accept (through NDO_SMC_CONTROL_HZ; default 1000)
    #[arg(long, value_name = "HZ", value_parser = control_rate)]
    pub control_hz: Option<u32>,
}

/// A control rate the board builds for: 200..=10000 Hz, a multiple of 50 (the board's
/// build script asserts the same, so a rate the app would reject never reaches `init`).
fn control_rate(text: &str) -> Result<u32, String> {
    let hz: u32 = text
        .parse()
        .map_err(|_| format!("`{text}` is not a whole number of Hz"))?;
    if (200..=10_000).contains(&hz) && hz.is_multiple_of(50) {
        Ok(hz)
    } else {
        Err(format!(
            "{hz} Hz: the board runs at 200..=10000 Hz in steps of 50"
        ))
    }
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
            "board: clippy, the emulation image (QEMU netduinoplus2, warnings denied)",
            "cargo",
            &[
                "clippy",
                "--release",
                "--features",
                "emulation",
                "--target-dir",
                "target/emulation",
                "--",
                "-D",
                "warnings",
            ],
        )
        .in_dir(BOARD),
        Step::new(
            "board: the real image on QEMU netduinoplus2, driven by the host client over TCP \
             (identify, parameters, arm, drive, telemetry, link loss, bad input)",
            "cargo",
            &[
                "run",
                "--package",
                "ndo-smc-host",
                "--bin",
                "ndo-smc-board-e2e",
            ],
        ),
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
