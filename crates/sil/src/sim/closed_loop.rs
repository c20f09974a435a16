//! The closed loop of spec §4: one controller against the plant, sample → compute → apply.
//!
//! Per period k (both loops at the same rate, no added delay):
//! 1. t = k·T_s; the reference (x_r, y_r, θ_r, v_r, ω_r) in `f64`, then `f32`;
//! 2. measured wheel speeds `plant.measure()` and the true pose, to `f32`;
//! 3. the controller's step ([`ControlLaw::step`]): outer loop, then velocity law;
//! 4. its applied torque goes to the plant for one RK4 step (zero-order hold);
//! 5. the trace row records the period-start values, with d and the region from the
//!    plant's [`StepInfo`](ndo_smc_plant::StepInfo) (also at the period start).

pub use super::path::{heading_f32, reference_state};

use super::path::{Trajectory, f32_of};
use crate::sim::law::{ControlLaw, ControlOutput, Observation};
use crate::sim::trace::{Trace, TraceError, TraceRow};
use ndo_smc::{EdgeTimes, InputFault, Pose, Wheels};
use ndo_smc_plant::{ConfigError, NoiseTable, Plant, PlantConfig, RobotState, SpeedNoiseTable};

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
    pub reference: Trajectory,
    /// X₀.
    pub initial: RobotState,
    /// The wheel-speed noise precomputed: a cache, read only when made for
    /// `plant.sensor.speed_noise` (the same bits as drawing it); `None` draws it.
    pub speed_noise: Option<SpeedNoiseTable>,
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

fn f64_pair(w: Wheels<f32>) -> [f64; 2] {
    [f64::from(w.right), f64::from(w.left)]
}

/// Changes to a run between periods: faults in the plant, the sensor or the timing.
///
/// Every method has a default that changes nothing, so [`NoHook`] is the plain loop of
/// spec §4 (the same bits as without a hook).
pub trait LoopHook {
    /// Before period k is measured: may change the plant (traction, torque limit, payload).
    fn before_period(&mut self, k: usize, plant: &mut Plant) {
        let _ = (k, plant);
    }
    /// The wheel speeds the controller sees in period k, from the sensor reading `w` \[rad/s\].
    fn measurement(&mut self, k: usize, w: [f64; 2]) -> [f64; 2] {
        let _ = k;
        w
    }
    /// The encoder counters the controller sees in period k, from the plant's `counts`
    /// (only called when an encoder is fitted).
    fn counts(&mut self, k: usize, counts: [u32; 2]) -> [u32; 2] {
        let _ = k;
        counts
    }
    /// Whether the controller runs in period k; `false` is an overrun: the law is not
    /// called and its previous output (torque) is applied again. Period 0 always runs.
    fn controller_runs(&mut self, k: usize) -> bool {
        let _ = k;
        true
    }
}

/// The hook that changes nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoHook;

impl LoopHook for NoHook {}

/// What one period of a run saw and did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Period {
    /// What the controller saw (the measurement after any sensor fault).
    pub obs: Observation,
    /// What the controller produced (the held output in an overrun).
    pub out: ControlOutput,
    /// The trace row of the period.
    pub row: TraceRow,
    /// Whether the controller ran (false: overrun).
    pub ran: bool,
    /// The inputs the controller rejected in this period ([`InputFault::NONE`] if none, or
    /// if it did not run).
    pub fault: InputFault,
}

/// The closed loop without a trace: the plant, advanced one period at a time. For long
/// runs that keep statistics instead of rows (the soak), and under [`LoopRun`].
#[derive(Debug)]
pub struct LoopStepper<'a> {
    setup: &'a LoopSetup,
    plant: Plant,
    last: Option<ControlOutput>,
}

impl<'a> LoopStepper<'a> {
    /// A run at k = 0 (X₀).
    pub fn new(setup: &'a LoopSetup) -> Result<Self, LoopError> {
        let mut plant = Plant::with_noise(
            &setup.plant,
            setup.period_s,
            setup.noise.clone(),
            setup.initial,
        )?;
        if let Some(table) = &setup.speed_noise {
            // A table made for other noise is not read: the plant draws its own.
            plant.use_speed_noise_table(table);
        }
        Ok(Self {
            setup,
            plant,
            last: None,
        })
    }

    /// The plant (its state is that at the start of the next period).
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// One period k: hook, reference, measurement, `law` (unless overrun), plant step.
    pub fn step(&mut self, law: &mut dyn ControlLaw, hook: &mut dyn LoopHook) -> Period {
        let k = self.plant.period_index();
        hook.before_period(k, &mut self.plant);
        let (r, reference) = self.setup.reference.at_period(k, self.setup.period_s);
        let w = hook.measurement(k, self.plant.measure());
        let counts = self
            .plant
            .encoder_counts()
            .map(|c| Wheels::from(hook.counts(k, c)));
        let edges = self.plant.encoder_edge_times().map(|c| EdgeTimes {
            last_edge: Wheels::from(c.last_edge),
            now: c.now,
        });
        let x = *self.plant.state();
        let obs = Observation {
            k,
            reference,
            pose: Pose {
                x: f32_of(x.x),
                y: f32_of(x.y),
                theta: heading_f32(x.theta),
            },
            w: Wheels::new(f32_of(w[0]), f32_of(w[1])),
            counts,
            edges,
        };
        let (out, ran, fault) = match self.last {
            Some(held) if !hook.controller_runs(k) => (held, false, InputFault::NONE),
            _ => {
                let out = law.step(&obs);
                (out, true, law.input_fault())
            }
        };
        self.last = Some(out);
        let info = self.plant.step(f64_pair(out.record.torque));
        let e = out.wheel_ref.error;
        let row = TraceRow {
            x: x.x,
            y: x.y,
            theta: x.theta,
            x_r: r.x,
            y_r: r.y,
            theta_r: r.theta,
            w: out.w_estimate.map_or(w, f64_pair),
            w_true: x.w,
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
        };
        Period {
            obs,
            out,
            row,
            ran,
            fault,
        }
    }
}

/// A run in progress: the plant and the trace so far, advanced one period at a time.
#[derive(Debug)]
pub struct LoopRun<'a> {
    stepper: LoopStepper<'a>,
    trace: Trace,
}

impl<'a> LoopRun<'a> {
    /// A run at k = 0 (X₀, empty trace with room for `setup.steps` rows).
    ///
    /// `has_observer` marks the trace's d̂ column as meaningful.
    pub fn new(setup: &'a LoopSetup, has_observer: bool) -> Result<Self, LoopError> {
        Self::reusing(setup, has_observer, Trace::default())
    }

    /// [`LoopRun::new`] recording into `trace`'s memory (emptied first): a caller that
    /// runs many setups of one length allocates the columns once.
    pub fn reusing(
        setup: &'a LoopSetup,
        has_observer: bool,
        mut trace: Trace,
    ) -> Result<Self, LoopError> {
        let stepper = LoopStepper::new(setup)?;
        trace.reset(setup.period_s, has_observer)?;
        trace.reserve(setup.steps);
        Ok(Self { stepper, trace })
    }

    /// One period k: reference, measurement, `law`, plant step, trace row; returns what
    /// the controller saw and produced.
    pub fn step(&mut self, law: &mut dyn ControlLaw) -> (Observation, ControlOutput) {
        self.step_with_hook(law, &mut NoHook)
    }

    /// [`LoopRun::step`] with faults from `hook`.
    pub fn step_with_hook(
        &mut self,
        law: &mut dyn ControlLaw,
        hook: &mut dyn LoopHook,
    ) -> (Observation, ControlOutput) {
        let p = self.stepper.step(law, hook);
        self.trace.push(&p.row);
        self.trace.rejected.record(p.obs.k, p.fault);
        (p.obs, p.out)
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
    tap: impl FnMut(&Observation, &ControlOutput),
) -> Result<Trace, LoopError> {
    Ok(run_to_end(LoopRun::new(setup, has_observer)?, law, tap))
}

/// [`simulate`] recording into `trace`'s memory (see [`LoopRun::reusing`]); the same bits.
pub fn simulate_reusing(
    setup: &LoopSetup,
    law: &mut dyn ControlLaw,
    has_observer: bool,
    trace: Trace,
) -> Result<Trace, LoopError> {
    Ok(run_to_end(
        LoopRun::reusing(setup, has_observer, trace)?,
        law,
        |_, _| {},
    ))
}

fn run_to_end(
    mut run: LoopRun<'_>,
    law: &mut dyn ControlLaw,
    mut tap: impl FnMut(&Observation, &ControlOutput),
) -> Trace {
    for _ in 0..run.stepper.setup.steps {
        let (obs, out) = run.step(law);
        tap(&obs, &out);
    }
    run.into_trace()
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
