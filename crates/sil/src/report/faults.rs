//! The Faults section of report.md and `faults.json`.

use super::status::Status;
use super::table::cell;
use crate::scenario::{FaultKind, FaultSpec, KnownDeviation};
use crate::verdict::faults::{
    DEVIATION_LIMIT_M, FaultOutcome, RunStats, findings, recovery, verdict_detail,
};
use std::fmt::Write;

/// What was injected, in words (times in s, magnitudes with their unit).
pub fn injected(f: &FaultSpec) -> String {
    let wheel = f.wheel().name();
    let at = f.start_s;
    let dur = |d: Option<f64>| match d {
        Some(d) => format!("for {} ms", fmt_ms(d)),
        None => "to the end".to_string(),
    };
    let m = f.magnitude_or(0.0);
    match f.kind {
        FaultKind::EncoderFreeze => {
            format!(
                "speed reading ({wheel}) frozen {} from t = {at} s",
                dur(f.duration_s)
            )
        }
        FaultKind::EncoderZero => {
            format!(
                "speed reading ({wheel}) = 0 {} from t = {at} s",
                dur(f.duration_s)
            )
        }
        FaultKind::EncoderGlitch => {
            format!("one speed sample ({wheel}) off by {m} rad/s at t = {at} s")
        }
        FaultKind::TractionLoss => format!(
            "μ_rr, c_v × {m} under the {wheel} wheel(s) {} from t = {at} s",
            dur(f.duration_s)
        ),
        FaultKind::TorqueLimit => format!(
            "actuator limit × {m} (controller not told) {} from t = {at} s",
            dur(f.duration_s)
        ),
        FaultKind::Payload => format!(
            "plant mass and yaw inertia × {m} {} from t = {at} s",
            dur(f.duration_s)
        ),
        FaultKind::NoiseRamp => format!(
            "white speed noise ({wheel}) σ 0 → {m} rad/s over {} ms from t = {at} s, then held",
            fmt_ms(f.duration_s.unwrap_or(0.0))
        ),
        FaultKind::Overrun => format!(
            "controller not called {} from t = {at} s (torque held)",
            dur(f.duration_s).replace("to the end", "for one period")
        ),
    }
}

fn fmt_ms(s: f64) -> String {
    format!("{}", (s * 1e3 * 1e6).round() / 1e6)
}

fn flags(s: &RunStats) -> String {
    let mut f = Vec::new();
    if s.flagged_periods > 0 {
        f.push(format!("{} rejected input(s)", s.flagged_periods));
    }
    if s.clipped > 0 {
        f.push(format!("{} clipped command(s)", s.clipped));
    }
    if s.held_periods > 0 {
        f.push(format!("{} held period(s)", s.held_periods));
    }
    if f.is_empty() {
        "—".to_string()
    } else {
        f.join(", ")
    }
}

/// The Faults section: criteria, then per preset one row per case × controller; a failure
/// the scenario lists in `known` is shown as a known deviation.
pub fn faults_markdown(outcomes: &[FaultOutcome], known: &[KnownDeviation]) -> String {
    let mut md = format!(
        "Each case is one run with that fault alone. A run **passes** when every value of \
         every period is finite, the commanded torque stays within the nominal limit and the \
         applied torque within the actuator's (possibly reduced) limit, and the deviation is \
         back under {} mm within the case's recovery time after the fault ends and stays under \
         it to the end of the run. The same criteria on the fault-free run (same windows) are \
         in the \"fault-free\" columns: a controller that misses them without a fault cannot \
         meet them with one. `--check` requires `smc_ndo` to pass every case; the baselines are \
         reported.\n",
        DEVIATION_LIMIT_M * 1e3
    );
    let mut presets: Vec<&str> = Vec::new();
    for o in outcomes {
        if !presets.contains(&o.preset.as_str()) {
            presets.push(&o.preset);
        }
    }
    for preset in presets {
        let _ = write!(
            md,
            "\n#### `{preset}`\n\n| case | injected | controller | peak dev [mm] (at t [s]) | \
             recovery [s] (limit) | peak τ cmd / applied after onset [N m] | flags | result | fault-free: \
             peak dev [mm], result |\n|---|---|---|---:|---|---:|---|---|---|\n"
        );
        let judged = findings(outcomes);
        for (o, finding) in outcomes
            .iter()
            .zip(&judged)
            .filter(|(o, _)| o.preset == preset)
        {
            let s = &o.faulted;
            let _ = writeln!(
                md,
                "| `{}` | {} | `{}` | {:.3} ({:.2}) | {} ({}) | {:.3} / {:.3} | {} | {} | {:.3}, {} |",
                cell(&o.spec.name),
                cell(&injected(&o.spec)),
                o.controller,
                s.peak_deviation_m * 1e3,
                s.peak_deviation_t_s,
                recovery(s.recovery_s),
                o.spec.recovery_s,
                s.peak_command_nm,
                s.peak_applied_nm,
                flags(s),
                match Status::of(finding, known) {
                    Status::Holds => "passes".to_string(),
                    Status::Fails => format!("**fails**: {}", cell(&verdict_detail(o))),
                    other => format!("{}: {}", other.markdown(), cell(&verdict_detail(o))),
                },
                o.clean.peak_deviation_m * 1e3,
                if o.clean.passes(o.spec.recovery_s) {
                    "passes"
                } else {
                    "fails"
                },
            );
        }
    }
    md
}

fn stats_json(s: &RunStats) -> serde_json::Value {
    serde_json::json!({
        "all_finite": s.all_finite,
        "peak_deviation_m": s.peak_deviation_m,
        "peak_deviation_t_s": s.peak_deviation_t_s,
        "recovery_s": s.recovery_s,
        "peak_command_nm": s.peak_command_nm,
        "peak_applied_nm": s.peak_applied_nm,
        "torque_within_limits": s.torque_within_limits,
        "flagged_periods": s.flagged_periods,
        "held_periods": s.held_periods,
        "clipped_commands": s.clipped,
    })
}

/// `faults.json`: the criteria and one object per case × controller × preset, SI units
/// (`recovery_s` is `null` when the run did not recover).
pub fn faults_json(outcomes: &[FaultOutcome]) -> Result<String, serde_json::Error> {
    let rows: Vec<serde_json::Value> = outcomes
        .iter()
        .map(|o| {
            serde_json::json!({
                "preset": o.preset,
                "controller": o.controller,
                "case": o.spec,
                "injected": injected(&o.spec),
                "passed": o.passed(),
                "verdict": verdict_detail(o),
                "faulted": stats_json(&o.faulted),
                "fault_free": stats_json(&o.clean),
                "fault_free_passed": o.clean.passes(o.spec.recovery_s),
            })
        })
        .collect();
    serde_json::to_string_pretty(&serde_json::json!({
        "deviation_limit_m": DEVIATION_LIMIT_M,
        "enforced_by_check": ["smc_ndo"],
        "outcomes": rows,
    }))
}
