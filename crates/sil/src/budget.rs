//! Cycle-time budget of the control step (outer loop + velocity law).
//!
//! The budget is `step_share · T_s` of wall time, i.e. `step_share · T_s · f_clk` CPU
//! cycles on the target. The host time of every step of a closed-loop run is measured
//! here ([`time_control_steps`]); Cortex-M instruction counts come from the firmware job
//! as a JSON file ([`Counts`], format in `docs/sil.md`) and are shown when it exists.

use crate::closed_loop::{LoopSetup, simulate};
use crate::controller::Controller;
use crate::law::{ControlLaw, ControlOutput, LawFactory, Observation};
use crate::run::SilError;
use crate::scenario::BudgetSection;
use crate::studies::quantile;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;
use std::time::Instant;

/// Host time of one controller's steps over a whole run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HostTiming {
    /// The controller.
    pub controller: Controller,
    /// Steps timed.
    pub steps: usize,
    /// Median step time \[ns\] (timer overhead included).
    pub median_ns: f64,
    /// 99th percentile \[ns\].
    pub p99_ns: f64,
    /// Longest step \[ns\] (includes any preemption by the OS).
    pub max_ns: f64,
    /// Median cost of the two clock reads around an empty body \[ns\].
    pub timer_overhead_ns: f64,
}

/// Wraps a law and records how long each of its steps takes.
struct Timed<'a> {
    inner: &'a mut dyn ControlLaw,
    ns: Vec<f64>,
}

impl ControlLaw for Timed<'_> {
    fn step(&mut self, obs: &Observation) -> ControlOutput {
        let start = Instant::now();
        let out = self.inner.step(obs);
        self.ns.push(start.elapsed().as_nanos() as f64);
        out
    }
}

/// Median cost of `Instant::now()` + `elapsed()` around nothing \[ns\].
fn timer_overhead() -> f64 {
    let ns: Vec<f64> = (0..20_000)
        .map(|_| {
            let start = Instant::now();
            std::hint::black_box(());
            start.elapsed().as_nanos() as f64
        })
        .collect();
    quantile(&ns, 0.5)
}

/// Runs `factory`'s controller in the closed loop of `setup`, timing every control step.
pub fn time_control_steps(
    setup: &LoopSetup,
    factory: &LawFactory,
    controller: Controller,
) -> Result<HostTiming, SilError> {
    let mut law = factory.instantiate();
    let mut timed = Timed {
        inner: law.as_mut(),
        ns: Vec::with_capacity(setup.steps),
    };
    simulate(setup, &mut timed, controller.has_observer())?;
    let ns = timed.ns;
    Ok(HostTiming {
        controller,
        steps: ns.len(),
        median_ns: quantile(&ns, 0.5),
        p99_ns: quantile(&ns, 0.99),
        max_ns: ns.iter().copied().fold(0.0, f64::max),
        timer_overhead_ns: timer_overhead(),
    })
}

/// Instruction counts per control step of one controller on the target.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CountStats {
    /// Steps counted.
    pub steps: u64,
    /// Fewest instructions in one step.
    pub min: u64,
    /// Median.
    pub median: u64,
    /// 99th percentile.
    pub p99: u64,
    /// Most.
    pub max: u64,
}

/// `counts.json`, written by the firmware job (format in `docs/sil.md`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Counts {
    /// Emulated board, e.g. `mps2-an386`.
    pub board: String,
    /// Rust target triple, e.g. `thumbv7em-none-eabihf`.
    pub target: String,
    /// How the counts were taken, e.g. `qemu-tcg-plugin insncount`.
    pub method: String,
    /// Per controller name (`smc_ndo`, …).
    pub controllers: BTreeMap<String, CountStats>,
}

/// Reads `path`: `Ok(None)` when it does not exist, `Err` (with the reason) when it
/// exists but is not a valid counts file.
pub fn read_counts(path: &Path) -> Result<Option<Counts>, String> {
    match std::fs::read(path) {
        Ok(bytes) => serde_json::from_slice(&bytes)
            .map(Some)
            .map_err(|e| format!("{}: {e}", path.display())),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(format!("{}: {e}", path.display())),
    }
}

/// The budget in cycles: step_share · T_s · f_clk.
pub fn budget_cycles(b: &BudgetSection, period_s: f64) -> f64 {
    b.step_share * period_s * b.cpu_clock_hz
}

/// The report section.
pub fn markdown(
    b: &BudgetSection,
    period_s: f64,
    host: &[HostTiming],
    counts: &Result<Option<Counts>, String>,
) -> String {
    let budget_s = b.step_share * period_s;
    let cycles = budget_cycles(b, period_s);
    let mut md = String::new();
    let _ = writeln!(
        md,
        "Budget: {} % of the {} ms control period = {} µs per control step (outer loop + \
         velocity law), i.e. {} cycles at {} MHz.\n",
        b.step_share * 100.0,
        period_s * 1e3,
        budget_s * 1e6,
        cycles.round(),
        b.cpu_clock_hz / 1e6
    );
    let _ = writeln!(
        md,
        "**Host** (this machine, release build, every step of one closed-loop run of the \
         first preset timed with `Instant`; times include the clock reads, whose own median \
         cost is given; the maximum includes OS preemption):\n"
    );
    let _ = writeln!(
        md,
        "| controller | steps | median [ns] | p99 [ns] | max [ns] | timer overhead [ns] | median / budget |\n\
         |---|---:|---:|---:|---:|---:|---:|"
    );
    for h in host {
        let _ = writeln!(
            md,
            "| `{}` | {} | {:.0} | {:.0} | {:.0} | {:.0} | {:.2e} |",
            h.controller,
            h.steps,
            h.median_ns,
            h.p99_ns,
            h.max_ns,
            h.timer_overhead_ns,
            h.median_ns * 1e-9 / budget_s
        );
    }
    let _ = writeln!(
        md,
        "\nHost times say nothing about the target's: they only show the step is cheap and \
         has no slow path.\n"
    );
    let _ = writeln!(
        md,
        "**Cortex-M** (instruction counts from the firmware job, `{}`):\n",
        b.counts_file.display()
    );
    match counts {
        Ok(Some(c)) => {
            let _ = writeln!(
                md,
                "Board `{}`, target `{}`, method: {}. An instruction takes at least one \
                 cycle, so instructions are a lower bound on cycles (wait states, FPU \
                 divides and pipeline refills add more).\n",
                c.board, c.target, c.method
            );
            let _ = writeln!(
                md,
                "| controller | steps | min | median | p99 | max [instructions] | max / budget cycles |\n\
                 |---|---:|---:|---:|---:|---:|---:|"
            );
            for (name, s) in &c.controllers {
                let _ = writeln!(
                    md,
                    "| `{name}` | {} | {} | {} | {} | {} | {:.3} |",
                    s.steps,
                    s.min,
                    s.median,
                    s.p99,
                    s.max,
                    s.max as f64 / cycles
                );
            }
        }
        Ok(None) => {
            let _ = writeln!(
                md,
                "_Not measured yet: no counts file. The firmware job (issue #5) writes it; \
                 this slot fills in on the next run._"
            );
        }
        Err(e) => {
            let _ = writeln!(md, "_Counts file unreadable: {e}_");
        }
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn budget_of_the_reference_is_42000_cycles() {
        // 0.25 · 1 ms · 168 MHz.
        assert!((budget_cycles(&BudgetSection::default(), 1e-3) - 42_000.0).abs() < 1e-6);
    }

    #[test]
    fn counts_file_is_optional_and_strict() {
        let dir = crate::test_util::scratch_dir("budget-counts");
        assert_eq!(read_counts(&dir.join("absent.json")), Ok(None));
        let good = dir.join("counts.json");
        std::fs::write(
            &good,
            r#"{"board":"mps2-an386","target":"thumbv7em-none-eabihf","method":"plugin",
               "controllers":{"smc_ndo":{"steps":40000,"min":300,"median":320,"p99":400,"max":420}}}"#,
        )
        .unwrap();
        let c = read_counts(&good).unwrap().unwrap();
        assert_eq!(c.controllers["smc_ndo"].max, 420);
        let md = markdown(&BudgetSection::default(), 1e-3, &[], &Ok(Some(c)));
        assert!(
            md.contains("| `smc_ndo` | 40000 | 300 | 320 | 400 | 420 | 0.010 |"),
            "{md}"
        );
        let bad = dir.join("bad.json");
        std::fs::write(&bad, r#"{"board":"x"}"#).unwrap();
        assert!(read_counts(&bad).unwrap_err().contains("missing field"));
        let md = markdown(&BudgetSection::default(), 1e-3, &[], &Ok(None));
        assert!(md.contains("Not measured yet"));
    }
}
