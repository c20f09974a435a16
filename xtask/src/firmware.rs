//! Firmware steps: the processor-in-the-loop (PIL) images for QEMU, their runs,
//! the instruction-count calibration and the panic-freedom link check.
//!
//! The firmware is its own workspace (`crates/firmware`), so every step runs from
//! that folder: cargo reads its `.cargo/config.toml` by directory, and building it
//! from here with `--manifest-path` would silently ignore it. Every cargo step
//! passes `--target-dir target` so the image paths below hold even when the caller
//! has set `CARGO_TARGET_DIR`.

use crate::steps::{self, Step};
use std::process::{Command, ExitCode};

/// The firmware workspace, relative to the repository root.
const DIR: &str = "crates/firmware";

/// The QEMU boards and the targets their images are built for.
const BOARDS: [(&str, &str); 2] = [
    ("mps2-an386", "thumbv7em-none-eabihf"),
    ("microbit", "thumbv6m-none-eabi"),
];

/// Where the instruction-counting plugin is built, relative to [`DIR`]. Directly
/// in `target/`, which the cargo steps before it have created (`cc` makes no
/// directories).
const PLUGIN: &str = "target/libinsncount.so";

/// Text the `panic-never` handler's undefined symbol carries into the link error.
const PANIC_NEVER_NEEDLE: &str = "panicking branch";

/// The exact command that installs QEMU on Debian, for when xtask cannot.
const QEMU_INSTALL: &str = "sudo apt-get update && sudo apt-get install -y qemu-system-arm";

/// `cargo xtask pil`: makes sure QEMU is there, then runs [`plan`].
pub fn pil(args: &[String]) -> ExitCode {
    if let Some(extra) = args.first() {
        eprintln!("xtask pil: takes no arguments (got `{extra}`)");
        return ExitCode::from(2);
    }
    if let Err(e) = ensure_qemu() {
        eprintln!("xtask pil: {e}");
        return ExitCode::FAILURE;
    }
    steps::run_plan("pil", &plan())
}

/// Every firmware step, in the order that fails fastest: static checks, host
/// tests, image builds, QEMU runs, then the panic-freedom link checks.
pub fn plan() -> Vec<Step> {
    let mut plan = checks();
    plan.extend(build_images());
    plan.extend(qemu_runs());
    plan.extend(panic_freedom());
    plan
}

/// Formatting, clippy (host crates and both images) and the host-side tests of
/// the firmware workspace, which the root workspace's steps do not reach.
pub fn checks() -> Vec<Step> {
    let mut v = vec![
        // Its own packages only: `--all` would also check path dependencies (the
        // core), which the root workspace's formatting step owns.
        cargo(
            "firmware: formatting",
            &[
                "fmt",
                "--check",
                "--package",
                "ndo-smc-pil",
                "--package",
                "ndo-smc-pil-kernel",
                "--package",
                "ndo-smc-pil-host",
            ],
        ),
        cargo(
            "firmware: clippy, host crates (warnings denied)",
            &[
                "clippy",
                "--target-dir",
                "target",
                "--all-targets",
                "--",
                "-D",
                "warnings",
            ],
        ),
    ];
    for (board, target) in BOARDS {
        v.push(cargo(
            &format!("firmware: clippy, PIL image for {board} (warnings denied)"),
            &[
                "clippy",
                "--target-dir",
                "target",
                "--release",
                "--package",
                "ndo-smc-pil",
                "--target",
                target,
                "--",
                "-D",
                "warnings",
            ],
        ));
    }
    v.push(cargo(
        "firmware: host tests (record format, step, comparison, calibration)",
        &["test", "--target-dir", "target"],
    ));
    v
}

/// The release PIL images for both boards, and the instruction-counting plugin.
pub fn build_images() -> Vec<Step> {
    let mut v: Vec<Step> = BOARDS
        .iter()
        .map(|(board, target)| {
            cargo(
                &format!("firmware: PIL image for {board} ({target}, release)"),
                &[
                    "build",
                    "--target-dir",
                    "target",
                    "--release",
                    "--package",
                    "ndo-smc-pil",
                    "--target",
                    target,
                ],
            )
        })
        .collect();
    v.push(
        Step::new(
            "firmware: QEMU instruction-count plugin (C, plugin API v1)",
            "cc",
            &[
                "-std=c11",
                "-O2",
                "-Wall",
                "-Wextra",
                "-Wpedantic",
                "-Werror",
                "-shared",
                "-fPIC",
                "-o",
                PLUGIN,
                "qemu-plugin/insncount.c",
            ],
        )
        .in_dir(DIR),
    );
    v
}

/// On each board: the replay must match the host build bit for bit (with
/// per-step instruction counts), the calibration must count every `nop` block
/// exactly, and a HardFault must end the run with failure.
pub fn qemu_runs() -> Vec<Step> {
    let mut v = Vec::new();
    for (board, target) in BOARDS {
        let image = format!("target/{target}/release/ndo-smc-pil");
        v.push(host(
            &format!("PIL on {board}: replay bit-identical to the host build"),
            &[
                "replay", "--board", board, "--image", &image, "--plugin", PLUGIN,
            ],
        ));
        v.push(host(
            &format!("PIL on {board}: instruction counter exact on nop blocks"),
            &[
                "calibrate",
                "--board",
                board,
                "--image",
                &image,
                "--plugin",
                PLUGIN,
            ],
        ));
        v.push(host(
            &format!("PIL on {board}: HardFault exits with failure"),
            &[
                "run",
                "--board",
                board,
                "--image",
                &image,
                "--needle",
                "HardFault",
                "--",
                "fault",
            ],
        ));
    }
    v
}

/// The `panic-never` release builds must link on both targets (no panic path is
/// reachable), must fail to link once a panic is added, and a panic in the normal
/// image must end the QEMU run with failure.
pub fn panic_freedom() -> Vec<Step> {
    let mut v = Vec::new();
    for (board, target) in BOARDS {
        v.push(cargo(
            &format!("panic freedom: PIL image for {board} links with panic-never"),
            &[
                "build",
                "--target-dir",
                "target/panic-never",
                "--release",
                "--package",
                "ndo-smc-pil",
                "--target",
                target,
                "--features",
                "panic-never",
            ],
        ));
    }
    let (board, target) = BOARDS[0];
    v.push(host(
        "panic freedom: a deliberate panic fails the panic-never link",
        &[
            "expect-failure",
            "--needle",
            PANIC_NEVER_NEEDLE,
            "--",
            "cargo",
            "build",
            "--target-dir",
            "target/panic-never",
            "--release",
            "--package",
            "ndo-smc-pil",
            "--target",
            target,
            "--features",
            "panic-never,deliberate-panic",
        ],
    ));
    v.push(cargo(
        "panic handler: image with a deliberate panic",
        &[
            "build",
            "--target-dir",
            "target/deliberate-panic",
            "--release",
            "--package",
            "ndo-smc-pil",
            "--target",
            target,
            "--features",
            "deliberate-panic",
        ],
    ));
    let image = format!("target/deliberate-panic/{target}/release/ndo-smc-pil");
    v.push(host(
        &format!("panic handler: a panic on {board} exits with failure"),
        &[
            "run",
            "--board",
            board,
            "--image",
            &image,
            "--needle",
            "panicked at",
        ],
    ));
    v
}

/// Makes sure `qemu-system-arm` is installed: if it is missing and this runs as
/// root, installs Debian's package; otherwise stops with the exact install command.
pub fn ensure_qemu() -> Result<(), String> {
    if runs("qemu-system-arm", &["--version"]) {
        return Ok(());
    }
    if !is_root() {
        return Err(format!(
            "qemu-system-arm is not installed; install it with:\n  {QEMU_INSTALL}"
        ));
    }
    eprintln!("xtask: qemu-system-arm is missing; installing Debian's package");
    for args in [&["update"][..], &["install", "-y", "qemu-system-arm"][..]] {
        let ok = Command::new("apt-get")
            .args(args)
            .env("DEBIAN_FRONTEND", "noninteractive")
            .status()
            .is_ok_and(|s| s.success());
        if !ok {
            return Err(format!(
                "`apt-get {}` failed; install QEMU with:\n  {QEMU_INSTALL}",
                args.join(" ")
            ));
        }
    }
    if runs("qemu-system-arm", &["--version"]) {
        Ok(())
    } else {
        Err("qemu-system-arm still does not run after installing it".into())
    }
}

fn runs(program: &str, args: &[&str]) -> bool {
    Command::new(program)
        .args(args)
        .output()
        .is_ok_and(|o| o.status.success())
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| o.status.success() && o.stdout.trim_ascii() == b"0")
}

/// A cargo step in the firmware workspace.
fn cargo(name: &str, args: &[&str]) -> Step {
    Step::new(name, "cargo", args).in_dir(DIR)
}

/// A step of the host-side PIL harness (`ndo-smc-pil-host`).
fn host(name: &str, args: &[&str]) -> Step {
    let mut all = vec![
        "run",
        "--quiet",
        "--target-dir",
        "target",
        "--package",
        "ndo-smc-pil-host",
        "--",
    ];
    all.extend_from_slice(args);
    cargo(name, &all)
}
