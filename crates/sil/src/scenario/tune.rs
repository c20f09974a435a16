//! The `[tune]` section: the ensemble that `ndo-smc-sil tune` tunes a controller's gains
//! on, the cost's weights, the constraints and the bounds of every gain, as data with
//! its range checks (`docs/tune.md`).

use super::check::{Check, err, finite};
use super::{METRICS_WINDOW_START_S, ReferenceSection};
use serde::Deserialize;

/// Most members an ensemble (tuning plus held out) may have. Members are built one at a
/// time as they run, so this bounds only the results kept for the outputs (a few hundred
/// bytes per member, `docs/tune.md`).
pub const MAX_MEMBERS: usize = 1_000_000;

/// Most cost evaluations one tuning may take.
pub const MAX_EVALUATIONS: usize = 100_000;

/// Bounds of every gain the tuner may choose, each \[lo, hi\] with 0 < lo ≤ hi; the
/// optimiser searches their logarithms.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TuneBounds {
    /// λ \[1/s\] (SMC, SMC-NDO).
    pub lambda: [f64; 2],
    /// K \[rad/s²\] (SMC, SMC-NDO).
    pub switching_gain: [f64; 2],
    /// Φ \[rad/s\] (SMC, SMC-NDO).
    pub boundary_layer: [f64; 2],
    /// Observer gain l \[1/s\] (SMC-NDO).
    pub observer_gain: [f64; 2],
    /// PI closed-loop bandwidth \[rad/s\] (`pid`, `pid_fwd`).
    pub bandwidth: [f64; 2],
    /// The speed estimator's bandwidth ω₀ \[rad/s\], tuned with the gains when an encoder
    /// is fitted and the estimator has one; `None`: \[20, 0.5/T_s\]
    /// ([`TuneBounds::estimator_bandwidth_or_default`]).
    pub estimator_bandwidth: Option<[f64; 2]>,
}

/// Lower end of the default estimator-bandwidth bounds \[rad/s\].
pub const ESTIMATOR_BANDWIDTH_MIN: f64 = 20.0;

/// Upper end of the default estimator-bandwidth bounds, times T_s \[1\]: ω₀ ≤ 0.5/T_s,
/// a quarter of the core's stability limit ([`ndo_smc::MAX_BANDWIDTH_PERIODS`] = 2).
pub const ESTIMATOR_BANDWIDTH_MAX_PERIODS: f64 = 0.5;

impl TuneBounds {
    /// The estimator-bandwidth bounds \[rad/s\] at control period `period_s` \[s\]:
    /// `estimator_bandwidth`, or \[20, 0.5/T_s\] when it is left out.
    pub fn estimator_bandwidth_or_default(&self, period_s: f64) -> [f64; 2] {
        self.estimator_bandwidth.unwrap_or([
            ESTIMATOR_BANDWIDTH_MIN,
            ESTIMATOR_BANDWIDTH_MAX_PERIODS / period_s,
        ])
    }
}

impl Default for TuneBounds {
    fn default() -> Self {
        Self {
            lambda: [1.0, 400.0],
            switching_gain: [0.01, 200.0],
            boundary_layer: [0.005, 5.0],
            observer_gain: [1.0, 500.0],
            bandwidth: [1.0, 400.0],
            estimator_bandwidth: None,
        }
    }
}

/// `[tune]`: the ensemble, the cost and the search (`docs/tune.md`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TuneSection {
    /// Seed of the ensemble draws (SplitMix64, as the sweep's).
    pub seed: u64,
    /// Members the cost is computed on \[1\].
    pub tuning_members: usize,
    /// Members kept out of the search and only scored at the end \[1\].
    pub held_out_members: usize,
    /// Robot preset of every member; `None`: the scenario's first preset.
    pub preset: Option<String>,
    /// Length of every member's run \[s\]; `None`: `run.duration_s`.
    pub duration_s: Option<f64>,
    /// Plant mass / nominal mass, drawn uniformly from \[lo, hi\].
    pub mass_factor: [f64; 2],
    /// Plant yaw inertia / nominal, drawn uniformly from \[lo, hi\].
    pub inertia_factor: [f64; 2],
    /// White wheel-speed noise σ \[rad/s\], drawn uniformly from \[lo, hi\].
    pub noise_std_dev: [f64; 2],
    /// Reference paths, member i runs path i mod len; empty: the scenario's `[reference]`.
    pub paths: Vec<ReferenceSection>,
    /// Cost evaluations per weight (one evaluation = one run per tuning member).
    pub evaluations: usize,
    /// Weights w of hf_u in the cost, one tuning each (the first is the main result).
    pub weights: Vec<f64>,
    /// Constraint: t_conv (|s| ≤ 0.1 rad/s for 1 s) at most this on every member \[s\].
    pub t_conv_max_s: f64,
    /// Constraint: sat_frac (share of samples at t ≥ 5 s with the torque at its limit)
    /// at most this on every member \[1\] (default 0: no saturation at all).
    pub sat_frac_max: f64,
    /// Bounds of the gains.
    pub bounds: TuneBounds,
}

impl Default for TuneSection {
    fn default() -> Self {
        Self {
            seed: 2026,
            tuning_members: 16,
            held_out_members: 16,
            preset: None,
            duration_s: None,
            mass_factor: [0.8, 1.3],
            inertia_factor: [0.8, 1.3],
            noise_std_dev: [0.005, 0.005],
            paths: Vec::new(),
            evaluations: 300,
            weights: vec![1.0],
            t_conv_max_s: 10.0,
            sat_frac_max: 0.0,
            bounds: TuneBounds::default(),
        }
    }
}

/// \[lo, hi\] finite with `min` ≤ lo ≤ hi (strictly above 0 when `positive`).
fn interval(path: &str, [lo, hi]: [f64; 2], min: f64, positive: bool) -> Check {
    finite(&format!("{path}[0]"), lo)?;
    finite(&format!("{path}[1]"), hi)?;
    if lo < min || (positive && lo <= 0.0) {
        let rule = if positive { "> 0" } else { ">= 0" };
        return Err(err(format!("{path}[0]"), format!("must be {rule}")));
    }
    if lo > hi {
        return Err(err(path, "lower bound above upper bound"));
    }
    Ok(())
}

fn count(path: &str, n: usize, max: usize) -> Check {
    if n == 0 || n > max {
        return Err(err(path, format!("must be between 1 and {max}")));
    }
    Ok(())
}

impl TuneSection {
    /// Checks every field against a run of `period_s` \[s\] and `run_duration_s` \[s\];
    /// `known_preset` says whether a preset name is defined. Errors name `tune.field`.
    pub fn validate(
        &self,
        period_s: f64,
        run_duration_s: f64,
        known_preset: impl Fn(&str) -> bool,
    ) -> Check {
        count("tune.tuning_members", self.tuning_members, MAX_MEMBERS)?;
        count("tune.held_out_members", self.held_out_members, MAX_MEMBERS)?;
        if self.tuning_members + self.held_out_members > MAX_MEMBERS {
            return Err(err(
                "tune.held_out_members",
                format!("tuning and held-out members together must be at most {MAX_MEMBERS}"),
            ));
        }
        if let Some(p) = &self.preset
            && !known_preset(p)
        {
            return Err(err(
                "tune.preset",
                format!(
                    "unknown preset `{p}`: define [robots.{p}] or use paper-figures / paper-table"
                ),
            ));
        }
        let duration = self.duration_s.unwrap_or(run_duration_s);
        finite("tune.duration_s", duration)?;
        let steps = duration / period_s;
        if (steps - steps.round()).abs() > 1e-6 || duration > 1000.0 {
            return Err(err(
                "tune.duration_s",
                format!(
                    "must be a whole number of run.period_s = {period_s} s periods, at most 1000 s"
                ),
            ));
        }
        if duration < METRICS_WINDOW_START_S + 2.0 * period_s {
            return Err(err(
                "tune.duration_s",
                format!(
                    "must reach past the {METRICS_WINDOW_START_S} s metrics window by two periods"
                ),
            ));
        }
        interval("tune.mass_factor", self.mass_factor, 0.0, true)?;
        interval("tune.inertia_factor", self.inertia_factor, 0.0, true)?;
        interval("tune.noise_std_dev", self.noise_std_dev, 0.0, false)?;
        for (i, p) in self.paths.iter().enumerate() {
            p.validate().map_err(|e| {
                let field = e.path.strip_prefix("reference.").unwrap_or(&e.path);
                err(format!("tune.paths[{i}].{field}"), e.message)
            })?;
        }
        count("tune.evaluations", self.evaluations, MAX_EVALUATIONS)?;
        if self.weights.is_empty() {
            return Err(err("tune.weights", "must list at least one weight"));
        }
        for (i, w) in self.weights.iter().enumerate() {
            let at = format!("tune.weights[{i}]");
            finite(&at, *w)?;
            if *w < 0.0 {
                return Err(err(at, "must be >= 0"));
            }
        }
        finite("tune.t_conv_max_s", self.t_conv_max_s)?;
        if self.t_conv_max_s <= 0.0 {
            return Err(err("tune.t_conv_max_s", "must be > 0"));
        }
        finite("tune.sat_frac_max", self.sat_frac_max)?;
        if !(0.0..1.0).contains(&self.sat_frac_max) {
            return Err(err("tune.sat_frac_max", "must be in [0, 1)"));
        }
        let b = &self.bounds;
        interval("tune.bounds.lambda", b.lambda, 0.0, true)?;
        interval("tune.bounds.switching_gain", b.switching_gain, 0.0, true)?;
        interval("tune.bounds.boundary_layer", b.boundary_layer, 0.0, true)?;
        interval("tune.bounds.observer_gain", b.observer_gain, 0.0, true)?;
        interval("tune.bounds.bandwidth", b.bandwidth, 0.0, true)?;
        if let Some(e) = b.estimator_bandwidth {
            let path = "tune.bounds.estimator_bandwidth";
            interval(path, e, 0.0, true)?;
            let max = ndo_smc::MAX_BANDWIDTH_PERIODS / period_s;
            if e[1] > max {
                return Err(err(
                    format!("{path}[1]"),
                    format!(
                        "must be at most {max} rad/s: the estimator is unstable above \
                         ω₀·T_s = {} at run.period_s = {period_s} s",
                        ndo_smc::MAX_BANDWIDTH_PERIODS
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The length of every member's run \[s\].
    pub fn duration(&self, run_duration_s: f64) -> f64 {
        self.duration_s.unwrap_or(run_duration_s)
    }
}
