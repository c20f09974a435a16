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

/// One measured item of the counts file: instruction counts per call of one piece of
/// the control code on one emulated core, over the reference run's inputs.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct CountItem {
    /// What the measured window holds.
    pub what: String,
    /// Emulated board (`mps2-an386`: Cortex-M4F; `microbit`: Cortex-M0).
    pub board: String,
    /// The controller whose inputs were replayed (`smc_ndo`, …).
    pub controller: String,
    /// `velocity`, `outer` or `outer+velocity` (only the last is the whole control step).
    pub probe: String,
    /// Calls counted.
    pub calls: u64,
    /// Fewest instructions in one call.
    pub min: u64,
    /// Mean.
    pub mean: f64,
    /// Most.
    pub max: u64,
    /// The firmware job's own enforced maximum.
    pub budget_max: Option<u64>,
    /// The issue's goal, if it sets one.
    pub goal: Option<u64>,
    /// Whether `max` meets `goal`.
    pub goal_met: Option<bool>,
}

/// `counts.json` as the firmware job writes it (`format` 1, `docs/firmware.md`); fields
/// this harness does not show are ignored.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct Counts {
    /// Format version; 1 is the one understood here.
    pub format: u32,
    /// What the numbers are, e.g. instructions per call, QEMU TCG plugin.
    pub unit: String,
    /// The command that wrote the file.
    pub command: String,
    /// Measured items by name.
    pub items: BTreeMap<String, CountItem>,
}

/// Reads `path`: `Ok(None)` when it does not exist, `Err` (with the reason) when it
/// exists but is not a valid counts file.
pub fn read_counts(path: &Path) -> Result<Option<Counts>, String> {
    match std::fs::read(path) {
        Ok(bytes) => {
            let c: Counts =
                serde_json::from_slice(&bytes).map_err(|e| format!("{}: {e}", path.display()))?;
            if c.format == 1 {
                Ok(Some(c))
            } else {
                Err(format!(
                    "{}: format {} (this harness reads format 1)",
                    path.display(),
                    c.format
                ))
            }
        }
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
                "Unit: {}; written by `{}`. An instruction takes at least one cycle, so \
                 max / budget is a lower bound on the share of the budget (flash wait states, \
                 FPU divides and pipeline refills add cycles). Only `outer+velocity` items \
                 are the whole control step. The budget is at the scenario's {} MHz; a board \
                 with another clock (the microbit's nRF51 runs at 16 MHz) has a budget \
                 smaller in proportion.\n",
                c.unit,
                c.command,
                b.cpu_clock_hz / 1e6
            );
            let _ = writeln!(
                md,
                "| item | what | board | probe | calls | min | mean | max | max / budget | firmware max | goal |\n\
                 |---|---|---|---|---:|---:|---:|---:|---:|---:|---|"
            );
            for (name, s) in &c.items {
                let goal = match (s.goal, s.goal_met) {
                    (Some(g), Some(true)) => format!("≤ {g}: met"),
                    (Some(g), Some(false)) => format!("≤ {g}: **NOT MET**"),
                    (Some(g), None) => format!("≤ {g}"),
                    (None, _) => "—".to_string(),
                };
                let _ = writeln!(
                    md,
                    "| `{name}` | {} | {} | {} | {} | {} | {:.1} | {} | {:.2} % | {} | {goal} |",
                    s.what,
                    s.board,
                    s.probe,
                    s.calls,
                    s.min,
                    s.mean,
                    s.max,
                    100.0 * s.max as f64 / cycles,
                    s.budget_max
                        .map_or_else(|| "—".to_string(), |b| b.to_string()),
                );
            }
        }
        Ok(None) => {
            let _ = writeln!(
                md,
                "_Not measured yet: no counts file. The firmware job (`cargo xtask budget`, issue #5) writes it; \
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
    fn counts_file_is_optional_and_versioned() {
        let dir = crate::test_util::scratch_dir("budget-counts");
        assert_eq!(read_counts(&dir.join("absent.json")), Ok(None));
        let good = dir.join("counts.json");
        std::fs::write(
            &good,
            r#"{"format":1,"unit":"instructions per call","command":"cargo xtask budget",
               "items":{"outer_velocity_m4f":{"what":"outer + SMC-NDO","board":"mps2-an386",
               "controller":"smc_ndo","probe":"outer+velocity","calls":40000,"min":600,
               "mean":609.0,"max":630,"budget_max":1500,"goal":1500,"goal_met":true}},
               "micromath_vs_libm":{"replay_steps":40000}}"#,
        )
        .unwrap();
        let c = read_counts(&good).unwrap().unwrap();
        assert_eq!(c.items["outer_velocity_m4f"].max, 630);
        let md = markdown(&BudgetSection::default(), 1e-3, &[], &Ok(Some(c)));
        // 630 / 42 000 cycles = 1.50 %.
        assert!(
            md.contains("| 40000 | 600 | 609.0 | 630 | 1.50 % | 1500 | ≤ 1500: met |"),
            "{md}"
        );
        let bad = dir.join("bad.json");
        std::fs::write(&bad, r#"{"format":1}"#).unwrap();
        assert!(read_counts(&bad).unwrap_err().contains("missing field"));
        let v2 = dir.join("v2.json");
        std::fs::write(&v2, r#"{"format":2,"unit":"","command":"","items":{}}"#).unwrap();
        assert!(read_counts(&v2).unwrap_err().contains("format 2"));
        let md = markdown(&BudgetSection::default(), 1e-3, &[], &Ok(None));
        assert!(md.contains("Not measured yet"));
    }
}
