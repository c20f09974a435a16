//! The closed loop of spec §4: one controller against the plant, sample → compute → apply.
//!
//! Per period k (both loops at the same rate, no added delay):
//! 1. t = k·T_s; the reference (x_r, y_r, θ_r, v_r, ω_r) in `f64`, then `f32`;
//! 2. measured wheel speeds `plant.measure()` and the true pose, to `f32`;
//! 3. the controller's step ([`ControlLaw::step`]): outer loop, then velocity law;
//! 4. its applied torque goes to the plant for one RK4 step (zero-order hold);
//! 5. the trace row records the period-start values, with d and the region from the
//!    plant's [`StepInfo`](ndo_smc_plant::StepInfo) (also at the period start).

use crate::law::{ControlLaw, ControlOutput, Observation};
use crate::scenario::{CircleReference, ReferencePoint};
use crate::trace::{Trace, TraceError, TraceRow};
use ndo_smc::{Pose, ReferenceState, Wheels};
use ndo_smc_plant::{ConfigError, NoiseTable, Plant, PlantConfig, RobotState};

/// Everything that defines one closed-loop run apart from the controller.
#[derive(Debug, Clone)]
pub struct LoopSetup {
    /// The plant (robot, terrain, sensors, motor).
    pub plant: PlantConfig,
    /// Terrain noise, shared by every controller of a scenario.
    pub noise: NoiseTable,
    /// Control period T_s \[s\].
    pub period_s: f64,
    /// Number of periods.
    pub steps: usize,
    /// The reference trajectory.
    pub reference: CircleReference,
    /// X₀.
    pub initial: RobotState,
}

/// Why a run could not start (the loop itself cannot fail).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LoopError {
    /// The plant rejected its configuration.
    #[error("plant: {0}")]
    Plant(#[from] ConfigError),
    /// The trace rejected the period.
    #[error(transparent)]
    Trace(#[from] TraceError),
}

#[allow(clippy::cast_possible_truncation)] // f64 → f32 round-to-nearest is the intent
fn f32_of(x: f64) -> f32 {
    x as f32
}

/// The reference point as the controller sees it.
pub fn reference_state(r: &ReferencePoint) -> ReferenceState {
    ReferenceState {
        pose: Pose {
            x: f32_of(r.x),
            y: f32_of(r.y),
            theta: f32_of(r.theta),
        },
        v: f32_of(r.v),
        omega: f32_of(r.omega),
    }
}

fn f64_pair(w: Wheels<f32>) -> [f64; 2] {
    [f64::from(w.right), f64::from(w.left)]
}

/// A run in progress: the plant and the trace so far, advanced one period at a time.
#[derive(Debug)]
pub struct LoopRun<'a> {
    setup: &'a LoopSetup,
    plant: Plant,
    trace: Trace,
}

impl<'a> LoopRun<'a> {
    /// A run at k = 0 (X₀, empty trace with room for `setup.steps` rows).
    ///
    /// `has_observer` marks the trace's d̂ column as meaningful.
    pub fn new(setup: &'a LoopSetup, has_observer: bool) -> Result<Self, LoopError> {
        let plant = Plant::with_noise(
            &setup.plant,
            setup.period_s,
            setup.noise.clone(),
            setup.initial,
        )?;
        let trace = Trace::with_capacity(setup.period_s, has_observer, setup.steps)?;
        Ok(Self {
            setup,
            plant,
            trace,
        })
    }

    /// One period k: reference, measurement, `law`, plant step, trace row; returns what
    /// the controller saw and produced.
    pub fn step(&mut self, law: &mut dyn ControlLaw) -> (Observation, ControlOutput) {
        let k = self.plant.period_index();
        let t = k as f64 * self.setup.period_s;
        let r = self.setup.reference.at(t);
        let w = self.plant.measure();
        let x = *self.plant.state();
        let obs = Observation {
            k,
            reference: reference_state(&r),
            pose: Pose {
                x: f32_of(x.x),
                y: f32_of(x.y),
                theta: f32_of(x.theta),
            },
            w: Wheels::new(f32_of(w[0]), f32_of(w[1])),
        };
        let out = law.step(&obs);
        let info = self.plant.step(f64_pair(out.record.torque));
        let e = out.wheel_ref.error;
        self.trace.push(&TraceRow {
            x: x.x,
            y: x.y,
            theta: x.theta,
            x_r: r.x,
            y_r: r.y,
            theta_r: r.theta,
            w,
            w_ref: f64_pair(out.wheel_ref.w_ref),
            torque: info.applied_torque,
            torque_unsat: f64_pair(out.record.torque_unsat),
            s: f64_pair(out.record.s),
            d: info.disturbance,
            d_hat: f64_pair(out.record.d_hat),
            region: info.region,
            e_x: f64::from(e.x),
            e_y: f64::from(e.y),
            e_theta: f64::from(e.theta),
            saturated: out.record.saturated.into_array(),
        });
        (obs, out)
    }

    /// The trace recorded so far.
    pub fn into_trace(self) -> Trace {
        self.trace
    }
}

/// Runs `law` for `setup.steps` periods; `tap` sees every observation and output
/// (for recording controller inputs); returns the trace.
///
/// `has_observer` marks the trace's d̂ column as meaningful.
pub fn simulate_with(
    setup: &LoopSetup,
    law: &mut dyn ControlLaw,
    has_observer: bool,
    mut tap: impl FnMut(&Observation, &ControlOutput),
) -> Result<Trace, LoopError> {
    let mut run = LoopRun::new(setup, has_observer)?;
    for _ in 0..setup.steps {
        let (obs, out) = run.step(law);
        tap(&obs, &out);
    }
    Ok(run.into_trace())
}

/// [`simulate_with`] without a tap.
pub fn simulate(
    setup: &LoopSetup,
    law: &mut dyn ControlLaw,
    has_observer: bool,
) -> Result<Trace, LoopError> {
    simulate_with(setup, law, has_observer, |_, _| {})
}

#[cfg(test)]
mod tests;
