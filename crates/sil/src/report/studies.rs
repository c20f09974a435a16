//! The studies' sections of report.md.

use crate::controller::Controller;
use crate::format::sig;
use crate::verdict::metrics::ControllerMetrics;
use crate::verdict::metrics::Metrics;
use crate::verdict::studies::{GainSearch, SweepDraw, SweepSummary};
use std::collections::BTreeMap;
use std::fmt::Write;

fn opt(v: Option<f64>) -> String {
    v.map_or_else(|| "—".to_string(), sig)
}

fn more_or_less(a: f64, b: f64) -> &'static str {
    if a < b { "less" } else { "more" }
}

/// Study 1: clean vs noisy metrics per preset, and what changes.
pub fn noise_markdown(
    std_dev: f64,
    clean: &BTreeMap<String, ControllerMetrics>,
    noisy: &BTreeMap<String, ControllerMetrics>,
) -> String {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "### 1. Measurement noise (white, σ = {std_dev} rad/s on each wheel speed)\n\n\
         The reference runs again with the wheel-speed readings corrupted by white Gaussian \
         noise (its own SplitMix64 stream); everything else identical. Each cell is \
         *clean → noisy*.\n"
    );
    for (preset, noisy_m) in noisy {
        let Some(clean_m) = clean.get(preset) else {
            continue;
        };
        let _ = writeln!(md, "**Preset `{preset}`**\n");
        let _ = writeln!(
            md,
            "| controller | dev_rms [mm] | dev_max [mm] | tv_u [N m/s] | hf_u [N m] | s_rms [rad/s] | ndo_rms [rad/s²] | sat_frac |\n\
             |---|---:|---:|---:|---:|---:|---:|---:|"
        );
        for (c, n) in noisy_m {
            let Some(m) = clean_m.get(c) else { continue };
            let pair = |a: f64, b: f64| format!("{} → {}", sig(a), sig(b));
            let _ = writeln!(
                md,
                "| `{c}` | {} | {} | {} | {} | {} | {} → {} | {} |",
                pair(m.dev_rms * 1e3, n.dev_rms * 1e3),
                pair(m.dev_max * 1e3, n.dev_max * 1e3),
                pair(m.tv_u, n.tv_u),
                pair(m.hf_u, n.hf_u),
                pair(m.s_rms, n.s_rms),
                opt(m.ndo_rms),
                opt(n.ndo_rms),
                pair(m.sat_frac, n.sat_frac),
            );
        }
        md.push('\n');
        if let (Some(s), Some(d), Some(s0), Some(d0)) = (
            noisy_m.get(&Controller::Smc),
            noisy_m.get(&Controller::SmcNdo),
            clean_m.get(&Controller::Smc),
            clean_m.get(&Controller::SmcNdo),
        ) {
            let _ = writeln!(
                md,
                "What changes: without noise SMC-NDO chatters {} than SMC (hf_u {} vs {} N m, \
                 tv_u {} vs {} N m/s). With noise SMC-NDO chatters **{}** than SMC by hf_u \
                 ({} vs {} N m) and **{}** by tv_u ({} vs {} N m/s). Tracking: SMC-NDO dev_rms \
                 {} mm vs SMC {} mm with noise.\n",
                more_or_less(d0.hf_u, s0.hf_u),
                sig(d0.hf_u),
                sig(s0.hf_u),
                sig(d0.tv_u),
                sig(s0.tv_u),
                more_or_less(d.hf_u, s.hf_u),
                sig(d.hf_u),
                sig(s.hf_u),
                more_or_less(d.tv_u, s.tv_u),
                sig(d.tv_u),
                sig(s.tv_u),
                sig(d.dev_rms * 1e3),
                sig(s.dev_rms * 1e3),
            );
        }
    }
    md
}

fn gain_row(g: &GainSearch) -> String {
    let m: &Metrics = &g.metrics;
    let gain = g
        .gain
        .map_or_else(|| "not reached".to_string(), |k| sig(f64::from(k)));
    format!(
        "| `{}` | `{}` | {} | {gain} | {} | {} | {} | {} |",
        g.preset,
        g.controller,
        if g.noise_std_dev > 0.0 {
            format!("σ = {}", g.noise_std_dev)
        } else {
            "none".to_string()
        },
        sig(m.dev_rms * 1e3),
        sig(m.tv_u),
        sig(m.hf_u),
        g.evaluations
    )
}

/// Study 2: the smallest switching gain per controller and what it costs.
pub fn equal_accuracy_markdown(target: f64, max_gain: f32, searches: &[GainSearch]) -> String {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "### 2. Equal tracking accuracy\n\n\
         For SMC and SMC-NDO, the smallest switching gain K with dev_rms ≤ {} mm, by bisection \
         over [0, {max_gain}] rad/s² (to 1 % of K; dev_rms is assumed to fall as K grows), \
         all other gains as in the scenario. Control activity at that gain:\n",
        sig(target * 1e3)
    );
    let _ = writeln!(
        md,
        "| preset | controller | speed noise | K [rad/s²] | dev_rms [mm] | tv_u [N m/s] | hf_u [N m] | runs |\n\
         |---|---|---|---:|---:|---:|---:|---:|"
    );
    for g in searches {
        let _ = writeln!(md, "{}", gain_row(g));
    }
    md.push('\n');
    for g in searches.iter().filter(|g| g.controller == Controller::Smc) {
        let Some(n) = searches.iter().find(|n| {
            n.controller == Controller::SmcNdo
                && n.preset == g.preset
                && n.noise_std_dev == g.noise_std_dev
        }) else {
            continue;
        };
        let noise = if g.noise_std_dev > 0.0 {
            format!("with noise σ = {}", g.noise_std_dev)
        } else {
            "without noise".to_string()
        };
        match (g.gain, n.gain) {
            (Some(ks), Some(kn)) => {
                let _ = writeln!(
                    md,
                    "- `{}`, {noise}: SMC needs K = {}, SMC-NDO K = {}; at those gains SMC-NDO's \
                     tv_u is {}× and hf_u {}× SMC's.",
                    g.preset,
                    sig(f64::from(ks)),
                    sig(f64::from(kn)),
                    sig(n.metrics.tv_u / g.metrics.tv_u),
                    sig(n.metrics.hf_u / g.metrics.hf_u),
                );
            }
            _ => {
                let _ = writeln!(
                    md,
                    "- `{}`, {noise}: at least one controller does not reach the target within \
                     K ≤ {max_gain}.",
                    g.preset
                );
            }
        }
    }
    md.push('\n');
    md
}

/// Study 3: per-controller quantiles of the sweep.
pub fn sweep_markdown(
    preset: &str,
    sweep: &crate::scenario::SweepSection,
    draws: &[SweepDraw],
    summaries: &[SweepSummary],
) -> String {
    let mut md = String::new();
    let range = |[lo, hi]: [f64; 2]| format!("[{lo}, {hi}]");
    let _ = writeln!(
        md,
        "### 3. Robustness sweep\n\n\
         {} runs on preset `{preset}`, each with its own terrain-noise seed and, drawn \
         uniformly, plant mass factor {} and yaw-inertia factor {} (plant / the controller's \
         nominal model) and white wheel-speed noise σ {} rad/s (parameter seed {}). Every \
         controller runs on every draw. dev_max over t ≥ 5 s; median and 95th percentile by \
         the nearest-rank rule.\n",
        draws.len(),
        range(sweep.mass_factor),
        range(sweep.inertia_factor),
        range(sweep.noise_std_dev),
        sweep.seed
    );
    let _ = writeln!(
        md,
        "| controller | dev_max median [mm] | dev_max p95 [mm] | tv_u median [N m/s] | tv_u p95 [N m/s] | runs with dev_max < {} mm |\n\
         |---|---:|---:|---:|---:|---:|",
        sig(sweep.dev_max_limit * 1e3)
    );
    for s in summaries {
        let _ = writeln!(
            md,
            "| `{}` | {} | {} | {} | {} | {} % |",
            s.controller,
            sig(s.dev_max_median * 1e3),
            sig(s.dev_max_p95 * 1e3),
            sig(s.tv_u_median),
            sig(s.tv_u_p95),
            sig(s.under_limit * 100.0)
        );
    }
    md.push('\n');
    md
}
