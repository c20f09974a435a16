//! Plans: steps (one external command each) run in order, stopping at the first
//! failure, with a summary of what ran when there was more than one step.

use crate::run;
use std::path::PathBuf;
use std::process::Command;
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
    pub fn in_dir(mut self, dir: &str) -> Self {
        self.dir = PathBuf::from(dir);
        self
    }

    fn command_line(&self) -> String {
        std::iter::once(&self.program)
            .chain(&self.args)
            .cloned()
            .collect::<Vec<_>>()
            .join(" ")
    }
}

/// How one step ended.
struct Ran {
    name: String,
    /// Wall time [s].
    seconds: f64,
    /// Its exit status (0: passed).
    status: u8,
}

/// Runs the steps in order and stops at the first failure. Returns the failed step's
/// own exit status, 0 if all passed. Each step is announced; a plan of more than one
/// step ends with a summary of what ran, how long it took and what was skipped.
pub fn run(plan: &str, steps: &[Step]) -> u8 {
    let root = run::repo_root();
    let mut ran: Vec<Ran> = Vec::new();
    for step in steps {
        eprintln!("\n==> [{plan}] {}: {}", step.name, step.command_line());
        let started = Instant::now();
        let status = run::status(
            Command::new(&step.program)
                .args(&step.args)
                .current_dir(root.join(&step.dir)),
        );
        ran.push(Ran {
            name: step.name.clone(),
            seconds: started.elapsed().as_secs_f64(),
            status,
        });
        if status != 0 {
            break;
        }
    }
    if let Some(summary) = summary(plan, &ran, steps) {
        eprint!("{summary}");
    }
    ran.last().map_or(0, |r| r.status)
}

/// The summary of a plan of more than one step; `None` for a single step, whose own
/// output says everything.
fn summary(plan: &str, ran: &[Ran], steps: &[Step]) -> Option<String> {
    if steps.len() < 2 {
        return None;
    }
    let mut out = format!("\n==> [{plan}] summary\n");
    for r in ran {
        let mark = if r.status == 0 { "ok  " } else { "FAIL" };
        out += &format!("  {mark} {:<48} {:>7.1} s\n", r.name, r.seconds);
    }
    for step in steps.iter().skip(ran.len()) {
        out += &format!("  skip {}\n", step.name);
    }
    match ran.last() {
        Some(r) if r.status != 0 => {
            out += &format!(
                "xtask {plan}: FAILED at `{}` (exit status {})\n",
                r.name, r.status
            );
        }
        _ => out += &format!("xtask {plan}: all {} steps passed\n", ran.len()),
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sh(name: &str, script: &str) -> Step {
        Step::new(name, "sh", &["-c", script])
    }

    #[test]
    fn stops_at_the_first_failure_with_its_exit_status() {
        let dir = tempfile::tempdir().unwrap();
        let marker = dir.path().join("after");
        let touch = format!("touch '{}'", marker.display());
        let plan = [sh("fails", "exit 2"), sh("after", &touch)];
        assert_eq!(run("unit", &plan), 2);
        assert!(!marker.exists(), "the step after a failure ran");
        let plan = [sh("passes", "true"), sh("after", &touch)];
        assert_eq!(run("unit", &plan), 0);
        assert!(marker.exists());
    }

    #[test]
    fn only_a_plan_of_several_steps_has_a_summary() {
        let ran = |status| Ran {
            name: "one".into(),
            seconds: 0.5,
            status,
        };
        let one = [sh("one", "true")];
        assert!(summary("unit", &[ran(0)], &one).is_none());
        let two = [sh("one", "true"), sh("two", "true")];
        let passed = summary("unit", &[ran(0), ran(0)], &two).unwrap();
        assert!(
            passed.ends_with("xtask unit: all 2 steps passed\n"),
            "{passed}"
        );
        let failed = summary("unit", &[ran(3)], &two).unwrap();
        assert!(failed.contains("  FAIL one"), "{failed}");
        assert!(failed.contains("  skip two"), "{failed}");
        assert!(
            failed.contains("FAILED at `one` (exit status 3)"),
            "{failed}"
        );
    }
}
