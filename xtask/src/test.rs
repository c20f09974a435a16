//! `cargo xtask test`: the project's full test suite, what CI runs. It composes the
//! host workspace's checks with the steps of the `pil`, `sil` and `fw` commands.

use crate::plan::{self, Step};
use crate::{docs, fw, pil, preflight, sil};

/// Makes sure QEMU is there (a system package), then runs [`steps`].
pub fn run() -> u8 {
    if let Err(status) = preflight::qemu("test") {
        return status;
    }
    plan::run("test", &steps())
}

/// The project's full test suite: static checks, host tests, thumb builds of the core,
/// the firmware's QEMU processor-in-the-loop runs and instruction budget, the SIL job
/// with its claims and agreement checks, the independent cross-check of its metrics,
/// the README's and docs' shell blocks, then the STM32F405 image. The budget runs before the SIL job so that the report
/// shows this run's Cortex-M counts against the cycle-time budget.
pub fn steps() -> Vec<Step> {
    let mut plan = host_steps();
    plan.extend(ros_steps());
    plan.extend(pil::steps());
    plan.extend(sil::check_steps());
    plan.push(Step::new(
        "independent re-implementation of the scenario agrees with metrics.json",
        "python3",
        &[
            "tools/crosscheck/spec_reference.py",
            "target/sil/metrics.json",
        ],
    ));
    plan.push(sil::course_step());
    plan.extend(docs::steps());
    plan.extend(fw::steps());
    plan.push(ros_board_step());
    plan
}

/// The ROS 2 node against an independent DDS implementation: Cyclone DDS's Python
/// binding (installed by the script into `target/ros-interop/venv`), loopback only. The
/// node's binary is the one the tests step built (its command-line test): a `cargo build
/// -p ndo-smc-ros` of its own would rebuild its dependencies with other features.
fn ros_steps() -> Vec<Step> {
    vec![Step::new(
        "ROS 2 node against Cyclone DDS: cmd_vel, odom, tf, timeout (sim backend)",
        "python3",
        &[
            "tools/ros_interop/run.py",
            "--node",
            "target/debug/ndo-smc-ros",
            "sim",
        ],
    )]
}

/// The ROS 2 node's `tcp` backend against the board image itself on QEMU netduinoplus2
/// (`ndo-smc-ctl emulate`; the image is built by the board's end-to-end step before it),
/// commanded with TwistStamped.
fn ros_board_step() -> Step {
    Step::new(
        "ROS 2 node against Cyclone DDS: the board image on QEMU over TCP, TwistStamped",
        "python3",
        &[
            "tools/ros_interop/run.py",
            "--node",
            "target/debug/ndo-smc-ros",
            "--stamped",
            "qemu",
            "target/debug/ndo-smc-ctl",
        ],
    )
}

/// The host workspace's checks: toolchain, fmt, clippy, tests, thumb builds of the core.
fn host_steps() -> Vec<Step> {
    vec![
        // Installs the pinned toolchain and its thumb targets on a fresh machine.
        Step::new(
            "toolchain and thumb targets",
            "rustup",
            &["toolchain", "install"],
        ),
        Step::new("formatting", "cargo", &["fmt", "--all", "--check"]),
        Step::new(
            "clippy (all targets, warnings denied)",
            "cargo",
            &[
                "clippy",
                "--workspace",
                "--all-targets",
                "--all-features",
                "--",
                "-D",
                "warnings",
            ],
        ),
        Step::new("tests", "cargo", &["test", "--workspace"]),
        core_build(
            "core for Cortex-M4F (f32 + fixed point)",
            "thumbv7em-none-eabihf",
            &["--no-default-features", "--features", "fixed-point"],
        ),
        core_build(
            "core for Cortex-M4F (all features: serde, defmt, micromath)",
            "thumbv7em-none-eabihf",
            &["--all-features"],
        ),
        core_build(
            "core for Cortex-M0+ (fixed point)",
            "thumbv6m-none-eabi",
            &["--no-default-features", "--features", "fixed-point"],
        ),
    ]
}

/// `cargo build` of the core for a bare-metal `target` with `features` (the cargo flags).
fn core_build(name: &str, target: &str, features: &[&str]) -> Step {
    let args = [
        &["build", "--package", "ndo-smc", "--target", target][..],
        features,
    ]
    .concat();
    Step::new(name, "cargo", &args)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn position(plan: &[Step], name: &str) -> usize {
        plan.iter()
            .position(|s| s.name.starts_with(name))
            .unwrap_or_else(|| panic!("no step `{name}`"))
    }

    #[test]
    fn the_budget_runs_before_the_sil_report_and_the_harness_is_built_first() {
        let plan = steps();
        let budget = position(&plan, "budget: instruction counts");
        let build = position(&plan, "SIL harness (release build)");
        let check = position(&plan, "software-in-the-loop run, --check");
        let crosscheck = position(&plan, "independent re-implementation");
        assert!(
            budget < build,
            "the SIL report would miss this run's counts"
        );
        assert_eq!((build + 1, check + 1), (check, crosscheck));
    }

    #[test]
    fn the_node_meets_the_board_image_after_the_image_is_built_and_checked() {
        let plan = steps();
        let e2e = position(&plan, "board: the real image on QEMU");
        let tests = position(&plan, "tests");
        let on_sim = position(&plan, "ROS 2 node against Cyclone DDS: cmd_vel");
        let on_qemu = position(
            &plan,
            "ROS 2 node against Cyclone DDS: the board image on QEMU",
        );
        assert!(
            tests < on_sim && e2e < on_qemu,
            "{tests} {on_sim} {e2e} {on_qemu}"
        );
        assert_eq!(on_qemu, plan.len() - 1);
    }
}
