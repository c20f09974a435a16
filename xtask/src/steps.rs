//! Steps (one external command each) and the runner that sequences them.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::time::Instant;

/// One command of a plan, run from `dir` (relative to the repository root).
pub struct Step {
    /// What the step checks, as shown in the summary.
    pub name: String,
    program: String,
    args: Vec<String>,
    dir: PathBuf,
}

impl Step {
    /// A step that runs `program args…` in the repository root.
    pub fn new(name: &str, program: &str, args: &[&str]) -> Self {
        Self {
            name: name.to_owned(),
            program: program.to_owned(),
            args: args.iter().map(|a| (*a).to_owned()).collect(),
            dir: PathBuf::new(),
        }
    }

    /// Runs the step from `dir` (relative to the repository root) instead.
    #[allow(dead_code)] // used by the firmware steps
    pub fn in_dir(mut self, dir: &str) -> Self {
        self.dir = PathBuf::from(dir);
        self
    }

    /// Appends arguments.
    pub fn with_args(mut self, extra: &[String]) -> Self {
        self.args.extend(extra.iter().cloned());
        self
    }

    fn command_line(&self) -> String {
        let mut line = self.program.clone();
        for a in &self.args {
            line.push(' ');
            line.push_str(a);
        }
        line
    }
}

/// The repository root: the parent of this crate's manifest directory.
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

/// Runs the steps in order, stopping at the first failure, and prints a summary of
/// what ran, how long it took and what failed.
pub fn run_plan(plan: &str, steps: &[Step]) -> ExitCode {
    let root = repo_root();
    let mut done: Vec<(String, f64, bool)> = Vec::new();
    let mut failed = false;
    for step in steps {
        eprintln!("\n==> [{plan}] {}: {}", step.name, step.command_line());
        let started = Instant::now();
        let status = Command::new(&step.program)
            .args(&step.args)
            .current_dir(root.join(&step.dir))
            .status();
        let secs = started.elapsed().as_secs_f64();
        let ok = match status {
            Ok(s) => s.success(),
            Err(e) => {
                eprintln!("xtask: could not start `{}`: {e}", step.program);
                false
            }
        };
        done.push((step.name.clone(), secs, ok));
        if !ok {
            failed = true;
            break;
        }
    }
    eprintln!("\n==> [{plan}] summary");
    for (name, secs, ok) in &done {
        let mark = if *ok { "ok  " } else { "FAIL" };
        eprintln!("  {mark} {name:<48} {secs:>7.1} s");
    }
    for step in steps.iter().skip(done.len()) {
        eprintln!("  skip {}", step.name);
    }
    if failed {
        let name = done.last().map(|d| d.0.as_str()).unwrap_or("?");
        eprintln!("xtask {plan}: FAILED at `{name}`");
        ExitCode::FAILURE
    } else {
        eprintln!("xtask {plan}: all {} steps passed", done.len());
        ExitCode::SUCCESS
    }
}

/// The project's full test suite: static checks, host tests, thumb builds of the core,
/// the firmware's QEMU processor-in-the-loop runs and instruction budget, the SIL job
/// with its claims and agreement checks, the independent cross-check of its metrics,
/// then the STM32F405 image. The budget runs before the SIL job so that the report
/// shows this run's Cortex-M counts against the cycle-time budget.
pub fn test_plan() -> Vec<Step> {
    let mut plan = host_plan();
    plan.extend(crate::firmware::plan());
    plan.push(sil(&["--check".to_owned()]));
    plan.push(Step::new(
        "independent re-implementation of the scenario agrees with metrics.json",
        "python3",
        &[
            "tools/crosscheck/spec_reference.py",
            "target/sil/metrics.json",
        ],
    ));
    plan.extend(crate::board::fw_steps());
    plan
}

/// The host workspace's checks: toolchain, fmt, clippy, tests, thumb builds of the core.
fn host_plan() -> Vec<Step> {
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
        Step::new(
            "core for Cortex-M4F (f32 + fixed point)",
            "cargo",
            &[
                "build",
                "--package",
                "ndo-smc",
                "--target",
                "thumbv7em-none-eabihf",
                "--no-default-features",
                "--features",
                "fixed-point",
            ],
        ),
        Step::new(
            "core for Cortex-M4F (all features: serde, defmt, micromath)",
            "cargo",
            &[
                "build",
                "--package",
                "ndo-smc",
                "--target",
                "thumbv7em-none-eabihf",
                "--all-features",
            ],
        ),
        Step::new(
            "core for Cortex-M0+ (fixed point)",
            "cargo",
            &[
                "build",
                "--package",
                "ndo-smc",
                "--target",
                "thumbv6m-none-eabi",
                "--no-default-features",
                "--features",
                "fixed-point",
            ],
        ),
    ]
}

/// The software-in-the-loop job, built in release (it simulates 10 × 40 s).
pub fn sil(args: &[String]) -> Step {
    Step::new(
        "software-in-the-loop run",
        "cargo",
        &[
            "run",
            "--quiet",
            "--release",
            "--package",
            "ndo-smc-sil",
            "--",
        ],
    )
    .with_args(args)
}
