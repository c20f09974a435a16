//! The paper's claims, spec §6, each checked against the metrics of one preset.
//!
//! Every claim is a [`Finding`] with the numbers behind its verdict, so that a failure
//! reads as "SMC-NDO dev_max 1.3 mm ≥ 1 mm" rather than a bare `false`.

use super::finding::{Finding, Verdict};
use super::metrics::{ControllerMetrics, Metrics};
use crate::controller::Controller;
use crate::format::sig;
use std::fmt::Write;

/// Band taken for "`pid_fwd` shows a steady deviation of the order of 0.1 m":
/// its `dev_rms` must lie in `[0.03, 0.3]` m (a factor ≈ 3 either side of 0.1 m).
pub const PID_FWD_DEV_RMS_BAND_M: (f64, f64) = (0.03, 0.3);

/// Band for the SMC-NDO run's disturbance peak `d_peak` \[rad/s²\] (spec: 40–70).
pub const D_PEAK_BAND: (f64, f64) = (40.0, 70.0);

/// The ids of every claim [`evaluate`] checks, in report order.
pub fn claim_ids() -> Vec<String> {
    evaluate("", &ControllerMetrics::new())
        .into_iter()
        .map(|c| c.id)
        .collect()
}

fn mm(v: f64) -> String {
    format!("{} mm", sig(v * 1e3))
}

fn lt(ok: bool) -> &'static str {
    if ok { "<" } else { "≥" }
}

fn gt(ok: bool) -> &'static str {
    if ok { ">" } else { "≤" }
}

/// Builds a claim from the metrics of `needs`, or marks it not evaluated.
fn claim<const N: usize>(
    (preset, m): (&str, &ControllerMetrics),
    id: &'static str,
    statement: &'static str,
    needs: [Controller; N],
    check: impl FnOnce([&Metrics; N]) -> (bool, String),
) -> Finding {
    let missing: Vec<&str> = needs
        .iter()
        .filter(|c| !m.contains_key(c))
        .map(|c| c.name())
        .collect();
    let (verdict, evidence) = if missing.is_empty() {
        // All present: the lookups cannot fail.
        let ms = needs.map(|c| &m[&c]);
        let (ok, text) = check(ms);
        (Verdict::of(ok), text)
    } else {
        (
            Verdict::NotEvaluated,
            format!("needs {} (not run)", missing.join(", ")),
        )
    };
    Finding::new(id, statement, true)
        .on(preset)
        .with_verdict(verdict)
        .with_detail(evidence)
}

/// Evaluates every claim of spec §6 on the metrics of `preset`, in the order of the spec.
pub fn evaluate(preset: &str, m: &ControllerMetrics) -> Vec<Finding> {
    use Controller::{Pid, PidFwd, Smc, SmcNdo};
    let m = (preset, m);
    let mut out = Vec::new();

    out.push(claim(
        m,
        "smc_ndo_dev_rms_tenth_of_smc",
        "SMC-NDO dev_rms < SMC dev_rms / 10",
        [SmcNdo, Smc],
        |[n, s]| {
            let bound = s.dev_rms / 10.0;
            let ok = n.dev_rms < bound;
            let text = format!(
                "SMC-NDO dev_rms {} {} SMC dev_rms/10 = {}",
                mm(n.dev_rms),
                lt(ok),
                mm(bound)
            );
            (ok, text)
        },
    ));
    out.push(claim(
        m,
        "smc_ndo_dev_max_below_1mm",
        "SMC-NDO dev_max < 1 mm",
        [SmcNdo],
        |[n]| {
            let ok = n.dev_max < 1e-3;
            (
                ok,
                format!("SMC-NDO dev_max {} {} 1 mm", mm(n.dev_max), lt(ok)),
            )
        },
    ));
    out.push(claim(
        m,
        "smc_dev_max_below_20mm",
        "SMC dev_max < 20 mm",
        [Smc],
        |[s]| {
            let ok = s.dev_max < 20e-3;
            (
                ok,
                format!("SMC dev_max {} {} 20 mm", mm(s.dev_max), lt(ok)),
            )
        },
    ));
    out.push(claim(
        m,
        "smc_ndo_t_conv_below_1s",
        "SMC-NDO t_conv < 1 s",
        [SmcNdo],
        |[n]| match n.t_conv {
            Some(t) => {
                let ok = t < 1.0;
                (ok, format!("SMC-NDO t_conv {} s {} 1 s", sig(t), lt(ok)))
            }
            None => (false, "SMC-NDO never stays within Φ for 1 s".to_string()),
        },
    ));
    out.push(claim(
        m,
        "smc_t_conv_above_3s",
        "SMC t_conv > 3 s",
        [Smc],
        |[s]| match s.t_conv {
            Some(t) => {
                let ok = t > 3.0;
                (ok, format!("SMC t_conv {} s {} 3 s", sig(t), gt(ok)))
            }
            None => (
                true,
                "SMC never stays within Φ for 1 s (t_conv absent, > 3 s)".to_string(),
            ),
        },
    ));
    out.push(claim(
        m,
        "ndo_rms_below_fifth_of_d_rms",
        "NDO ndo_rms < 0.2·d_rms",
        [SmcNdo],
        |[n]| {
            let bound = 0.2 * n.d_rms;
            match n.ndo_rms {
                Some(e) => {
                    let ok = e < bound;
                    let text = format!(
                        "SMC-NDO ndo_rms {} rad/s² {} 0.2·d_rms = {} rad/s²",
                        sig(e),
                        lt(ok),
                        sig(bound)
                    );
                    (ok, text)
                }
                None => (false, "SMC-NDO trace has no observer estimate".to_string()),
            }
        },
    ));
    out.push(claim(
        m,
        "d_peak_between_40_and_70",
        "d_peak between 40 and 70 rad/s²",
        [SmcNdo],
        |[n]| {
            let (lo, hi) = D_PEAK_BAND;
            let ok = (lo..=hi).contains(&n.d_peak);
            let rel = if ok { "in" } else { "outside" };
            let text = format!(
                "SMC-NDO run d_peak {} rad/s² {rel} [{lo}, {hi}] rad/s²",
                sig(n.d_peak)
            );
            (ok, text)
        },
    ));
    out.push(claim(
        m,
        "smc_ndo_hf_u_below_smc",
        "SMC-NDO hf_u < SMC hf_u",
        [SmcNdo, Smc],
        |[n, s]| {
            let ok = n.hf_u < s.hf_u;
            let text = format!(
                "SMC-NDO hf_u {} N m {} SMC hf_u {} N m",
                sig(n.hf_u),
                lt(ok),
                sig(s.hf_u)
            );
            (ok, text)
        },
    ));
    out.push(claim(
        m,
        "no_saturation_after_transient",
        "no saturation after the transient (sat_frac = 0 for t ≥ 5 s) for pid, smc, smc_ndo",
        [Pid, Smc, SmcNdo],
        |ms| {
            let mut text = String::new();
            let mut ok = true;
            for (c, x) in [Pid, Smc, SmcNdo].iter().zip(ms) {
                ok &= x.sat_frac == 0.0;
                let sep = if text.is_empty() { "" } else { ", " };
                let _ = write!(text, "{sep}{} sat_frac {}", c.name(), sig(x.sat_frac));
            }
            (ok, text)
        },
    ));
    out.push(claim(
        m,
        "pid_fwd_steady_deviation_order_0_1m",
        "pid_fwd shows a steady deviation of the order of 0.1 m (dev_rms in [0.03, 0.3] m)",
        [PidFwd],
        |[p]| {
            let (lo, hi) = PID_FWD_DEV_RMS_BAND_M;
            let ok = (lo..=hi).contains(&p.dev_rms);
            let rel = if ok { "in" } else { "outside" };
            let text = format!("pid_fwd dev_rms {} m {rel} [{lo}, {hi}] m", sig(p.dev_rms));
            (ok, text)
        },
    ));
    out
}

#[cfg(test)]
mod tests;
