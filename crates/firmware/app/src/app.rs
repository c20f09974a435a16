//! The control tick: encoders → safety → velocity law → motor map → bridges. The
//! commands between ticks are in `commands`, the state's accessors in `state`.

mod commands;
mod state;

use ndo_smc::{
    EdgeTimes, EstimatorState, NominalModel, Scalar, SmcConfig, SmcState, TorqueRange,
    VelocityInput, Wheels,
};

use crate::encoder::Encoder;
use crate::error::{in_unit_range, positive};
use crate::reference::{ReferenceLimits, ReferenceState};
use crate::safety::{DirectionModel, SafetyLimits, Streak};
use crate::{
    AppError, AppField, AppParams, Command, DriveOutput, Hardware, LinkLoss, Mode, MotorMap,
    SafeOutput, TickRecord,
};

/// Shortest control period: 100 µs (10 kHz) \[s\].
pub const MIN_PERIOD_S: f32 = 1.0e-4;
/// Longest control period: 100 ms (10 Hz) \[s\].
pub const MAX_PERIOD_S: f32 = 0.1;
/// Longest command timeout \[s\]: well inside the 2³¹ µs half-range of the clock.
pub const MAX_COMMAND_TIMEOUT_S: f32 = 1000.0;
/// Largest count change per period the over-speed limit may allow \[counts\]: a quarter
/// of the 16-bit range, so that a wheel trips (on the estimate, or on a count change of
/// twice the limit) before its count difference can alias.
pub const MAX_COUNTS_PER_PERIOD: f32 = 16_384.0;
/// Largest open-loop torque magnitude \[N m\] (commissioning, [`Command::OpenLoop`]), also
/// held to the robot's torque limits: a third of the default 3 N m limit, enough to
/// turn a wheel against its gearbox, and with the default motor 1 V (4 % duty), so a
/// wheel driven the wrong way by a swapped lead does not get far before the host or the
/// time limit stops it.
pub const OPEN_LOOP_TORQUE_MAX: f32 = 1.0;
/// Longest open-loop test \[s\]: the drive returns to disarmed on its own this long
/// after it entered open loop, whatever the host keeps sending.
pub const OPEN_LOOP_MAX_S: f32 = 5.0;
/// [`OPEN_LOOP_MAX_S`] \[µs\].
const OPEN_LOOP_MAX_US: u32 = 5_000_000;

/// Validated configuration of the whole drive (immutable in the loop). `S` is the
/// scalar of the velocity law and of the speed estimator: `f32` (default) or, with
/// `fixed-point`, `I16F16`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AppConfig<S = f32> {
    smc: SmcConfig<S>,
    encoder: Encoder<S>,
    motor: MotorMap,
    motor_sign: Wheels<f32>,
    /// Largest open-loop torque per wheel \[N m\]: [`OPEN_LOOP_TORQUE_MAX`] within the
    /// robot's limits.
    open_loop_limit: Wheels<f32>,
    polarity_confirmed: bool,
    reference: ReferenceLimits,
    safety: SafetyLimits,
    safe_output: SafeOutput,
    link_loss: LinkLoss,
    period_s: f32,
}

/// Mutable state of the drive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AppState<S = f32> {
    mode: Mode,
    counts: Wheels<u16>,
    last_now_us: u32,
    estimator: EstimatorState<S, u16>,
    /// Torque the wheels got during the period now ending [N m]: the estimator's input.
    applied: Wheels<S>,
    /// The estimate of the last tick [rad/s], in the law's scalar.
    w: Wheels<S>,
    /// Counts each wheel moved in the last period.
    moved: Wheels<i32>,
    controller: SmcState<S>,
    reference: ReferenceState,
    stale_periods: Wheels<u32>,
    /// The direction check's streak per wheel.
    direction: Wheels<Streak>,
    off_periods: u32,
    last_duty: Wheels<f32>,
    last_w: Wheels<f32>,
    brake_override: bool,
    link_lost: bool,
    rejected_commands: u32,
    /// The open-loop test in progress, or the last one.
    open_loop: OpenLoopTest,
}

/// An open-loop test: its torque \[N m\], when it started and when the last `OpenLoop`
/// came \[µs\], and whether the link-loss stop now in force ended one (then the loop
/// does not hold zero whatever `safety.link_loss` says: its polarity was in question).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct OpenLoopTest {
    torque: Wheels<f32>,
    started_us: u32,
    last_us: u32,
    lost: bool,
}

impl<S: Scalar> AppConfig<S> {
    /// Validates every parameter and derives the coefficients.
    ///
    /// # Errors
    /// [`AppError`] naming the first offending field: the velocity law's own errors
    /// (robot, gains, observer, period) as [`AppError::Controller`]; the period outside
    /// [[`MIN_PERIOD_S`], [`MAX_PERIOD_S`]]; any motor, encoder (resolution, estimator
    /// bandwidth) or safety field that is not finite, not positive or outside its
    /// documented range.
    pub fn new(p: &AppParams) -> Result<Self, AppError> {
        let period = positive(p.period_s, AppField::Period)?;
        if !(f64::from(MIN_PERIOD_S)..=f64::from(MAX_PERIOD_S)).contains(&period) {
            return Err(AppError::OutOfRange(AppField::Period));
        }
        let model = NominalModel::new(&p.robot)?;
        let smc = SmcConfig::new(&model, &p.gains, p.observer.as_ref(), p.period_s)?;
        let motor = MotorMap::new(&p.motor)?;
        let encoder = Encoder::new(&p.encoder, &model, p.period_s)?;

        let s = &p.safety;
        let timeout = positive(s.command_timeout_s, AppField::CommandTimeout)?;
        if timeout < 2.0 * period || timeout > f64::from(MAX_COMMAND_TIMEOUT_S) {
            return Err(AppError::OutOfRange(AppField::CommandTimeout));
        }
        let decel = positive(s.timeout_decel, AppField::TimeoutDecel)?;
        let limit = positive(s.reference_limit, AppField::ReferenceLimit)?;
        positive(s.reference_rate_limit, AppField::ReferenceRateLimit)?;
        let over_speed = positive(s.over_speed, AppField::OverSpeed)?;
        let counts_at_over_speed = over_speed / f64::from(encoder.count_speed());
        if over_speed <= limit || counts_at_over_speed > f64::from(MAX_COUNTS_PER_PERIOD) {
            return Err(AppError::OutOfRange(AppField::OverSpeed));
        }
        // ≤ 2 · 16 384: the backstop on the raw count change.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // range checked
        let over_speed_counts = libm::ceil(2.0 * counts_at_over_speed) as u32;
        in_unit_range(s.stale_duty, motor.max_duty(), AppField::StaleDuty)?;
        let stale_periods = positive(s.stale_time_s, AppField::StaleTime)? / period;
        if !(2.0..=f64::from(u32::MAX)).contains(&stale_periods) {
            return Err(AppError::OutOfRange(AppField::StaleTime));
        }
        let tolerance = positive(s.period_tolerance, AppField::PeriodTolerance)?;
        if tolerance >= 1.0 {
            return Err(AppError::OutOfRange(AppField::PeriodTolerance));
        }
        let timing_periods = positive(s.timing_fault_time_s, AppField::TimingFaultTime)? / period;
        if !(2.0..=f64::from(u32::MAX)).contains(&timing_periods) {
            return Err(AppError::OutOfRange(AppField::TimingFaultTime));
        }
        // The period is ≤ 0.1 s, so every bound below is < 2·10⁵ µs.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // range checked
        let (timeout_us, stale_ticks, timing_ticks, period_us) = (
            libm::round(timeout * 1.0e6) as u32,
            libm::round(stale_periods) as u32,
            libm::round(timing_periods) as u32,
            (
                libm::floor(period * (1.0 - tolerance) * 1.0e6) as u32,
                libm::ceil(period * (1.0 + tolerance) * 1.0e6) as u32,
            ),
        );
        #[allow(clippy::cast_possible_truncation)] // rounding to f32 is the intent
        let decel_step = (decel * period) as f32;
        let m = model.inertia_inv();
        let direction = DirectionModel {
            // T_s·M_n⁻¹: the speed change per period per N m.
            gain: m.map(|row| row.map(|x| x * p.period_s)),
            viscous: p.robot.viscous_friction,
        };
        let sign = |invert: bool| if invert { -1.0 } else { 1.0 };
        let (lo, hi) = (p.robot.torque_min, p.robot.torque_max);
        let open_loop_limit = Wheels::new(
            OPEN_LOOP_TORQUE_MAX.min(hi.right).min(-lo.right),
            OPEN_LOOP_TORQUE_MAX.min(hi.left).min(-lo.left),
        )
        .map(|t| t.max(0.0));
        Ok(Self {
            smc,
            encoder,
            motor,
            motor_sign: Wheels::from(p.motor.invert).map(sign),
            open_loop_limit,
            polarity_confirmed: p.encoder.polarity_confirmed,
            reference: ReferenceLimits {
                limit: s.reference_limit,
                rate_limit: s.reference_rate_limit,
                timeout_us,
                decel: s.timeout_decel,
                decel_step,
            },
            safety: SafetyLimits {
                over_speed: s.over_speed,
                over_speed_counts,
                stale_duty: s.stale_duty,
                stale_ticks,
                period_us,
                timing_ticks,
                direction,
            },
            safe_output: s.safe_output,
            link_loss: s.link_loss,
            period_s: p.period_s,
        })
    }

    /// One control period: read the encoders and the clock, estimate the wheel speeds
    /// from the counts and the torque applied since the last tick, apply `commands`
    /// (those received since the last tick, in order; an `Option` or a drained queue),
    /// check for faults, run the velocity law on the estimate and write the bridges.
    /// Never fails and never panics; writes the outputs exactly once.
    pub fn tick<H: Hardware>(
        &self,
        state: &mut AppState<S>,
        hw: &mut H,
        commands: impl IntoIterator<Item = Command>,
    ) -> TickRecord {
        let counts = hw.read_encoders();
        let edges = hw.read_edge_times();
        let now = hw.now_us();
        let estimator = self.encoder.estimator();
        let forward = self.encoder.forward(counts);
        let estimate = match edges {
            Some(last_edge) => {
                let times = EdgeTimes { last_edge, now };
                estimator.step_timed(&mut state.estimator, forward, times, state.applied)
            }
            None => estimator.step(&mut state.estimator, forward, state.applied),
        };
        let w = estimate.w.map(S::to_f32);
        let w_before = state.last_w;
        let period_us = now.wrapping_sub(state.last_now_us);
        state.counts = counts;
        state.last_now_us = now;
        state.w = estimate.w;
        state.moved = estimate.counts_moved;
        state.last_w = w;

        for command in commands {
            // A refused command is counted in the state; the tick goes on.
            let _ = self.command(state, command);
        }
        if self.loop_runs(state) {
            // Stale on the counts themselves: the estimate of a dead encoder under torque
            // still moves (the observer's model), its count does not.
            let stale = self
                .safety
                .stale(&mut state.stale_periods, state.moved, state.last_duty);
            let timing = self.safety.timing(&mut state.off_periods, period_us);
            let over = self.safety.over_speed(w, state.moved);
            // Against the torque applied over the period just measured.
            let direction = self.safety.direction(
                &mut state.direction,
                w,
                w_before,
                state.applied.map(S::to_f32),
            );
            if let Some(fault) = over.or(direction).or(stale).or(timing) {
                state.mode = Mode::Faulted(fault);
                state.link_lost = false;
            }
        } else if state.mode == Mode::OpenLoop {
            // The direction check is what the open-loop test is there to replace: with the
            // polarity in question it would latch on the very wiring being looked for.
            let stale = self
                .safety
                .stale(&mut state.stale_periods, state.moved, state.last_duty);
            let timing = self.safety.timing(&mut state.off_periods, period_us);
            let over = self.safety.over_speed(w, state.moved);
            if let Some(fault) = over.or(stale).or(timing) {
                state.mode = Mode::Faulted(fault);
            } else if now.wrapping_sub(state.open_loop.started_us) >= OPEN_LOOP_MAX_US {
                state.mode = Mode::Disarmed;
            } else if now.wrapping_sub(state.open_loop.last_us) >= self.reference.timeout_us {
                state.mode = Mode::Disarmed;
                state.link_lost = true;
                state.open_loop.lost = true;
            }
        }
        let (w_ref, w_ref_dot) = state.reference.update(&self.reference, now);
        // Silence for the command timeout, then the ramp to zero, then a stop that
        // only `Arm` ends: a late reference must not move the robot again by itself.
        if state.mode == Mode::Running && state.reference.stopped() {
            state.mode = Mode::Disarmed;
            state.link_lost = true;
            state.open_loop.lost = false;
        }

        let mut record = TickRecord {
            w,
            w_ref,
            w_ref_dot,
            command_timed_out: state.reference.timed_out(),
            link_lost: state.link_lost,
            ..TickRecord::at_rest(state.mode, period_us, self.safe(state))
        };
        if self.loop_runs(state) {
            self.drive(state, &mut record);
        } else if state.mode == Mode::OpenLoop {
            self.open_loop(state, &mut record);
        }
        state.last_duty = record.duty;
        state.applied = self.applied(&record).map(S::from_f32);
        hw.write_outputs(record.output);
        record
    }

    /// The wheel torque \[N m\] the output of `record` gives until the next tick, for the
    /// estimator: what the motors deliver at the duty; braking shorts them (the
    /// back-EMF torque at zero volts); coasting gives none.
    fn applied(&self, record: &TickRecord) -> Wheels<f32> {
        match record.output {
            DriveOutput::Run(_) => record.torque_applied,
            DriveOutput::Brake => record.w.map(|w| self.motor.torque_at(0.0, w)),
            DriveOutput::Coast => Wheels::splat(0.0),
        }
    }

    /// The velocity law within what the motors can deliver at this speed, and the motor
    /// map.
    fn drive(&self, state: &mut AppState<S>, record: &mut TickRecord) {
        // The estimate as the estimator gave it; the references with the same f32 → S
        // conversion as the core's Cascade (the outer loop runs on the robot computer
        // here, which sends the wheel references).
        let input = VelocityInput {
            w: state.w,
            ..VelocityInput::from_f32(record.w, record.w_ref, record.w_ref_dot)
        };
        // At speed the duty limit delivers less than the law's limits (back-EMF, a weak
        // supply). The core clamps to the deliverable torque and feeds its observer that,
        // so the estimate does not absorb the shortfall as a "disturbance".
        let deliverable = record.w.map(|w| self.motor.deliverable(w));
        let available = TorqueRange {
            min: deliverable.map(|(lo, _)| S::from_f32(lo)),
            max: deliverable.map(|(_, hi)| S::from_f32(hi)),
        };
        let step = self
            .smc
            .step_within(&mut state.controller, &input, &available);
        let torque = step.torque.map(S::to_f32);
        // Saturation here is only f32 rounding at the range's edge (≪ 10⁻⁵ N m).
        let act = torque.zip_with(record.w, |t, w| self.motor.actuate(t, w));
        let (lo, hi) = self.smc.bounds().torque_limits();
        let requested = Wheels::new(
            step.torque_unsat.right.clamp_to(lo.right, hi.right),
            step.torque_unsat.left.clamp_to(lo.left, hi.left),
        );

        let duty = act.map(|a| a.duty);
        record.s = step.s.map(S::to_f32);
        record.d_hat = step.d_hat.map(S::to_f32);
        record.torque = torque;
        record.torque_applied = act.map(|a| a.torque);
        record.duty = duty;
        record.duty_saturated = Wheels::new(
            requested.right != step.torque.right || act.right.saturated,
            requested.left != step.torque.left || act.left.saturated,
        );
        record.output = DriveOutput::Run(duty.zip_with(self.motor_sign, |d, s| d * s));
    }

    /// The open-loop output: the duty that gives the test's torque at standstill, so the
    /// wheel's back-EMF damps it as it speeds up (whatever sign the speed estimate has
    /// while the polarity is in question); the estimator is fed what the motor delivers
    /// at that duty and the estimated speed.
    fn open_loop(&self, state: &AppState<S>, record: &mut TickRecord) {
        let act = state.open_loop.torque.map(|t| self.motor.actuate(t, 0.0));
        let duty = act.map(|a| a.duty);
        record.torque = act.map(|a| a.torque);
        record.torque_applied = duty.zip_with(record.w, |d, w| self.motor.torque_at(d, w));
        record.duty = duty;
        record.duty_saturated = act.map(|a| a.saturated);
        record.output = DriveOutput::Run(duty.zip_with(self.motor_sign, |d, s| d * s));
    }

    /// `true` where the bridges are driven: running, holding zero after a link loss, or
    /// open loop (the link service refuses saves and restarts then).
    pub fn drives(&self, state: &AppState<S>) -> bool {
        self.loop_runs(state) || state.mode == Mode::OpenLoop
    }

    /// `true` once `encoder.polarity_confirmed` says the wiring was checked: `Arm` is
    /// accepted.
    pub fn polarity_confirmed(&self) -> bool {
        self.polarity_confirmed
    }

    /// The largest open-loop torque per wheel \[N m\].
    pub fn open_loop_limit(&self) -> Wheels<f32> {
        self.open_loop_limit
    }

    /// `true` where the velocity loop drives the bridges: running, or holding zero
    /// after a link loss.
    pub(super) fn loop_runs(&self, state: &AppState<S>) -> bool {
        state.mode == Mode::Running
            || (state.mode == Mode::Disarmed
                && state.link_lost
                && !state.open_loop.lost
                && self.link_loss == LinkLoss::HoldZero)
    }

    /// The bridges' state when the loop does not drive them.
    fn safe(&self, state: &AppState<S>) -> DriveOutput {
        let configured = match self.safe_output {
            SafeOutput::Brake => DriveOutput::Brake,
            SafeOutput::Coast => DriveOutput::Coast,
        };
        match state.mode {
            Mode::Disarmed if state.brake_override => DriveOutput::Brake,
            Mode::Disarmed if state.link_lost => match self.link_loss {
                LinkLoss::Coast => DriveOutput::Coast,
                // Holding zero drives the bridges; brake if it ever stops doing so.
                LinkLoss::Brake | LinkLoss::HoldZero => DriveOutput::Brake,
            },
            _ => configured,
        }
    }

    /// The velocity law's configuration.
    pub fn controller(&self) -> &SmcConfig<S> {
        &self.smc
    }

    /// The motor map.
    pub fn motor(&self) -> &MotorMap {
        &self.motor
    }

    /// The encoders and their speed estimator.
    pub fn encoder(&self) -> &Encoder<S> {
        &self.encoder
    }

    /// The control period T_s \[s\].
    pub fn period_s(&self) -> f32 {
        self.period_s
    }
}
