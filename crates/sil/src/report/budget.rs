//! The Cycle-time budget section: host step timing and the Cortex-M counts.

use super::table::cell;
use crate::scenario::BudgetSection;
use crate::verdict::budget::{Counts, HostTiming, budget_cycles};
use std::fmt::Write;

/// What the budget section and its summary line are made from.
#[derive(Debug, Clone, Copy)]
pub struct Budget<'a> {
    /// `[budget]`: the step's share of the period, the clock, the counts file.
    pub section: &'a BudgetSection,
    /// The control period \[s\].
    pub period_s: f64,
    /// The host's step timing, per controller.
    pub host: &'a [HostTiming],
    /// The Cortex-M counts (`None`: not measured yet; `Err`: unreadable).
    pub counts: &'a Result<Option<Counts>, String>,
}

/// The Cycle-time budget section (as [`Budget::markdown`]).
pub fn markdown(
    section: &BudgetSection,
    period_s: f64,
    host: &[HostTiming],
    counts: &Result<Option<Counts>, String>,
) -> String {
    Budget {
        section,
        period_s,
        host,
        counts,
    }
    .markdown()
}

impl Budget<'_> {
    /// The budget per control step \[s\] and in cycles at the scenario's clock.
    fn per_step(&self) -> (f64, f64) {
        let b = self.section;
        (
            b.step_share * self.period_s,
            budget_cycles(b, self.period_s),
        )
    }

    /// The Cycle-time budget section.
    pub fn markdown(&self) -> String {
        let (b, period_s, host, counts) = (self.section, self.period_s, self.host, self.counts);
        let (budget_s, cycles) = self.per_step();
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
                        "| `{}` | {} | {} | {} | {} | {} | {:.1} | {} | {:.2} % | {} | {goal} |",
                        cell(name),
                        cell(&s.what),
                        cell(&s.board),
                        cell(&s.probe),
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
                    "_Not measured yet: no counts file. The firmware job (`cargo xtask budget`) writes it; \
                 this slot fills in on the next run._"
                );
            }
            Err(e) => {
                let _ = writeln!(md, "_Counts file unreadable: {e}_");
            }
        }
        md
    }

    /// The budget in one line for the report's Summary: the slowest host median against the
    /// budget, and the Cortex-M counts' largest share and goals.
    pub fn summary(&self) -> String {
        let (host, counts) = (self.host, self.counts);
        let (budget_s, cycles) = self.per_step();
        let mut line = format!("{} µs per control step", budget_s * 1e6);
        if let Some(h) = host
            .iter()
            .max_by(|a, c| a.median_ns.total_cmp(&c.median_ns))
        {
            let _ = write!(
                line,
                "; host median at most {:.0} ns (`{}`, {:.2e} of it)",
                h.median_ns,
                h.controller,
                h.median_ns * 1e-9 / budget_s
            );
        }
        match counts {
            Ok(Some(c)) => {
                let goals: Vec<bool> = c.items.values().filter_map(|s| s.goal_met).collect();
                let missed = goals.iter().filter(|m| !**m).count();
                if let Some((name, s)) = c.items.iter().max_by_key(|(_, s)| s.max) {
                    let _ = write!(
                        line,
                        "; Cortex-M largest max {:.2} % of it (`{}`)",
                        100.0 * s.max as f64 / cycles,
                        cell(name)
                    );
                }
                let _ = write!(
                    line,
                    ", {}",
                    if missed == 0 {
                        format!("{} of {} goals met", goals.len(), goals.len())
                    } else {
                        format!("**{missed} of {} goals NOT MET**", goals.len())
                    }
                );
            }
            Ok(None) => line.push_str("; Cortex-M counts not measured yet (`cargo xtask budget`)"),
            Err(_) => line.push_str("; Cortex-M counts file unreadable"),
        }
        line
    }
}
