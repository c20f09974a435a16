//! `cargo xtask pil`: processor-in-the-loop on QEMU. The PIL images' checks, their
//! runs (trace replay and lockstep closed loop against the host build, bit for bit;
//! calibration; faults), the instruction budget and the panic-freedom link check.

use crate::firmware::{self, BOARDS, BUDGET_FILE, HOST_TARGET_DIR, PLUGIN, cargo, host, image};
use crate::plan::{self, Step};
use crate::preflight;

/// Makes sure QEMU is there, then runs [`steps`].
pub fn run() -> u8 {
    if let Err(status) = preflight::qemu("pil") {
        return status;
    }
    plan::run("pil", &steps())
}

/// Every firmware step, in the order that fails fastest: static checks, host
/// tests, image builds, QEMU runs (replay, lockstep, calibration, faults), the
/// budget, then the panic-freedom link checks.
pub fn steps() -> Vec<Step> {
    let mut plan = checks();
    plan.extend(firmware::build_images());
    plan.extend(qemu_runs());
    plan.push(firmware::budget_step());
    plan.extend(panic_freedom());
    plan
}

/// Where the flood and watchdog checks record their fault cases (relative to [`firmware::DIR`]):
/// `<check>-<board>.json` in the repository root's `target/firmware-faults/`, which the
/// SIL report's Faults section reads.
const FAULTS_DIR: &str = "../../target/firmware-faults";

/// The record file of `check` on `board`.
fn faults_record(check: &str, board: &str) -> String {
    format!("{FAULTS_DIR}/{check}-{board}.json")
}

/// `cargo SUBCOMMAND` on the PIL host crates (kernel and harness), in their own target
/// folder.
fn pil_host_crates(subcommand: &str) -> [&str; 7] {
    [
        subcommand,
        "--target-dir",
        HOST_TARGET_DIR,
        "--package",
        "ndo-smc-pil-kernel",
        "--package",
        "ndo-smc-pil-host",
    ]
}

/// Text the `panic-never` handler's undefined symbol carries into the link error.
const PANIC_NEVER_NEEDLE: &str = "panicking branch";

/// Formatting, clippy (host crates and both images) and the host-side tests of
/// the firmware workspace, which the root workspace's steps do not reach.
fn checks() -> Vec<Step> {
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
                &pil_host_crates("clippy")[..],
                &["--all-targets", "--", "-D", "warnings"],
            ]
            .concat(),
        ),
    ];
    for (board, target) in BOARDS {
        v.push(cargo(
            &format!("firmware: clippy, PIL image for {board} (warnings denied)"),
            &[
                &["clippy"][..],
                &firmware::pil_image(target),
                &["--", "-D", "warnings"],
            ]
            .concat(),
        ));
    }
    v.push(cargo(
        "firmware: PIL host tests (replay format, law, comparisons, calibration, budget)",
        &pil_host_crates("test"),
    ));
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

/// The controller each board runs with encoders fitted (the observer at the
/// recommended bandwidth reading the plant's counts in the image, then the cascade):
/// f32 on the M4F, Q16.16 on the M0; and the encoders' counts per wheel revolution.
const ESTIMATED: ([&str; 2], &str) = (["smc_ndo", "smc_ndo_fixed"], "4096");

/// `cmd --board <board> --image <image>`, then `rest`: a `pil-host` command on one board.
fn on_board<'a>(cmd: &'a str, board: &'a str, image: &'a str, rest: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec![cmd, "--board", board, "--image", image];
    v.extend_from_slice(rest);
    v
}

/// On each board: the instruction counter's calibration, the replay of the reference
/// run's controller inputs and of corner-case inputs (bit for bit against the host
/// build, which is checked against the SIL's own outputs), the lockstep closed loop
/// (trajectory bit for bit against the host SIL run; the replays also check the step's
/// stack depth against budget.toml's `[stack]`), the lockstep closed loop with the
/// speed estimator in the image reading the plant's encoder counts ([`ESTIMATED`]), a HardFault ending the run, and
/// the UART flood (the board's `link::Receiver` and control period: malformed frames
/// dropped unread and counted by kind, nothing acted on, records and control-period
/// counts unchanged, within budget.toml's `[flood]`); on mps2-an386 the watchdog (reset when
/// the control interrupt hangs, none while it feeds, and a failure when QEMU's
/// watchdog resets nothing). The flood and watchdog runs record their cases in
/// [`FAULTS_DIR`] for the SIL report.
fn qemu_runs() -> Vec<Step> {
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
            &on_board(
                "replay",
                board,
                &image,
                &["--plugin", PLUGIN, "--budget", BUDGET_FILE],
            ),
        );
        with_controllers(
            &format!("PIL on {board}: corner-case replay bit-identical to the host build"),
            &on_board(
                "replay",
                board,
                &image,
                &["--inputs", "corners", "--budget", BUDGET_FILE],
            ),
        );
        with_controllers(
            &format!("PIL on {board}: lockstep closed loop bit-identical to the SIL run"),
            &on_board("lockstep", board, &image, &[]),
        );
        let (estimated, counts) = ESTIMATED;
        let estimated = if board == BOARDS[0].0 {
            estimated[0]
        } else {
            estimated[1]
        };
        v.push(host(
            &format!(
                "PIL on {board}: lockstep with the speed estimator on {counts}-count encoders ({estimated}) bit-identical to the SIL run"
            ),
            &on_board("lockstep", board, &image, &[
                "--controller",
                estimated,
                "--encoder",
                counts,
            ]),
        ));
        v.push(host(
            &format!("PIL on {board}: instruction counter exact on nop blocks"),
            &on_board("calibrate", board, &image, &["--plugin", PLUGIN]),
        ));
        v.push(host(
            &format!("PIL on {board}: HardFault exits with failure"),
            &on_board(
                "run",
                board,
                &image,
                &["--needle", "HardFault", "--", "fault"],
            ),
        ));
        v.push(host(
            &format!(
                "PIL on {board}: UART flood (link receiver, control period) dropped and counted, control period unchanged, within budget"
            ),
            &on_board("flood", board, &image, &[
                "--plugin",
                PLUGIN,
                "--budget",
                BUDGET_FILE,
                "--record",
                &faults_record("flood", board),
            ]),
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
fn panic_freedom() -> Vec<Step> {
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
        &on_board("run", board, &image, &["--needle", "panicked at"]),
    ));
    v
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
