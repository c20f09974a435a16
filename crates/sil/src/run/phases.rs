//! Wall time per phase of a run, for the report and the terminal.

use std::fmt::Write;
use std::time::Instant;

/// The phases of a run so far, each with its wall time.
#[derive(Debug, Clone)]
pub struct Phases {
    last: Instant,
    laps: Vec<(String, f64)>,
}

impl Default for Phases {
    fn default() -> Self {
        Self {
            last: Instant::now(),
            laps: Vec::new(),
        }
    }
}

impl Phases {
    /// Ends a phase named `what`; returns its duration \[s\].
    pub fn lap(&mut self, what: impl Into<String>) -> f64 {
        let now = Instant::now();
        let s = (now - self.last).as_secs_f64();
        self.last = now;
        self.laps.push((what.into(), s));
        s
    }

    /// Each phase's name and wall time \[s\], in run order.
    pub fn laps(&self) -> &[(String, f64)] {
        &self.laps
    }

    /// The phases as a plain-text table for the terminal, the slowest marked.
    pub fn terminal(&self) -> String {
        let width = self
            .laps
            .iter()
            .map(|(w, _)| w.chars().count())
            .max()
            .unwrap_or(0);
        let slowest = self
            .laps
            .iter()
            .map(|(_, s)| *s)
            .fold(f64::NEG_INFINITY, f64::max);
        let total: f64 = self.laps.iter().map(|(_, s)| s).sum();
        let mut out = String::from("wall time per phase:\n");
        for (what, s) in &self.laps {
            let pad = width - what.chars().count();
            let mark = if *s == slowest && self.laps.len() > 1 {
                "  (slowest)"
            } else {
                ""
            };
            let _ = writeln!(out, "  {what}{}  {s:>8.3} s{mark}", " ".repeat(pad));
        }
        let _ = writeln!(out, "  {:<width$}  {total:>8.3} s", "total");
        out
    }

    /// The phases as a Markdown table.
    pub fn markdown(&self) -> String {
        let mut md = String::from(
            "Wall time of this run's phases on this machine (before the output files, whose \
             writing time `ndo-smc-sil` prints on the terminal):\n\n| phase | s |\n|---|---:|\n",
        );
        for (what, s) in &self.laps {
            let _ = writeln!(md, "| {what} | {s:.3} |");
        }
        let total: f64 = self.laps.iter().map(|(_, s)| s).sum();
        let _ = writeln!(md, "| **total** | **{total:.3}** |");
        md
    }
}
