//! Firmware steps: the processor-in-the-loop (PIL) images for QEMU, their runs (trace
//! replay and lockstep closed loop against the host build, bit for bit), the
//! instruction-count calibration and budget, and the panic-freedom link check.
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

/// Target dir of the host-side PIL crates, relative to [`DIR`]: the root workspace's.
/// `ndo-smc-pil-host` links the SIL harness and the plant, so building it here reuses
/// what `cargo test --workspace` already compiled (same toolchain, same dev profile)
/// instead of compiling that whole dependency tree a second time.
const HOST_TARGET_DIR: &str = "../../target";

/// The QEMU boards and the targets their images are built for.
const BOARDS: [(&str, &str); 2] = [
    ("mps2-an386", "thumbv7em-none-eabihf"),
    ("microbit", "thumbv6m-none-eabi"),
];

/// The PIL image's path (relative to [`DIR`]) for a target, in the default target dir.
fn image(target: &str) -> String {
    format!("target/{target}/release/ndo-smc-pil")
}

/// The Cortex-M4F image with the outer loop's micromath trig, for the budget.
const MICROMATH_DIR: &str = "target/micromath";

/// The committed budget file, relative to [`DIR`].
const BUDGET_FILE: &str = "budget.toml";

/// Where `cargo xtask budget` writes its counts (relative to [`DIR`]): the repository
/// root's `target/budget/counts.json`, where the SIL harness reads them.
const COUNTS_FILE: &str = "../../target/budget/counts.json";

/// Where the flood and watchdog checks record their fault cases (relative to [`DIR`]):
/// `<check>-<board>.json` in the repository root's `target/firmware-faults/`, which the
/// SIL report's Faults section reads.
const FAULTS_DIR: &str = "../../target/firmware-faults";

/// The record file of `check` on `board`.
fn faults_record(check: &str, board: &str) -> String {
    format!("{FAULTS_DIR}/{check}-{board}.json")
}

/// Where the instruction-counting plugin is built, relative to [`DIR`]. Directly
/// in `target/`, which the cargo steps before it have created (`cc` makes no
/// directories).
const PLUGIN: &str = "target/libinsncount.so";

/// Text the `panic-never` handler's undefined symbol carries into the link error.
const PANIC_NEVER_NEEDLE: &str = "panicking branch";

/// The exact command that installs QEMU on Debian, for when xtask cannot.
const QEMU_INSTALL: &str = "sudo apt-get update && sudo apt-get install -y qemu-system-arm";

/// What `pil` and `budget` check first: no arguments, and QEMU installed. `Err` is
/// the exit code to stop with, the reason already printed.
fn preflight(command: &str, args: &[String]) -> Result<(), ExitCode> {
    if let Some(extra) = args.first() {
        eprintln!("xtask {command}: takes no arguments (got `{extra}`)");
        return Err(ExitCode::from(2));
    }
    ensure_qemu().map_err(|e| {
        eprintln!("xtask {command}: {e}");
        ExitCode::FAILURE
    })
}

/// `cargo xtask pil`: makes sure QEMU is there, then runs [`plan`].
pub fn pil(args: &[String]) -> ExitCode {
    if let Err(code) = preflight("pil", args) {
        return code;
    }
    steps::run_plan("pil", &plan())
}

/// `cargo xtask budget`: builds the images and the plugin, then measures the
/// per-call instruction counts over the reference-run inputs, writes
/// `target/budget/counts.json` and fails if a count exceeds `crates/firmware/budget.toml`.
pub fn budget(args: &[String]) -> ExitCode {
    if let Err(code) = preflight("budget", args) {
        return code;
    }
    let mut plan = build_images();
    plan.push(budget_step());
    steps::run_plan("budget", &plan)
}

/// Every firmware step, in the order that fails fastest: static checks, host
/// tests, image builds, QEMU runs (replay, lockstep, calibration, faults), the
/// budget, then the panic-freedom link checks.
pub fn plan() -> Vec<Step> {
    let mut plan = checks();
    plan.extend(build_images());
    plan.extend(qemu_runs());
    plan.push(budget_step());
    plan.extend(panic_freedom());
    plan
}

/// The budget measurement and check (images and plugin must be built).
fn budget_step() -> Step {
    let micromath = format!("{MICROMATH_DIR}/{}/release/ndo-smc-pil", BOARDS[0].1);
    host(
        "budget: instruction counts within crates/firmware/budget.toml",
        &[
            "budget",
            "--m4",
            &image(BOARDS[0].1),
            "--m4-micromath",
            &micromath,
            "--m0",
            &image(BOARDS[1].1),
            "--plugin",
            PLUGIN,
            "--budget",
            BUDGET_FILE,
            "--out",
            COUNTS_FILE,
        ],
    )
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
        // The PIL host crates only: the board firmware's crates have their own steps.
        cargo(
            "firmware: clippy, PIL host crates (warnings denied)",
            &[
                "clippy",
                "--target-dir",
                HOST_TARGET_DIR,
                "--package",
                "ndo-smc-pil-kernel",
                "--package",
                "ndo-smc-pil-host",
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
        "firmware: PIL host tests (replay format, law, comparisons, calibration, budget)",
        &[
            "test",
            "--target-dir",
            HOST_TARGET_DIR,
            "--package",
            "ndo-smc-pil-kernel",
            "--package",
            "ndo-smc-pil-host",
        ],
    ));
    v
}

/// The release PIL images for both boards (and the M4F one with micromath trig), and
/// the instruction-counting plugin.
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
    v.push(cargo(
        "firmware: PIL image for mps2-an386 with micromath trig (budget comparison)",
        &[
            "build",
            "--target-dir",
            MICROMATH_DIR,
            "--release",
            "--package",
            "ndo-smc-pil",
            "--target",
            BOARDS[0].1,
            "--features",
            "micromath",
        ],
    ));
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

/// The controllers each board runs: every controller on the M4F; the fixed-point
/// SMC-NDO (what an FPU-less core would run) on the M0.
const CONTROLLERS: [(&str, &[&str]); 2] = [
    (
        "mps2-an386",
        &["pid", "pid_fwd", "smc", "smc_ndo", "smc_ndo_fixed"],
    ),
    ("microbit", &["smc_ndo_fixed"]),
];

/// On each board: the instruction counter's calibration, the replay of the reference
/// run's controller inputs and of corner-case inputs (bit for bit against the host
/// build, which is checked against the SIL's own outputs), the lockstep closed loop
/// (trajectory bit for bit against the host SIL run; the replays also check the step's
/// stack depth against budget.toml's `[stack]`), a HardFault ending the run, and
/// the UART flood (the board's decoder and tick: nothing acted on, tick timing
/// unchanged, within budget.toml's `[flood]`); on mps2-an386 the watchdog (reset when
/// the control interrupt hangs, none while it feeds, and a failure when QEMU's
/// watchdog resets nothing). The flood and watchdog runs record their cases in
/// [`FAULTS_DIR`] for the SIL report.
pub fn qemu_runs() -> Vec<Step> {
    let mut v = Vec::new();
    for ((board, target), (_, controllers)) in BOARDS.into_iter().zip(CONTROLLERS) {
        let image = image(target);
        let mut with_controllers = |name: &str, args: &[&str]| {
            let mut all: Vec<&str> = args.to_vec();
            for c in controllers {
                all.extend(["--controller", c]);
            }
            v.push(host(name, &all));
        };
        with_controllers(
            &format!("PIL on {board}: reference-run replay bit-identical to the host build"),
            &[
                "replay",
                "--board",
                board,
                "--image",
                &image,
                "--plugin",
                PLUGIN,
                "--budget",
                BUDGET_FILE,
            ],
        );
        with_controllers(
            &format!("PIL on {board}: corner-case replay bit-identical to the host build"),
            &[
                "replay",
                "--board",
                board,
                "--image",
                &image,
                "--inputs",
                "corners",
                "--budget",
                BUDGET_FILE,
            ],
        );
        with_controllers(
            &format!("PIL on {board}: lockstep closed loop bit-identical to the SIL run"),
            &["lockstep", "--board", board, "--image", &image],
        );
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
        v.push(host(
            &format!(
                "PIL on {board}: UART flood dropped and counted, tick timing unchanged, within budget"
            ),
            &[
                "flood",
                "--board",
                board,
                "--image",
                &image,
                "--plugin",
                PLUGIN,
                "--budget",
                BUDGET_FILE,
                "--record",
                &faults_record("flood", board),
            ],
        ));
        if board == BOARDS[0].0 {
            v.push(host(
                &format!("PIL on {board}: watchdog resets a hung control loop, never a fed one"),
                &[
                    "watchdog",
                    "--image",
                    &image,
                    "--budget",
                    BUDGET_FILE,
                    "--record",
                    &faults_record("watchdog", board),
                ],
            ));
        }
    }
    v
}

/// The `panic-never` release builds must link on both targets (no panic path is
/// reachable), must fail to link once a panic is added, and a panic in the normal
/// image must end the QEMU run with failure.
///
/// The linked images carry every law, f32 and Q16.16 (the core quantises through
/// `checked_from_num`, which has no NaN panic branch).
pub fn panic_freedom() -> Vec<Step> {
    let mut v = Vec::new();
    for (board, target) in BOARDS {
        v.push(cargo(
            &format!("panic freedom: PIL image for {board} (f32 + Q16.16) links with panic-never"),
            &image_build("target/panic-never", target, "panic-never"),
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
        ]
        .into_iter()
        .chain(image_build(
            "target/panic-never",
            target,
            "panic-never,deliberate-panic",
        ))
        .collect::<Vec<_>>(),
    ));
    v.push(cargo(
        "panic handler: image with a deliberate panic",
        &image_build("target/deliberate-panic", target, "deliberate-panic"),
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

/// `cargo` arguments of a release build of the PIL image for `target` into
/// `target_dir`, with `features` on top of the defaults.
fn image_build(
    target_dir: &'static str,
    target: &'static str,
    features: &'static str,
) -> [&'static str; 10] {
    [
        "build",
        "--target-dir",
        target_dir,
        "--release",
        "--package",
        "ndo-smc-pil",
        "--target",
        target,
        "--features",
        features,
    ]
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
        HOST_TARGET_DIR,
        "--package",
        "ndo-smc-pil-host",
        "--",
    ];
    all.extend_from_slice(args);
    cargo(name, &all)
}
