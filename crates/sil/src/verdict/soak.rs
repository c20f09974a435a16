//! The soak run: the reference closed loop for an hour of simulated time with white
//! wheel-speed noise, statistics streamed per window (no trace is kept), and the first
//! window compared with the last.
//!
//! Checks per controller (tolerances fixed here, not in the scenario, so that a file
//! cannot loosen them; reasons in `docs/sil.md`, *Soak*):
//! - every value of every period finite;
//! - deviation RMS of the last window at most [`RMS_RATIO`] × the first's, its max at most
//!   [`MAX_RATIO`] × (a last window better than the first is no failure: growth is what a
//!   soak looks for);
//! - observer (d̂, per wheel): mean moved by at most [`MEAN_SHIFT`] × the first window's
//!   d̂ RMS, RMS at most [`RMS_RATIO`] × the first's;
//! - no state grows: the largest |w|, |d̂|, |s|, |τ before the clamp| and |e_θ| of the
//!   last window at most [`MAX_RATIO`] × the first's. d̂ = z + c·w bounds the observer
//!   state z, and τ before the clamp = k_p e + k_i ∫e bounds a PI's integrator.

use super::finding::Finding;
use crate::controller::Controller;
use crate::plan::Plan;
use crate::progress::{self, ProgressBar};
use crate::scenario::{METRICS_WINDOW_START_S, SoakSection};
use crate::sim::closed_loop::{LoopError, LoopStepper, NoHook};
use rayon::prelude::*;
use std::time::Instant;

/// Ids of every check a soak of an observer controller makes (`soak.<id>` in
/// `known_deviations`), besides `all_finite`.
pub const CHECK_IDS: [&str; 11] = [
    "deviation_rms",
    "deviation_max",
    "d_hat_mean_right",
    "d_hat_rms_right",
    "d_hat_mean_left",
    "d_hat_rms_left",
    "w_max_growth",
    "d_hat_max_growth",
    "s_max_growth",
    "torque_unsat_max_growth",
    "e_theta_max_growth",
];

/// Allowed ratio (either way) of a last-window RMS to the first's.
pub const RMS_RATIO: f64 = 1.2;
/// Allowed ratio (either way) of a last-window max to the first's; also the growth bound
/// of every state's largest magnitude.
pub const MAX_RATIO: f64 = 1.5;
/// Allowed shift of d̂'s window mean, as a fraction of the first window's d̂ RMS.
pub const MEAN_SHIFT: f64 = 0.1;

/// Statistics of one window (periods with t ≥ 5 s only, the metrics window of spec §5).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WindowStats {
    /// Window start and end \[s\].
    pub span_s: [f64; 2],
    /// Periods counted.
    pub samples: usize,
    /// RMS and max deviation \[m\].
    pub dev_rms: f64,
    /// Max deviation \[m\].
    pub dev_max: f64,
    /// Mean of d̂ per wheel \[rad/s²\].
    pub d_hat_mean: [f64; 2],
    /// RMS of d̂ per wheel \[rad/s²\].
    pub d_hat_rms: [f64; 2],
    /// RMS of d − d̂ over both wheels \[rad/s²\].
    pub ndo_error_rms: f64,
    /// Largest |w| (measured) \[rad/s\].
    pub w_max: f64,
    /// Largest |d̂| \[rad/s²\].
    pub d_hat_max: f64,
    /// Largest |s| \[rad/s\].
    pub s_max: f64,
    /// Largest |τ before the clamp| \[N m\].
    pub torque_unsat_max: f64,
    /// Largest |e_θ| \[rad\].
    pub e_theta_max: f64,
    /// Share of (period, wheel) pairs at the torque limit.
    pub sat_frac: f64,
}

#[derive(Debug, Clone, Default)]
struct Sums {
    n: usize,
    dev2: f64,
    d_hat: [f64; 2],
    d_hat2: [f64; 2],
    err2: f64,
    sat: usize,
    stats: WindowStats,
}

impl Sums {
    fn finish(mut self) -> WindowStats {
        let n = self.n.max(1) as f64;
        let s = &mut self.stats;
        s.samples = self.n;
        s.dev_rms = libm::sqrt(self.dev2 / n);
        s.d_hat_mean = self.d_hat.map(|x| x / n);
        s.d_hat_rms = self.d_hat2.map(|x| libm::sqrt(x / n));
        s.ndo_error_rms = libm::sqrt(self.err2 / (2.0 * n));
        s.sat_frac = self.sat as f64 / (2.0 * n);
        self.stats
    }
}

/// The soak of one controller.
#[derive(Debug, Clone, PartialEq)]
pub struct SoakRun {
    /// Controller.
    pub controller: Controller,
    /// Consecutive windows of `window_s`.
    pub windows: Vec<WindowStats>,
    /// Every value of every period finite.
    pub all_finite: bool,
    /// Wall time of this run \[s\].
    pub wall_s: f64,
    /// First-vs-last checks, as findings `soak.<id>` (enforced for `smc_ndo` only).
    pub checks: Vec<Finding>,
}

impl SoakRun {
    /// Whether every check holds.
    pub fn passed(&self) -> bool {
        self.all_finite && self.checks.iter().all(Finding::passed)
    }
}

/// The whole soak.
#[derive(Debug, Clone, PartialEq)]
pub struct SoakReport {
    /// Preset soaked.
    pub preset: String,
    /// The settings.
    pub section: SoakSection,
    /// Control period \[s\].
    pub period_s: f64,
    /// One run per controller.
    pub runs: Vec<SoakRun>,
    /// Wall time of all runs on the rayon pool \[s\].
    pub wall_s: f64,
}

impl SoakReport {
    /// Every run's checks, and one `soak.all_finite` finding per run.
    pub fn findings(&self) -> Vec<Finding> {
        let mut out = Vec::new();
        for r in &self.runs {
            let finite = Finding::new(
                "soak.all_finite",
                "every value of every period finite",
                r.all_finite,
            )
            .on(&self.preset)
            .of(r.controller)
            .with_detail(if r.all_finite {
                "all finite"
            } else {
                "a non-finite value"
            });
            let enforce = |f: Finding| {
                if r.controller == Controller::SmcNdo {
                    f
                } else {
                    f.reported_only()
                }
            };
            out.push(enforce(finite));
            out.extend(r.checks.iter().cloned().map(enforce));
        }
        out
    }
}

/// The last window's `last` against the first's `first`: at most `tol` × (growth only;
/// a smaller value is an improvement).
fn ratio_check(id: &str, name: &str, first: f64, last: f64, tol: f64) -> Finding {
    let r = last / first;
    // NaN ratios (0/0 on a zero signal) count as stable only if both are exactly 0.
    Finding::new(
        format!("soak.{id}"),
        name,
        r <= tol || (first == 0.0 && last == 0.0),
    )
    .with_detail(format!(
        "first {first:.4e}, last {last:.4e}, ratio {r:.3} (allowed ≤ {tol})"
    ))
}

fn checks(first: &WindowStats, last: &WindowStats, observer: bool) -> Vec<Finding> {
    let mut c = vec![
        ratio_check(
            "deviation_rms",
            "deviation RMS",
            first.dev_rms,
            last.dev_rms,
            RMS_RATIO,
        ),
        ratio_check(
            "deviation_max",
            "deviation max",
            first.dev_max,
            last.dev_max,
            MAX_RATIO,
        ),
    ];
    if observer {
        for (i, wheel) in ["right", "left"].iter().enumerate() {
            let shift = (last.d_hat_mean[i] - first.d_hat_mean[i]).abs();
            let allowed = MEAN_SHIFT * first.d_hat_rms[i];
            c.push(
                Finding::new(
                    format!("soak.d_hat_mean_{wheel}"),
                    format!("d̂ mean ({wheel})"),
                    shift <= allowed,
                )
                .with_detail(format!(
                    "first {:.4}, last {:.4} rad/s², shift {shift:.4} (allowed {allowed:.4} = \
                     {MEAN_SHIFT} × first RMS)",
                    first.d_hat_mean[i], last.d_hat_mean[i]
                )),
            );
            c.push(ratio_check(
                &format!("d_hat_rms_{wheel}"),
                &format!("d̂ RMS ({wheel})"),
                first.d_hat_rms[i],
                last.d_hat_rms[i],
                RMS_RATIO,
            ));
        }
    }
    let growth = [
        ("w_max", "max |w|", first.w_max, last.w_max),
        ("d_hat_max", "max |d̂|", first.d_hat_max, last.d_hat_max),
        ("s_max", "max |s|", first.s_max, last.s_max),
        (
            "torque_unsat_max",
            "max |τ before clamp|",
            first.torque_unsat_max,
            last.torque_unsat_max,
        ),
        (
            "e_theta_max",
            "max |e_θ|",
            first.e_theta_max,
            last.e_theta_max,
        ),
    ];
    for (id, name, a, b) in growth {
        if id == "d_hat_max" && !observer {
            continue;
        }
        c.push(ratio_check(
            &format!("{id}_growth"),
            &format!("{name} (growth)"),
            a,
            b,
            MAX_RATIO,
        ));
    }
    c
}

fn soak_one(
    plan: &Plan,
    controller: Controller,
    section: &SoakSection,
    bar: &ProgressBar,
) -> Result<Option<SoakRun>, LoopError> {
    let Some(preset) = plan.presets.first() else {
        return Ok(None);
    };
    let Some((_, law)) = preset.laws.iter().find(|(c, _)| *c == controller) else {
        return Ok(None);
    };
    let started = Instant::now();
    let mut setup = preset.setup.clone();
    let period = setup.period_s;
    setup.steps = (section.duration_s / period).round() as usize;
    setup.plant.sensor.speed_noise = Some(ndo_smc_plant::SpeedNoiseConfig {
        std_dev: section.noise_std_dev,
        seed: section.noise_seed,
    });
    let per_window = (section.window_s / period).round() as usize;
    // The bar counts simulated seconds (whole ones, so it is updated once per second).
    let per_tick = (1.0 / period).round().max(1.0) as usize;
    // The metrics window of spec §5: the start transient (t < 5 s) is not compared.
    let k0 = libm::ceil(METRICS_WINDOW_START_S / period - 1e-9).max(0.0) as usize;
    let mut stepper = LoopStepper::new(&setup)?;
    let mut law = law.instantiate();
    let mut windows = Vec::new();
    let mut sums = Sums::default();
    let mut all_finite = true;
    for k in 0..setup.steps {
        let p = stepper.step(law.as_mut(), &mut NoHook);
        if (k + 1) % per_tick == 0 {
            bar.inc(1);
        }
        let r = &p.row;
        let dev = libm::hypot(r.x - r.x_r, r.y - r.y_r);
        all_finite &= dev.is_finite()
            && [r.w, r.torque, r.torque_unsat, r.s, r.d, r.d_hat]
                .iter()
                .flatten()
                .all(|x| x.is_finite())
            && r.e_theta.is_finite();
        if k >= k0 {
            let s = &mut sums;
            s.n += 1;
            s.dev2 += dev * dev;
            s.stats.dev_max = s.stats.dev_max.max(dev);
            for i in 0..2 {
                s.d_hat[i] += r.d_hat[i];
                s.d_hat2[i] += r.d_hat[i] * r.d_hat[i];
                let e = r.d[i] - r.d_hat[i];
                s.err2 += e * e;
                s.stats.w_max = s.stats.w_max.max(r.w[i].abs());
                s.stats.d_hat_max = s.stats.d_hat_max.max(r.d_hat[i].abs());
                s.stats.s_max = s.stats.s_max.max(r.s[i].abs());
                s.stats.torque_unsat_max = s.stats.torque_unsat_max.max(r.torque_unsat[i].abs());
                s.sat += usize::from(r.saturated[i]);
            }
            s.stats.e_theta_max = s.stats.e_theta_max.max(r.e_theta.abs());
        }
        if (k + 1) % per_window == 0 {
            let w = (k + 1) / per_window - 1;
            let mut done = std::mem::take(&mut sums).finish();
            done.span_s = [(w * per_window) as f64 * period, (k + 1) as f64 * period];
            windows.push(done);
        }
    }
    let end = stepper.plant().state();
    all_finite &= [end.x, end.y, end.theta, end.w[0], end.w[1]]
        .iter()
        .all(|x| x.is_finite());
    let checks = match (windows.first(), windows.last()) {
        (Some(a), Some(b)) if windows.len() >= 2 => checks(a, b, controller.has_observer())
            .into_iter()
            .map(|f| f.on(&preset.name).of(controller))
            .collect(),
        _ => Vec::new(),
    };
    Ok(Some(SoakRun {
        controller,
        windows,
        all_finite,
        wall_s: started.elapsed().as_secs_f64(),
        checks,
    }))
}

/// Soaks every controller of `section` that the plan runs, on its first preset, in
/// parallel; `None` when the plan has no preset.
pub fn run_soak(plan: &Plan, section: &SoakSection) -> Result<Option<SoakReport>, LoopError> {
    let Some(preset) = plan.presets.first() else {
        return Ok(None);
    };
    let started = Instant::now();
    let ticks = (section.duration_s.floor() as u64) * section.controllers.len() as u64;
    let bar = progress::bar(ticks, "soak [s]");
    let runs: Vec<Result<Option<SoakRun>, LoopError>> = section
        .controllers
        .par_iter()
        .map(|&c| soak_one(plan, c, section, &bar))
        .collect();
    bar.finish_and_clear();
    let mut out = Vec::new();
    for r in runs {
        if let Some(r) = r? {
            out.push(r);
        }
    }
    Ok(Some(SoakReport {
        preset: preset.name.clone(),
        section: section.clone(),
        period_s: preset.setup.period_s,
        runs: out,
        wall_s: started.elapsed().as_secs_f64(),
    }))
}

#[cfg(test)]
mod tests;
