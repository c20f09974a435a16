//! What a tuning shows besides `tune.json`: the Pareto figure's series and the terminal
//! summary, both from the record.

use super::cost::{Constraints, Score};
use super::figure::{Marker, Point, Series};
use super::record::{Candidate, TuneRecord};
use std::fmt::Write as _;
use std::path::Path;

/// The figure's series: the tuned gains (one point per weight) and the scenario's gains.
pub fn pareto_series(r: &TuneRecord) -> Vec<Series> {
    let c = crate::report::plots::color(r.controller);
    let rgb = (c.0, c.1, c.2);
    let point = |s: &Score, label: String| Point {
        hf_u: s.hf_u.unwrap_or(f64::NAN),
        dev_rms: s.dev_rms.unwrap_or(f64::NAN),
        label,
    };
    vec![
        Series {
            label: format!("{} tuned (one point per weight w)", r.controller.label()),
            rgb,
            marker: Marker::Tuned,
            points: r
                .weights
                .iter()
                .map(|w| point(&w.tuned.held_out, format!("w = {}", w.weight)))
                .collect(),
        },
        Series {
            label: format!("{} with the scenario's gains", r.controller.label()),
            rgb,
            marker: Marker::Scenario,
            points: vec![point(&r.scenario_gains.held_out, "scenario gains".into())],
        },
    ]
}

/// The terminal summary: scenario and tuned gains on both sets, held-out first.
pub fn summary(r: &TuneRecord, constraints: &Constraints, out: &Path) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "tune {} on {} ({} tuning, {} held-out members, seed {})",
        r.controller,
        r.preset,
        r.tuning_members.len(),
        r.held_out_members.len(),
        r.seed
    );
    let _ = writeln!(
        s,
        "{:<18} {:>12} {:>12} {:>10} {:>9} | {:>12} {:>12} {:>10} {:>9}",
        "gains",
        "held dev mm",
        "held hf_u",
        "held cost",
        "feasible",
        "tune dev mm",
        "tune hf_u",
        "tune cost",
        "feasible"
    );
    let row = |s: &mut String, name: &str, c: &Candidate| {
        let mm = |v: Option<f64>| v.map_or("—".into(), |x| format!("{:.4}", x * 1e3));
        let nm = |v: Option<f64>| v.map_or("—".into(), |x| format!("{x:.4}"));
        let _ = writeln!(
            s,
            "{name:<18} {:>12} {:>12} {:>10.4} {:>9} | {:>12} {:>12} {:>10.4} {:>9}",
            mm(c.held_out.dev_rms),
            nm(c.held_out.hf_u),
            c.held_out.cost,
            c.held_out.feasible,
            mm(c.tuning.dev_rms),
            nm(c.tuning.hf_u),
            c.tuning.cost,
            c.tuning.feasible
        );
    };
    row(&mut s, "scenario", &r.scenario_gains);
    for w in &r.weights {
        row(&mut s, &format!("tuned w = {}", w.weight), &w.tuned);
    }
    let mut why = |name: &str, c: &Candidate| {
        for (set, score) in [("held-out", &c.held_out), ("tuning", &c.tuning)] {
            if !score.feasible {
                let _ = writeln!(
                    s,
                    "{name} infeasible on the {set} members: {}",
                    score.reasons.describe(constraints)
                );
            }
        }
    };
    why("scenario", &r.scenario_gains);
    for w in &r.weights {
        why(&format!("tuned w = {}", w.weight), &w.tuned);
    }
    for w in &r.weights {
        let gains: Vec<String> = w
            .tuned
            .gains
            .iter()
            .map(|(k, v)| format!("{k} = {v:.5}"))
            .collect();
        let _ = writeln!(
            s,
            "w = {}: {} ({} evaluations, best #{})",
            w.weight,
            gains.join(", "),
            w.evaluations,
            w.best_evaluation
        );
    }
    let _ = writeln!(
        s,
        "The held-out columns are the ones that count: those members took no part in the search.\n\
         hf_u in N m; cost relative to the scenario's smc_ndo gains on the same members (1 + w there).\n\
         wrote {} (gains.toml, gains_w*.toml, tune.json, pareto.svg)",
        out.display()
    );
    s
}
