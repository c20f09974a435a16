//! Agreement checks: the implementations and the scheduling agree with each other.
//!
//! - f32 vs Q16.16 fixed point, closed loop ([`fixed_vs_f32`]);
//! - every run against its committed golden trace ([`crate::verdict::golden`]);
//! - parallel runs bit-identical to sequential ones ([`first_difference`]).

use super::finding::Finding;
use super::golden::{self, GoldenError};
use super::metrics::ControllerMetrics;
use crate::controller::Controller;
use crate::plan::PresetRun;
use crate::sim::trace::Trace;
use std::collections::BTreeMap;

/// The ids of the agreement findings: SMC-NDO in f32 vs Q16.16 on a preset, and one run
/// vs its committed golden trace.
pub const IDS: [&str; 2] = ["agreement.fixed_point", "agreement.golden"];

/// f32 vs fixed point: largest accepted position difference at any period \[m\].
pub const MAX_POSITION_DIFF_M: f64 = 1e-4;
/// f32 vs fixed point: largest accepted RMS torque difference over the run \[N m\].
pub const MAX_TORQUE_RMS_DIFF_NM: f64 = 2e-2;
/// f32 vs fixed point: largest accepted relative difference of `dev_rms`.
pub const MAX_DEV_RMS_REL_DIFF: f64 = 0.10;
/// f32 vs fixed point on encoder counts: largest accepted position difference \[m\]. The
/// two builds estimate speed from the same counts with different rounding, a count that
/// flips one period earlier in one of them changes both loops from there on: they agree
/// as runs (the deviation, the position within a millimetre), not period by period, so
/// the torque difference is reported but not bounded.
pub const MAX_POSITION_DIFF_ON_COUNTS_M: f64 = 1e-3;

/// The f32 and fixed-point SMC-NDO runs of one preset, compared.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedAgreement {
    /// max_k ‖(x, y)_f32 − (x, y)_fixed‖ \[m\].
    pub max_position_diff: f64,
    /// sqrt(mean over (k, wheel) of (τ_f32 − τ_fixed)²) \[N m\].
    pub torque_rms_diff: f64,
    /// dev_rms of the f32 run \[m\].
    pub dev_rms_f32: f64,
    /// dev_rms of the fixed-point run \[m\].
    pub dev_rms_fixed: f64,
    /// Both runs read encoder counts through a speed estimator (the bounds of
    /// [`MAX_POSITION_DIFF_ON_COUNTS_M`] apply).
    pub on_counts: bool,
}

impl FixedAgreement {
    /// |dev_rms_fixed − dev_rms_f32| / dev_rms_f32.
    pub fn dev_rms_rel_diff(&self) -> f64 {
        (self.dev_rms_fixed - self.dev_rms_f32).abs() / self.dev_rms_f32
    }

    /// The largest accepted position difference \[m\] and torque RMS difference \[N m\]
    /// (`None`: not bounded) for these runs.
    fn bounds(&self) -> (f64, Option<f64>) {
        if self.on_counts {
            (MAX_POSITION_DIFF_ON_COUNTS_M, None)
        } else {
            (MAX_POSITION_DIFF_M, Some(MAX_TORQUE_RMS_DIFF_NM))
        }
    }

    /// Every bound holds (NaN fails).
    pub fn passed(&self) -> bool {
        let (position, torque) = self.bounds();
        self.max_position_diff <= position
            && torque.is_none_or(|t| self.torque_rms_diff <= t)
            && self.dev_rms_rel_diff() <= MAX_DEV_RMS_REL_DIFF
    }

    /// The numbers, each against its bound.
    pub fn detail(&self) -> String {
        let (position, torque) = self.bounds();
        let torque = torque.map_or("not bounded on counts".to_string(), |t| format!("≤ {t:e}"));
        format!(
            "max position diff {:.3e} m (≤ {position:e}), torque RMS diff {:.3e} N m \
             ({torque}), dev_rms {:.4} mm vs {:.4} mm: {:.2} % (≤ {} %)",
            self.max_position_diff,
            self.torque_rms_diff,
            self.dev_rms_f32 * 1e3,
            self.dev_rms_fixed * 1e3,
            self.dev_rms_rel_diff() * 100.0,
            MAX_DEV_RMS_REL_DIFF * 100.0
        )
    }
}

/// Compares two runs of the same scenario over their common length; `dev_rms_*` are
/// passed in (from the metrics) so that the window definition lives in one place;
/// `on_counts`: both read encoder counts through a speed estimator.
pub fn fixed_vs_f32(
    f32_run: &Trace,
    fixed_run: &Trace,
    dev_rms_f32: f64,
    dev_rms_fixed: f64,
    on_counts: bool,
) -> FixedAgreement {
    let n = f32_run.len().min(fixed_run.len());
    let mut max_position_diff = 0.0f64;
    let mut sum_sq = 0.0;
    for k in 0..n {
        let d = (f32_run.x[k] - fixed_run.x[k]).hypot(f32_run.y[k] - fixed_run.y[k]);
        max_position_diff = max_position_diff.max(d);
        for i in 0..2 {
            let e = f32_run.torque[k][i] - fixed_run.torque[k][i];
            sum_sq += e * e;
        }
    }
    let torque_rms_diff = if n == 0 {
        f64::NAN
    } else {
        (sum_sq / (2 * n) as f64).sqrt()
    };
    FixedAgreement {
        max_position_diff,
        torque_rms_diff,
        dev_rms_f32,
        dev_rms_fixed,
        on_counts,
    }
}

/// A per-wheel trace column.
type WheelColumn = Vec<[f64; 2]>;

/// The first place two traces differ in any bit (`None`: bit-identical), as
/// "`column` at k = …".
pub fn first_difference(a: &Trace, b: &Trace) -> Option<String> {
    if a.len() != b.len() {
        return Some(format!("length {} vs {}", a.len(), b.len()));
    }
    if a.period_s().to_bits() != b.period_s().to_bits() || a.has_observer() != b.has_observer() {
        return Some("period or observer flag".to_string());
    }
    let scalar: [(&str, &Vec<f64>, &Vec<f64>); 11] = [
        ("t", &a.t, &b.t),
        ("x", &a.x, &b.x),
        ("y", &a.y, &b.y),
        ("theta", &a.theta, &b.theta),
        ("x_r", &a.x_r, &b.x_r),
        ("y_r", &a.y_r, &b.y_r),
        ("theta_r", &a.theta_r, &b.theta_r),
        ("e_x", &a.e_x, &b.e_x),
        ("e_y", &a.e_y, &b.e_y),
        ("e_theta", &a.e_theta, &b.e_theta),
        ("deviation", &a.deviation, &b.deviation),
    ];
    for (name, u, v) in scalar {
        if let Some(k) = u
            .iter()
            .zip(v)
            .position(|(p, q)| p.to_bits() != q.to_bits())
        {
            return Some(format!("{name} at k = {k}"));
        }
    }
    let pairs: [(&str, &WheelColumn, &WheelColumn); 7] = [
        ("w", &a.w, &b.w),
        ("w_ref", &a.w_ref, &b.w_ref),
        ("torque", &a.torque, &b.torque),
        ("torque_unsat", &a.torque_unsat, &b.torque_unsat),
        ("s", &a.s, &b.s),
        ("d", &a.d, &b.d),
        ("d_hat", &a.d_hat, &b.d_hat),
    ];
    for (name, u, v) in pairs {
        let same =
            |p: &[f64; 2], q: &[f64; 2]| p.iter().zip(q).all(|(x, y)| x.to_bits() == y.to_bits());
        if let Some(k) = u.iter().zip(v).position(|(p, q)| !same(p, q)) {
            return Some(format!("{name} at k = {k}"));
        }
    }
    if let Some(k) = a.region.iter().zip(&b.region).position(|(p, q)| p != q) {
        return Some(format!("region at k = {k}"));
    }
    if let Some(k) = a
        .saturated
        .iter()
        .zip(&b.saturated)
        .position(|(p, q)| p != q)
    {
        return Some(format!("saturated at k = {k}"));
    }
    None
}

/// `agreement.fixed_point` on every preset that ran both SMC-NDO builds; `on_counts`:
/// the controllers read encoder counts through a speed estimator.
pub fn fixed_point_findings(
    runs: &[PresetRun],
    metrics: &BTreeMap<String, ControllerMetrics>,
    on_counts: bool,
) -> Vec<Finding> {
    let mut out = Vec::new();
    for run in runs {
        let (Some(a), Some(b)) = (
            run.traces.get(&Controller::SmcNdo),
            run.traces.get(&Controller::SmcNdoFixed),
        ) else {
            continue;
        };
        let m = &metrics[&run.preset];
        let agr = fixed_vs_f32(
            a,
            b,
            m[&Controller::SmcNdo].dev_rms,
            m[&Controller::SmcNdoFixed].dev_rms,
            on_counts,
        );
        out.push(
            Finding::new(
                IDS[0],
                format!("`{}`: smc_ndo (f32) vs smc_ndo_fixed (Q16.16)", run.preset),
                agr.passed(),
            )
            .on(&run.preset)
            .with_detail(agr.detail()),
        );
    }
    out
}

/// `agreement.golden` for every run, against `dir`; with `bless` the golden traces are
/// rewritten from the runs instead (and the findings say so).
///
/// # Errors
/// A golden file that exists but cannot be read or parsed, or cannot be written.
pub fn golden_findings(
    runs: &[PresetRun],
    dir: &std::path::Path,
    bless: bool,
) -> Result<Vec<Finding>, GoldenError> {
    let mut out = Vec::new();
    for run in runs {
        for (c, trace) in &run.traces {
            let path = golden::golden_path(dir, &run.preset, c.name());
            let finding = |ok: bool, detail: String| {
                Finding::new(
                    IDS[1],
                    format!("`{}`/`{c}` vs golden trace", run.preset),
                    ok,
                )
                .on(&run.preset)
                .of(*c)
                .with_detail(detail)
            };
            if bless {
                golden::bless(&path, trace)?;
                out.push(finding(
                    true,
                    format!("blessed: {} rewritten", path.display()),
                ));
                continue;
            }
            out.push(match golden::check(&path, trace) {
                Ok(diff) => finding(diff.is_clean(), diff.to_string()),
                Err(e @ GoldenError::Missing(_)) => finding(false, e.to_string()),
                Err(e) => return Err(e),
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests;
