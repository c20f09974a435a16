//! The firmware workspace's shared steps: the processor-in-the-loop (PIL) images for
//! QEMU, the instruction-counting plugin, the host harness that runs them, and the
//! instruction budget; `pil` and `budget` both run these.
//!
//! The firmware is its own workspace (`crates/firmware`), so every step runs from
//! that folder: cargo reads its `.cargo/config.toml` by directory, and building it
//! from here with `--manifest-path` would silently ignore it. Every cargo step
//! passes `--target-dir target` so the image paths below hold even when the caller
//! has set `CARGO_TARGET_DIR`.

use crate::plan::Step;

/// The firmware workspace, relative to the repository root.
pub const DIR: &str = "crates/firmware";

/// Target dir of the host-side PIL crates, relative to [`DIR`]: the root workspace's.
/// `ndo-smc-pil-host` links the SIL harness and the plant, so building it here reuses
/// what `cargo test --workspace` already compiled (same toolchain, same dev profile)
/// instead of compiling that whole dependency tree a second time.
pub const HOST_TARGET_DIR: &str = "../../target";

/// The QEMU boards and the targets their images are built for.
pub const BOARDS: [(&str, &str); 2] = [
    ("mps2-an386", "thumbv7em-none-eabihf"),
    ("microbit", "thumbv6m-none-eabi"),
];

/// The PIL image's path (relative to [`DIR`]) for a target, in the default target dir.
pub fn image(target: &str) -> String {
    format!("target/{target}/release/ndo-smc-pil")
}

/// The Cortex-M4F image with the outer loop's micromath trig, for the budget.
const MICROMATH_DIR: &str = "target/micromath";

/// The committed budget file, relative to [`DIR`].
pub const BUDGET_FILE: &str = "budget.toml";

/// Where `cargo xtask budget` writes its counts (relative to [`DIR`]): the repository
/// root's `target/budget/counts.json`, where the SIL harness reads them.
const COUNTS_FILE: &str = "../../target/budget/counts.json";

/// Where the instruction-counting plugin is built, relative to [`DIR`]. Directly
/// in `target/`, which the cargo steps before it have created (`cc` makes no
/// directories).
pub const PLUGIN: &str = "target/libinsncount.so";

/// The cargo arguments that select the release PIL image for `target` in `target/`.
pub fn pil_image(target: &str) -> [&str; 7] {
    [
        "--target-dir",
        "target",
        "--release",
        "--package",
        "ndo-smc-pil",
        "--target",
        target,
    ]
}

/// The release PIL images for both boards (and the M4F one with micromath trig), the
/// instruction-counting plugin, and the host harness that runs them, built here in
/// its own step so that its first compile shows cargo's progress (the runs use
/// `cargo run --quiet`).
pub fn build_images() -> Vec<Step> {
    let mut v: Vec<Step> = BOARDS
        .iter()
        .map(|(board, target)| {
            cargo(
                &format!("firmware: PIL image for {board} ({target}, release)"),
                &[&["build"][..], &pil_image(target)].concat(),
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
                "emulation/qemu-plugin/insncount.c",
            ],
        )
        .in_dir(DIR),
    );
    v.push(cargo(
        "firmware: PIL host harness (dev build, run by the steps below)",
        &[
            "build",
            "--target-dir",
            HOST_TARGET_DIR,
            "--package",
            "ndo-smc-pil-host",
        ],
    ));
    v
}

/// The budget measurement and check (images and plugin must be built).
pub fn budget_step() -> Step {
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

/// A cargo step in the firmware workspace.
pub fn cargo(name: &str, args: &[&str]) -> Step {
    Step::new(name, "cargo", args).in_dir(DIR)
}

/// A step of the host-side PIL harness (`ndo-smc-pil-host`).
pub fn host(name: &str, args: &[&str]) -> Step {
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
