//! A loop that is blind: periods whose inputs the controller rejected (NaN, ±∞ or beyond
//! its plausible ranges, e.g. a reference that starts far from the robot). The robot
//! then gets the safe output, and without this finding a run could sit still and look
//! merely inaccurate.

use super::finding::Finding;
use crate::plan::PresetRun;

/// The id of the finding.
pub const ID: &str = "loop.rejected_inputs";

/// Largest share of a run's periods that may be rejected before `--check` fails.
pub const MAX_SHARE: f64 = 0.01;

/// One finding per run: holds while at most [`MAX_SHARE`] of its periods were rejected.
pub fn findings(runs: &[PresetRun]) -> Vec<Finding> {
    let mut out = Vec::new();
    for run in runs {
        for (c, t) in &run.traces {
            let r = &t.rejected;
            let n = t.len().max(1);
            let share = r.periods as f64 / n as f64;
            let detail = match r.first_k {
                None => format!("none of {n} periods"),
                Some(k) => format!(
                    "{} of {n} periods ({:.2} %), the first at t = {:.3} s; rejected: {}",
                    r.periods,
                    share * 100.0,
                    k as f64 * t.period_s(),
                    r.inputs.to_string().replace('|', ", ")
                ),
            };
            out.push(
                Finding::new(
                    ID,
                    format!(
                        "the controller rejects its inputs in at most {} % of the periods",
                        MAX_SHARE * 100.0
                    ),
                    share <= MAX_SHARE,
                )
                .on(&run.preset)
                .of(*c)
                .with_detail(detail),
            );
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::Controller;
    use crate::sim::trace::{Trace, TraceRow};
    use ndo_smc::InputFault;
    use std::collections::BTreeMap;

    fn run(rejected: usize) -> PresetRun {
        let mut t = Trace::new(1e-3, false).unwrap();
        for k in 0..1000 {
            t.push(&TraceRow::default());
            if k >= 1000 - rejected {
                t.rejected.record(k, InputFault::REFERENCE_POSE);
            }
        }
        PresetRun {
            preset: "p".into(),
            traces: BTreeMap::from([(Controller::Smc, t)]),
        }
    }

    #[test]
    fn more_than_one_percent_rejected_fails_and_says_when_and_what() {
        let ok = findings(&[run(10)]);
        assert!(ok[0].passed(), "{ok:?}");
        let bad = findings(&[run(11)]);
        assert!(!bad[0].passed());
        assert_eq!(
            bad[0].detail,
            "11 of 1000 periods (1.10 %), the first at t = 0.989 s; rejected: reference_pose"
        );
        assert_eq!(findings(&[run(0)])[0].detail, "none of 1000 periods");
    }
}
