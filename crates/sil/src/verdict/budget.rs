//! Cycle-time budget of the control step (outer loop + velocity law).
//!
//! The budget is `step_share · T_s` of wall time, i.e. `step_share · T_s · f_clk` CPU
//! cycles on the target. The host time of every step of a closed-loop run is measured
//! here ([`time_control_steps`]); Cortex-M instruction counts come from the firmware job
//! as a JSON file ([`Counts`], format in `docs/sil.md`) and are shown when it exists.

use super::error::VerdictError;
use crate::controller::Controller;
use crate::scenario::BudgetSection;
use crate::sim::closed_loop::{LoopSetup, simulate};
use crate::sim::law::{ControlLaw, ControlOutput, LawFactory, Observation};
use crate::verdict::studies::quantile;
use serde::Deserialize;
use std::collections::BTreeMap;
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
) -> Result<HostTiming, VerdictError> {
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
    /// The item's goal, if it has one.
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::budget::markdown;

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
