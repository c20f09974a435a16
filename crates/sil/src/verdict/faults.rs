//! The fault cases of a scenario, run and judged: one closed-loop run per case ×
//! controller × preset, plus one fault-free run per controller × preset judged on the
//! same windows (so a criterion a controller misses without any fault is visible).
//!
//! Criteria per run (`docs/sil.md`, *Faults*): every value finite; commanded torque within
//! the nominal limit and applied torque within the actuator's (possibly reduced) limit;
//! the deviation back under [`DEVIATION_LIMIT_M`] within the case's `recovery_s` after
//! the fault ends and under it from then to the end of the run. Statistics are streamed.

use super::finding::Finding;
use crate::controller::Controller;
use crate::plan::Plan;
use crate::progress;
use crate::scenario::{FaultSpec, FaultTiming};
use crate::sim::closed_loop::{LoopError, LoopHook, LoopSetup, LoopStepper, NoHook, Period};
use crate::sim::inject::FaultInjector;
use crate::sim::law::LawFactory;
use rayon::prelude::*;

/// The deviation a run must be back under after a fault \[m\] (5 mm).
pub const DEVIATION_LIMIT_M: f64 = 5e-3;

/// What one run did around one fault case's windows.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunStats {
    /// Every number of every period (trace row, observation, output) was finite.
    pub all_finite: bool,
    /// Largest deviation from the fault's start to the end of the run \[m\].
    pub peak_deviation_m: f64,
    /// When it occurred \[s\].
    pub peak_deviation_t_s: f64,
    /// Time from the fault's end until the deviation is under the limit for good \[s\];
    /// `None` when it is over the limit at the end of the run.
    pub recovery_s: Option<f64>,
    /// Largest |commanded torque| from the fault's start to the end \[N m\].
    pub peak_command_nm: f64,
    /// Largest |applied torque| from the fault's start to the end \[N m\].
    pub peak_applied_nm: f64,
    /// (period, wheel) pairs from the fault's start on whose command the actuator clipped
    /// (|command| above its limit: the controller asked for more than it got).
    pub clipped: usize,
    /// Commanded torque within the nominal limit and applied torque within the
    /// actuator's limit at every period.
    pub torque_within_limits: bool,
    /// Periods in which the controller rejected an input (core `InputFault`).
    pub flagged_periods: usize,
    /// Periods in which the controller did not run (overrun).
    pub held_periods: usize,
}

impl RunStats {
    /// Whether the run meets every criterion with recovery limit `recovery_s` \[s\].
    pub fn passes(&self, recovery_s: f64) -> bool {
        self.all_finite
            && self.torque_within_limits
            && self.recovery_s.is_some_and(|r| r <= recovery_s + 1e-9)
    }
}

/// One row of the Faults section: a case × controller × preset.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultOutcome {
    /// Preset name.
    pub preset: String,
    /// Controller.
    pub controller: Controller,
    /// The case as written in the scenario.
    pub spec: FaultSpec,
    /// The run with the fault.
    pub faulted: RunStats,
    /// The fault-free run, judged on the same windows.
    pub clean: RunStats,
}

impl FaultOutcome {
    /// Whether the faulted run meets the case's criteria.
    pub fn passed(&self) -> bool {
        self.faulted.passes(self.spec.recovery_s)
    }
}

/// Streams the statistics of one run for one case's windows.
#[derive(Debug, Clone)]
struct Judge {
    timing: FaultTiming,
    period_s: f64,
    nominal_limit: f64,
    stats: RunStats,
    /// Last period at or after the fault's end with the deviation over the limit.
    last_over: Option<usize>,
    last_k: usize,
}

fn finite_period(p: &Period) -> bool {
    let r = &p.row;
    let o = &p.out;
    let scalars = [
        r.x, r.y, r.theta, r.x_r, r.y_r, r.theta_r, r.e_x, r.e_y, r.e_theta,
    ];
    let pairs = [r.w, r.w_ref, r.torque, r.torque_unsat, r.s, r.d, r.d_hat];
    let record = [
        o.record.torque,
        o.record.torque_unsat,
        o.record.s,
        o.record.d_hat,
        o.wheel_ref.w_ref,
        o.wheel_ref.w_ref_dot,
    ];
    scalars.iter().all(|x| x.is_finite())
        && pairs.iter().flatten().all(|x| x.is_finite())
        && record
            .iter()
            .all(|w| w.right.is_finite() && w.left.is_finite())
        && [o.wheel_ref.v_d, o.wheel_ref.omega_d]
            .iter()
            .all(|x| x.is_finite())
}

impl Judge {
    fn new(timing: FaultTiming, period_s: f64, nominal_limit: f64) -> Self {
        Self {
            timing,
            period_s,
            nominal_limit,
            stats: RunStats {
                all_finite: true,
                torque_within_limits: true,
                ..RunStats::default()
            },
            last_over: None,
            last_k: 0,
        }
    }

    /// One period `p`, after which the actuator delivers at most `actuator_limit` \[N m\].
    fn feed(&mut self, p: &Period, actuator_limit: f64) {
        let s = &mut self.stats;
        let k = p.obs.k;
        self.last_k = k;
        s.all_finite &= finite_period(p);
        let cmd = p.out.record.torque;
        let cmd = f64::from(cmd.right.abs().max(cmd.left.abs()));
        let applied = p.row.torque[0].abs().max(p.row.torque[1].abs());
        // NaN compares false: a NaN torque fails the check.
        s.torque_within_limits &= cmd <= self.nominal_limit && applied <= actuator_limit;
        s.flagged_periods += usize::from(!p.fault.is_empty());
        s.held_periods += usize::from(!p.ran);
        let dev = libm::hypot(p.row.x - p.row.x_r, p.row.y - p.row.y_r);
        if k >= self.timing.start_k {
            if dev > s.peak_deviation_m {
                s.peak_deviation_m = dev;
                s.peak_deviation_t_s = k as f64 * self.period_s;
            }
            s.peak_command_nm = s.peak_command_nm.max(cmd);
            s.peak_applied_nm = s.peak_applied_nm.max(applied);
            let c = p.out.record.torque;
            s.clipped += [c.right, c.left]
                .iter()
                .filter(|t| f64::from(t.abs()) > actuator_limit)
                .count();
        }
        if k >= self.timing.end_k && (dev >= DEVIATION_LIMIT_M || dev.is_nan()) {
            self.last_over = Some(k);
        }
    }

    fn finish(mut self) -> RunStats {
        self.stats.recovery_s = match self.last_over {
            None => Some(0.0),
            Some(k) if k == self.last_k => None,
            Some(k) => Some((k + 1 - self.timing.end_k) as f64 * self.period_s),
        };
        self.stats
    }
}

/// Runs `law` on `setup` with `hook`, feeding every period to every judge.
fn judged_run(
    setup: &LoopSetup,
    law: &LawFactory,
    hook: &mut dyn LoopHook,
    judges: &mut [Judge],
) -> Result<(), LoopError> {
    let mut stepper = LoopStepper::new(setup)?;
    let mut law = law.instantiate();
    for _ in 0..setup.steps {
        let p = stepper.step(law.as_mut(), hook);
        let limit = stepper.plant().torque_limit();
        for j in judges.iter_mut() {
            j.feed(&p, limit);
        }
    }
    let end = stepper.plant().state();
    let finite_end = [end.x, end.y, end.theta, end.w[0], end.w[1]]
        .iter()
        .all(|x| x.is_finite());
    for j in judges.iter_mut() {
        j.stats.all_finite &= finite_end;
    }
    Ok(())
}

/// Every fault case of the plan's scenario for each of `controllers` that the plan runs,
/// on every preset; in preset, case, controller order.
pub fn run_faults(plan: &Plan, controllers: &[Controller]) -> Result<Vec<FaultOutcome>, LoopError> {
    let faults = &plan.scenario.faults;
    let mut jobs = Vec::new();
    for (pi, p) in plan.presets.iter().enumerate() {
        for (li, (c, _)) in p.laws.iter().enumerate() {
            if controllers.contains(c) {
                jobs.push((pi, li, None));
                jobs.extend((0..faults.len()).map(|f| (pi, li, Some(f))));
            }
        }
    }
    let bar = progress::bar(jobs.len() as u64, "faults");
    let results: Vec<Result<Vec<RunStats>, LoopError>> = jobs
        .par_iter()
        .map(|&(pi, li, case)| {
            let _done = progress::IncOnDrop(&bar);
            let p = &plan.presets[pi];
            let setup = &p.setup;
            let judge = |f: &FaultSpec| {
                Judge::new(
                    f.timing(setup.period_s),
                    setup.period_s,
                    setup.plant.robot.torque_limit,
                )
            };
            let law = &p.laws[li].1;
            match case {
                None => {
                    let mut judges: Vec<Judge> = faults.iter().map(judge).collect();
                    judged_run(setup, law, &mut NoHook, &mut judges)?;
                    Ok(judges.into_iter().map(Judge::finish).collect())
                }
                Some(f) => {
                    let mut judges = [judge(&faults[f])];
                    let mut hook = FaultInjector::new(&faults[f], setup.period_s).on_encoder(
                        setup
                            .plant
                            .sensor
                            .encoder
                            .as_ref()
                            .map(|e| e.counts_per_rev),
                    );
                    judged_run(setup, law, &mut hook, &mut judges)?;
                    Ok(judges.into_iter().map(Judge::finish).collect())
                }
            }
        })
        .collect();
    bar.finish_and_clear();
    let mut clean: Vec<RunStats> = Vec::new();
    let mut out = Vec::new();
    for (&(pi, li, case), r) in jobs.iter().zip(results) {
        let r = r?;
        let p = &plan.presets[pi];
        match case {
            None => clean = r,
            Some(f) => out.push(FaultOutcome {
                preset: p.name.clone(),
                controller: p.laws[li].0,
                spec: faults[f].clone(),
                faulted: r[0],
                clean: clean[f],
            }),
        }
    }
    out.sort_by_key(|o| {
        let pi = plan.presets.iter().position(|p| p.name == o.preset);
        let fi = faults.iter().position(|f| f.name == o.spec.name);
        (pi, fi, o.controller)
    });
    Ok(out)
}

/// One finding per outcome, `fault.<case>` on its preset and controller. SMC-NDO passing
/// every fault case is the product claim, so only the `smc_ndo` findings are enforced;
/// the baselines' are reported.
pub fn findings(outcomes: &[FaultOutcome]) -> Vec<Finding> {
    outcomes
        .iter()
        .map(|o| {
            let f = Finding::new(
                format!("fault.{}", o.spec.name),
                format!("recovers from fault `{}`", o.spec.name),
                o.passed(),
            )
            .on(&o.preset)
            .of(o.controller)
            .with_detail(verdict_detail(o));
            if o.controller == Controller::SmcNdo {
                f
            } else {
                f.reported_only()
            }
        })
        .collect()
}

/// A recovery time \[s\] as the report shows it.
pub fn recovery(r: Option<f64>) -> String {
    match r {
        Some(r) => format!("{r:.3}"),
        None => "not recovered".to_string(),
    }
}

/// Why a run passes or fails, in a few words.
pub fn verdict_detail(o: &FaultOutcome) -> String {
    let s = &o.faulted;
    let mut why = Vec::new();
    if !s.all_finite {
        why.push("non-finite value".to_string());
    }
    if !s.torque_within_limits {
        why.push(format!(
            "torque beyond limit ({:.3} N m)",
            s.peak_command_nm
        ));
    }
    match s.recovery_s {
        None => why.push(format!(
            "deviation over {} mm at the end of the run",
            DEVIATION_LIMIT_M * 1e3
        )),
        Some(r) if r > o.spec.recovery_s + 1e-9 => {
            why.push(format!("recovery {r:.3} s > {} s", o.spec.recovery_s))
        }
        Some(_) => {}
    }
    if why.is_empty() {
        "all criteria met".to_string()
    } else {
        why.join("; ")
    }
}

#[cfg(test)]
mod tests;
