//! The studies beyond the paper: measurement noise, equal tracking accuracy, robustness.
//!
//! 1. [`noise_study`]: the reference runs again with white wheel-speed noise.
//! 2. [`equal_accuracy`]: for SMC and SMC-NDO, the smallest switching gain that reaches
//!    a dev_rms target (bisection), and the control activity at that gain.
//! 3. [`sweep`]: many runs over terrain seeds, mass/inertia mismatch and noise level.

use super::error::VerdictError;
use super::metrics::{ControllerMetrics, Metrics, MetricsConfig};
use super::score::{score, score_runs};
use crate::controller::Controller;
use crate::plan::{Plan, PresetPlan};
use crate::progress;
use crate::scenario::SweepSection;
use ndo_smc_plant::{NoiseTable, SpeedNoiseConfig, SplitMix64};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::ops::Range;

/// Study 1: every preset × controller of `plan` with white speed noise σ `std_dev`
/// \[rad/s\] from `seed`; metrics per preset name.
pub fn noise_study(
    plan: &Plan,
    std_dev: f64,
    seed: u64,
    cfg: &MetricsConfig,
) -> Result<BTreeMap<String, ControllerMetrics>, VerdictError> {
    let noisy = plan.with_speed_noise(std_dev, seed);
    // not done: a bar with ETA needs `Plan::run_parallel` to report each finished run;
    // until it does, a spinner shows the phase and its elapsed time.
    let bar = progress::spinner("study 1");
    let runs = noisy.run_parallel();
    bar.finish_and_clear();
    score_runs(&runs?, &plan.scenario, cfg)
}

/// The outcome of one switching-gain search of study 2.
#[derive(Debug, Clone, PartialEq)]
pub struct GainSearch {
    /// Preset name.
    pub preset: String,
    /// `smc` or `smc_ndo`.
    pub controller: Controller,
    /// White speed noise σ of the runs \[rad/s\] (0: none).
    pub noise_std_dev: f64,
    /// The smallest switching gain K found with dev_rms ≤ target \[rad/s²\], within the
    /// bisection tolerance; `None` if even the bracket's top does not reach it.
    pub gain: Option<f32>,
    /// Metrics at `gain` (at the bracket's top when `gain` is `None`).
    pub metrics: Metrics,
    /// Closed-loop runs the search took.
    pub evaluations: usize,
}

/// Bisection tolerance on the switching gain: stop when hi − lo ≤ 1 % of hi (at least
/// 0.01 rad/s²), so K is found to about 1 %.
fn tolerance(hi: f32) -> f32 {
    (0.01 * hi).max(0.01)
}

/// The smallest K in \[0, `max`\] with `dev_rms(K) ≤ target`, by bisection, assuming
/// dev_rms falls as K grows. Returns (K or `None`, metrics at it, evaluations).
pub fn smallest_gain(
    mut eval: impl FnMut(f32) -> Result<Metrics, VerdictError>,
    target: f64,
    max: f32,
) -> Result<(Option<f32>, Metrics, usize), VerdictError> {
    let at_zero = eval(0.0)?;
    if at_zero.dev_rms <= target {
        return Ok((Some(0.0), at_zero, 1));
    }
    let at_max = eval(max)?;
    // NaN never reaches the target.
    if at_max.dev_rms.is_nan() || at_max.dev_rms > target {
        return Ok((None, at_max, 2));
    }
    let (mut lo, mut hi, mut best, mut n) = (0.0f32, max, at_max, 2);
    while hi - lo > tolerance(hi) {
        let mid = 0.5 * (lo + hi);
        let m = eval(mid)?;
        n += 1;
        if m.dev_rms <= target {
            (hi, best) = (mid, m);
        } else {
            lo = mid;
        }
    }
    Ok((Some(hi), best, n))
}

/// Study 2 on every preset of `plan`: SMC and SMC-NDO, without and with noise σ
/// `std_dev`, each search on its own rayon task.
pub fn equal_accuracy(
    plan: &Plan,
    target: f64,
    max_gain: f32,
    noise: (f64, u64),
    cfg: &MetricsConfig,
) -> Result<Vec<GainSearch>, VerdictError> {
    let mut tasks = Vec::new();
    for p in &plan.presets {
        for c in [Controller::Smc, Controller::SmcNdo] {
            for sigma in [0.0, noise.0] {
                tasks.push((p, c, sigma));
            }
        }
    }
    let bar = progress::bar(tasks.len() as u64, "study 2");
    let out = tasks
        .into_par_iter()
        .map(|(p, c, sigma)| {
            let r = search(plan, p, c, sigma, noise.1, target, max_gain, cfg);
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    out
}

#[allow(clippy::too_many_arguments)] // one search's full description; private
fn search(
    plan: &Plan,
    p: &PresetPlan,
    controller: Controller,
    sigma: f64,
    seed: u64,
    target: f64,
    max_gain: f32,
    cfg: &MetricsConfig,
) -> Result<GainSearch, VerdictError> {
    let mut setup = p.setup.clone();
    if sigma > 0.0 {
        setup.plant.sensor.speed_noise = Some(SpeedNoiseConfig {
            std_dev: sigma,
            seed,
        });
    }
    let law = plan.scenario.law_config(controller);
    let eval = |k: f32| {
        let factory = Plan::factory(&plan.scenario, &p.model, &law.with_switching_gain(k))
            .map_err(|e| {
                VerdictError::Scenario(crate::scenario::ScenarioError::new(
                    format!("{controller}.switching_gain"),
                    e.to_string(),
                ))
            })?;
        score(
            &setup,
            &factory,
            controller,
            &p.name,
            &cfg.for_controller(&plan.scenario, controller),
        )
    };
    let (gain, metrics, evaluations) = smallest_gain(eval, target, max_gain)?;
    Ok(GainSearch {
        preset: p.name.clone(),
        controller,
        noise_std_dev: sigma,
        gain,
        metrics,
        evaluations,
    })
}

/// The plant variation of one sweep run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SweepDraw {
    /// Terrain-noise seed.
    pub terrain_seed: u64,
    /// Seed of the wheel-speed noise stream.
    pub sensor_seed: u64,
    /// Plant mass / nominal mass.
    pub mass_factor: f64,
    /// Plant yaw inertia / nominal.
    pub inertia_factor: f64,
    /// White wheel-speed noise σ \[rad/s\].
    pub noise_std_dev: f64,
}

/// SplitMix64 outputs each draw takes: two seeds, then three uniforms of one output each.
const OUTPUTS_PER_DRAW: usize = 5;

/// `n` draws from SplitMix64(`seed`): per run two seeds, then the three uniforms.
pub fn sweep_draws(sweep: &SweepSection, n: usize) -> Vec<SweepDraw> {
    sweep_draws_in(sweep, 0..n)
}

/// Draws `range` of the sequence [`sweep_draws`] makes: draw k is the same whatever range
/// it is asked in, since the generator first skips the 5·start outputs of the draws
/// before the range.
pub fn sweep_draws_in(sweep: &SweepSection, range: Range<usize>) -> Vec<SweepDraw> {
    let mut rng = SplitMix64::new(sweep.seed);
    rng.advance((range.start as u64).wrapping_mul(OUTPUTS_PER_DRAW as u64));
    let within = |[lo, hi]: [f64; 2], u: f64| lo + (hi - lo) * u;
    range
        .map(|_| {
            let terrain_seed = rng.next_u64();
            let sensor_seed = rng.next_u64();
            let m = within(sweep.mass_factor, rng.uniform());
            let i = within(sweep.inertia_factor, rng.uniform());
            let s = within(sweep.noise_std_dev, rng.uniform());
            SweepDraw {
                terrain_seed,
                sensor_seed,
                mass_factor: m,
                inertia_factor: i,
                noise_std_dev: s,
            }
        })
        .collect()
}

/// One controller's metrics on one draw.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SweepScore {
    /// The controller.
    pub controller: Controller,
    /// Its metrics on the draw.
    pub metrics: Metrics,
}

/// One draw of the sweep and every controller's metrics on it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRun {
    /// The plant variation.
    pub draw: SweepDraw,
    /// One score per controller, in the plan's order.
    pub scores: Vec<SweepScore>,
}

/// Per-controller summary of the sweep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SweepSummary {
    /// The controller.
    pub controller: Controller,
    /// Runs.
    pub runs: usize,
    /// Median dev_max \[m\].
    pub dev_max_median: f64,
    /// 95th percentile dev_max \[m\].
    pub dev_max_p95: f64,
    /// Median tv_u \[N m/s\].
    pub tv_u_median: f64,
    /// 95th percentile tv_u \[N m/s\].
    pub tv_u_p95: f64,
    /// Fraction of runs with dev_max below the limit.
    pub under_limit: f64,
}

/// The `p`-quantile (0 < p ≤ 1) by the nearest-rank rule: the ⌈p·n⌉-th smallest value;
/// the median (p = 0.5) of an even count is the mean of the two middle values.
pub fn quantile(values: &[f64], p: f64) -> f64 {
    let mut v: Vec<f64> = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        return f64::NAN;
    }
    if p == 0.5 && n.is_multiple_of(2) {
        return 0.5 * (v[n / 2 - 1] + v[n / 2]);
    }
    let rank = ((p * n as f64).ceil() as usize).clamp(1, n);
    v[rank - 1]
}

/// Study 3 on the first preset of `plan`: `runs` draws, every controller of the plan on
/// each, runs in parallel; returns the draws and the summary per controller.
pub fn sweep(
    plan: &Plan,
    sweep: &SweepSection,
    runs: usize,
    cfg: &MetricsConfig,
) -> Result<(Vec<SweepDraw>, Vec<SweepSummary>), VerdictError> {
    let Some(p) = plan.presets.first() else {
        return Ok((Vec::new(), Vec::new()));
    };
    let results = sweep_runs(plan, sweep, 0..runs, cfg)?;
    let controllers: Vec<Controller> = p.laws.iter().map(|(c, _)| *c).collect();
    let summaries = sweep_summaries(&controllers, sweep, &results);
    Ok((results.into_iter().map(|r| r.draw).collect(), summaries))
}

/// Draws `range` of study 3 on the first preset of `plan` (none without a preset), every
/// controller of the plan on each, in parallel; draw k and its scores are the same
/// whatever range it is run in.
pub fn sweep_runs(
    plan: &Plan,
    sweep: &SweepSection,
    range: Range<usize>,
    cfg: &MetricsConfig,
) -> Result<Vec<SweepRun>, VerdictError> {
    let Some(p) = plan.presets.first() else {
        return Ok(Vec::new());
    };
    let draws = sweep_draws_in(sweep, range);
    let bar = progress::bar(draws.len() as u64, "sweep");
    let results = draws
        .par_iter()
        .map(|d| {
            let r = sweep_run(plan, p, d, cfg);
            bar.inc(1);
            r
        })
        .collect::<Result<_, _>>()?;
    bar.finish_and_clear();
    Ok(results)
}

/// Every controller of preset `p` on draw `d`.
pub fn sweep_run(
    plan: &Plan,
    p: &PresetPlan,
    d: &SweepDraw,
    cfg: &MetricsConfig,
) -> Result<SweepRun, VerdictError> {
    let mut setup = p.setup.clone();
    setup.plant.seed = d.terrain_seed;
    setup.noise = NoiseTable::new(d.terrain_seed, setup.period_s, setup.steps);
    setup.plant.robot.mass_factor = d.mass_factor;
    setup.plant.robot.inertia_factor = d.inertia_factor;
    setup.plant.sensor.speed_noise = Some(SpeedNoiseConfig {
        std_dev: d.noise_std_dev,
        seed: d.sensor_seed,
    });
    let scores = p
        .laws
        .iter()
        .map(|(c, f)| {
            let cfg = cfg.for_controller(&plan.scenario, *c);
            Ok(SweepScore {
                controller: *c,
                metrics: score(&setup, f, *c, &p.name, &cfg)?,
            })
        })
        .collect::<Result<_, VerdictError>>()?;
    Ok(SweepRun { draw: *d, scores })
}

/// The summary of `runs` per controller of `controllers` (the order of each run's
/// scores); `under_limit` against `sweep.dev_max_limit`.
pub fn sweep_summaries(
    controllers: &[Controller],
    sweep: &SweepSection,
    runs: &[SweepRun],
) -> Vec<SweepSummary> {
    controllers
        .iter()
        .enumerate()
        .map(|(j, c)| {
            let metric = |m: fn(&Metrics) -> f64| -> Vec<f64> {
                runs.iter()
                    .filter_map(|r| r.scores.get(j))
                    .map(|s| m(&s.metrics))
                    .collect()
            };
            let dev = metric(|m| m.dev_max);
            let tv = metric(|m| m.tv_u);
            let under = dev.iter().filter(|&&d| d < sweep.dev_max_limit).count();
            SweepSummary {
                controller: *c,
                runs: runs.len(),
                dev_max_median: quantile(&dev, 0.5),
                dev_max_p95: quantile(&dev, 0.95),
                tv_u_median: quantile(&tv, 0.5),
                tv_u_p95: quantile(&tv, 0.95),
                under_limit: under as f64 / runs.len().max(1) as f64,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests;
