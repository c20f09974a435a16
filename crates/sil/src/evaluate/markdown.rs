//! `evaluation.md`: what was evaluated, and the per-set means and violations as a table.

use super::{EvaluationHeader, SetSummary};
use crate::batch::Fingerprint;
use crate::report::table::cell;
use std::fmt::Write as _;

/// `table`'s values as `key = value`, nested tables by dotted key, in the table's order.
fn flat(prefix: &str, table: &toml::Table, out: &mut Vec<String>) {
    for (k, v) in table {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(t) => flat(&key, t, out),
            other => out.push(format!("{key} = {other}")),
        }
    }
}

/// The markdown of an evaluation of `members` members with header `h` and summary `sets`.
pub fn evaluation_markdown(
    fingerprint: &Fingerprint,
    h: &EvaluationHeader,
    members: usize,
    sets: &[SetSummary],
) -> String {
    let mut gains = Vec::new();
    flat("", &h.gains, &mut gains);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Evaluation of {} gains on the {} members\n",
        h.controller.name(),
        h.selection.name()
    );
    let _ = writeln!(
        s,
        "Gains `[{}]`: {}.\n",
        h.controller.name(),
        cell(&gains.join(", "))
    );
    let _ = writeln!(
        s,
        "Members {}..{} of the `[tune]` ensemble on `{}` (seed {}: {} tuning, {} held-out). \
         Constraints on every member: t_conv ≤ {} s, sat_frac ≤ {}. Fingerprint `{fingerprint}`.\n",
        h.first_member,
        h.first_member + members,
        h.preset,
        h.seed,
        h.tuning_members,
        h.held_out_members,
        h.t_conv_max_s,
        h.sat_frac_max
    );
    s.push_str(
        "| set | members | mean dev_rms [mm] | mean hf_u [N m] | members violating | feasible |\n\
         |---|--:|--:|--:|--:|---|\n",
    );
    let opt = |v: Option<f64>, scale: f64| v.map_or("—".into(), |x| format!("{:.4}", x * scale));
    for set in sets {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} |",
            set.set.name(),
            set.members,
            opt(set.dev_rms_mean, 1e3),
            opt(set.hf_u_mean, 1.0),
            set.violations,
            if set.feasible { "yes" } else { "no" }
        );
    }
    let c = h.constraints();
    for set in sets.iter().filter(|set| !set.feasible) {
        let _ = writeln!(
            s,
            "\n{} infeasible: {}",
            set.set.name(),
            set.reasons.describe(&c)
        );
    }
    s.push_str(
        "\nMeans as the tuner's cost takes them (docs/tune.md); \
         every member's draw and metrics are in evaluation.json.\n",
    );
    s
}
