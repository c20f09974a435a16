//! Wheel speed from quadrature encoder counts.
//!
//! An encoder gives the wheel angle in whole counts; its difference over one period is a
//! speed quantised in steps of 2π / (counts_per_rev · T_s), which a high-gain velocity law
//! turns into torque noise. The estimators here read the counts (and, where they use the
//! model, the applied torque) and give a speed to feed the law instead:
//!
//! | kind | what it is | uses the model |
//! |---|---|---|
//! | [`Difference`](EstimatorKind::Difference) | count change / T_s, the plain reading | no |
//! | [`Pll`](EstimatorKind::Pll) | a second-order tracking loop on the angle (angle, speed), double pole at the bandwidth | no |
//! | [`Observer`](EstimatorKind::Observer) | a three-state observer (angle, speed, disturbance acceleration) driven by the counted angle and the applied torque through M_n⁻¹ and b_w, triple pole at the bandwidth | yes |
//! | [`EdgeTiming`](EstimatorKind::EdgeTiming) | counts between the last edges of two periods over the time between them, from a capture timer (M/T method, `estimator/edge_timing.rs`) | no |
//!
//! The tracking kinds never differentiate the counts: they predict the angle one period
//! ahead and correct it by the difference to the counted angle. The count is the floor
//! of the angle, so the true angle lies within [n, n + 1) counts; the correction uses
//! how far the predicted angle lies *outside* that count (zero inside it), so a count
//! flickering at standstill or a slow wheel between two edges moves nothing. The
//! observer's disturbance state makes it follow a change of load (terrain) without lag.
//!
//! Internally the state is in counts and periods (angle relative to the last count,
//! speed in counts per period, acceleration in counts per period²), which keeps the
//! numbers small for Q16.16 whatever the encoder's resolution; the estimate is
//! converted to rad/s and rad/s² on the way out.

mod counter;
mod edge_timing;
mod encoder_speed;
mod gains;

pub use counter::EncoderCounter;
pub use edge_timing::{EdgeRef, EdgeTimes, MAX_TICKS_PER_PERIOD, STANDSTILL_PERIODS};
pub use encoder_speed::EncoderSpeed;

use crate::error::positive;
use crate::matrix::{mat_vec, scale, sub};
use crate::scalar::{quantise, quantise_matrix};
use crate::{ConfigError, Field, NominalModel, Scalar, Wheels};

/// Which estimator turns counts into speed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum EstimatorKind {
    /// Count change over one period / T_s.
    Difference,
    /// Two-state tracking loop (angle, speed) on the counted angle.
    Pll,
    /// Three-state model-based observer (angle, speed, disturbance) on the counted angle
    /// and the applied torque.
    #[default]
    Observer,
    /// Counts between the last edges of two periods over the time between those edges,
    /// as a capture timer measured them (M/T method).
    EdgeTiming,
}

impl EstimatorKind {
    /// The name as configuration files write it.
    pub const fn name(self) -> &'static str {
        match self {
            EstimatorKind::Difference => "difference",
            EstimatorKind::Pll => "pll",
            EstimatorKind::Observer => "observer",
            EstimatorKind::EdgeTiming => "edge-timing",
        }
    }
}

/// Estimator settings in physical units.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct EstimatorParams {
    /// Which estimator.
    pub kind: EstimatorKind,
    /// Bandwidth ω₀ [rad/s]: every pole of the estimation error at exp(−ω₀·T_s); > 0 and
    /// ω₀·T_s ≤ [`MAX_BANDWIDTH_PERIODS`]. Ignored by [`EstimatorKind::Difference`] and
    /// [`EstimatorKind::EdgeTiming`].
    pub bandwidth: f32,
    /// Counts per wheel revolution after quadrature decoding (4 × lines × gear ratio) [1/rev], > 0.
    pub counts_per_rev: u32,
    /// Tick rate of the free-running timer that captures the edges \[Hz\]: at least one
    /// tick per period and at most [`MAX_TICKS_PER_PERIOD`]. Used by
    /// [`EstimatorKind::EdgeTiming`] only.
    pub timer_hz: u32,
}

/// The edge timer's rate [`EstimatorParams::recommended`] gives \[Hz\]: 1 µs ticks.
pub const DEFAULT_TIMER_HZ: u32 = 1_000_000;

/// The largest ω₀·T_s an estimator accepts: poles at exp(−2) ≈ 0.14 per period, near
/// deadbeat; a faster estimator is the plain difference.
pub const MAX_BANDWIDTH_PERIODS: f64 = 2.0;

impl EstimatorParams {
    /// The recommended estimator for an encoder of `counts_per_rev` counts per wheel
    /// revolution at control period `period_s` \[s\]: the model-based observer, with a
    /// bandwidth that grows with the resolution, ω₀ = 1.5·√counts_per_rev rad/s (57 rad/s
    /// at 1440, 97 at 4096, 194 at 16 384), within [20, 600] rad/s, and at most ½/T_s. A
    /// coarse encoder needs a slower estimator, or its counts reach the torque; a fine one
    /// allows a faster one, which lags less (`docs/design.md`, "Speed from encoder
    /// counts", has the measurements behind the rule).
    pub fn recommended(counts_per_rev: u32, period_s: f32) -> Self {
        #[allow(clippy::cast_possible_truncation)] // a bandwidth in rad/s, rounded to f32
        let by_resolution = (1.5 * libm::sqrt(f64::from(counts_per_rev))) as f32;
        let fastest = if period_s > 0.0 {
            0.5 / period_s
        } else {
            MIN_RECOMMENDED_BANDWIDTH
        };
        let bandwidth = by_resolution
            .clamp(MIN_RECOMMENDED_BANDWIDTH, MAX_RECOMMENDED_BANDWIDTH)
            .min(fastest);
        Self {
            kind: EstimatorKind::Observer,
            bandwidth,
            counts_per_rev,
            timer_hz: DEFAULT_TIMER_HZ,
        }
    }
}

/// The slowest bandwidth [`EstimatorParams::recommended`] gives \[rad/s\].
pub const MIN_RECOMMENDED_BANDWIDTH: f32 = 20.0;
/// The fastest bandwidth [`EstimatorParams::recommended`] gives \[rad/s\].
pub const MAX_RECOMMENDED_BANDWIDTH: f32 = 600.0;

/// Validated, quantised estimator coefficients (immutable in the loop).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct SpeedEstimator<S> {
    kind: EstimatorKind,
    /// rad/s per count per period: 2π / (counts_per_rev · T_s).
    speed_per_count: S,
    /// rad/s² per unit of the scaled acceleration state: 2π / (counts_per_rev · T_s²) / A.
    accel_per_count: S,
    /// Correction gains [angle, speed, acceleration] per count of angle error.
    gains: [S; 3],
    /// M_n⁻¹ in counts per period² per N m (zero for the kinematic kinds).
    inertia_inv: [[S; 2]; 2],
    /// b_w in N m per count per period (zero for the kinematic kinds).
    viscous: S,
    half: S,
    /// The edge-capture timer ([`EstimatorKind::EdgeTiming`]; zero otherwise).
    timer: edge_timing::EdgeTimer,
}

/// The estimator's memory, per wheel: the last counter reading and the estimated state.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct EstimatorState<S, C> {
    last: Wheels<C>,
    /// Estimated angle minus the last count [counts].
    angle: Wheels<S>,
    /// Estimated speed [counts per period].
    speed: Wheels<S>,
    /// Estimated disturbance acceleration [counts per period²], times [`ACCEL_SCALE`].
    accel: Wheels<S>,
    /// The reference edges of [`EstimatorKind::EdgeTiming`].
    edges: Wheels<EdgeRef>,
}

/// The disturbance state is held times A = 2⁸: its correction gain is of order
/// (ω₀·T_s)³, a few 10⁻⁴ at 60 rad/s and 1 kHz, which Q16.16 would hold to only a few
/// of its 2⁻¹⁶ steps; scaled, to a few hundred. (f32 is indifferent.)
const ACCEL_SCALE: f64 = 256.0;
/// log₂ [`ACCEL_SCALE`]: the step undoes the scale with a shift.
const ACCEL_SHIFT: u32 = 8;

/// The movement one step reads, [`i16::MIN`, `i16::MAX`] counts: Q16.16's integer range,
/// all a 16-bit counter can move. More in one period (1 257 rad/s at 163 840 counts per
/// revolution and 1 kHz) is read as the bound.
const COUNTS_PER_STEP: (i32, i32) = (i16::MIN as i32, i16::MAX as i32);

/// One period's estimate.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct SpeedEstimate<S> {
    /// Wheel speeds ŵ [rad/s].
    pub w: Wheels<S>,
    /// Counts moved since the previous step.
    pub counts_moved: Wheels<i32>,
}

impl<S: Scalar> SpeedEstimator<S> {
    /// Builds the estimator for `model` at period `period_s` \[s\].
    ///
    /// # Errors
    /// [`Field::CountsPerRev`] zero; [`Field::Period`] not positive;
    /// [`Field::EstimatorBandwidth`] (tracking kinds) not positive, or ω₀·T_s above
    /// [`MAX_BANDWIDTH_PERIODS`] ([`ConfigError::Unstable`]); a coefficient out of
    /// `S`'s range or rounding to zero.
    pub fn new(
        model: &NominalModel,
        params: &EstimatorParams,
        period_s: f32,
    ) -> Result<Self, ConfigError> {
        if params.counts_per_rev == 0 {
            return Err(ConfigError::NonPositive(Field::CountsPerRev));
        }
        let ts = positive(period_s, Field::Period)?;
        let rad_per_count = core::f64::consts::TAU / f64::from(params.counts_per_rev);
        let speed_per_count = quantise(rad_per_count / ts, Field::CountsPerRev)?;
        let accel_per_count =
            quantise(rad_per_count / (ts * ts) / ACCEL_SCALE, Field::CountsPerRev)?;
        let zero = S::ZERO;
        let mut config = Self {
            kind: params.kind,
            speed_per_count,
            accel_per_count,
            gains: [zero; 3],
            inertia_inv: [[zero; 2]; 2],
            viscous: zero,
            half: S::from_f64(0.5),
            timer: edge_timing::EdgeTimer::default(),
        };
        match params.kind {
            EstimatorKind::Difference => return Ok(config),
            EstimatorKind::EdgeTiming => {
                config.timer = edge_timing::EdgeTimer::new(params, ts)?;
                return Ok(config);
            }
            EstimatorKind::Pll | EstimatorKind::Observer => {}
        }
        let bandwidth = positive(params.bandwidth, Field::EstimatorBandwidth)?;
        let per_period = bandwidth * ts;
        if per_period > MAX_BANDWIDTH_PERIODS {
            return Err(ConfigError::Unstable(Field::EstimatorBandwidth));
        }
        let z = libm::exp(-per_period);
        let gain = |x: f64| quantise(x, Field::EstimatorBandwidth);
        let singular = ConfigError::Singular(Field::EstimatorBandwidth);
        config.gains = match params.kind {
            EstimatorKind::Pll => {
                let [l0, l1] = gains::two_state(z).ok_or(singular)?;
                [gain(l0)?, gain(l1)?, zero]
            }
            _ => {
                let [l0, l1, l2] = gains::three_state(z).ok_or(singular)?;
                let counts_per_rad = 1.0 / rad_per_count;
                let inv = model
                    .inertia_inv
                    .map(|row| row.map(|x| x * counts_per_rad * ts * ts));
                config.inertia_inv = quantise_matrix(inv, Field::InertiaInverse)?;
                let b = f64::from(model.params().viscous_friction);
                config.viscous = quantise(b * rad_per_count / ts, Field::ViscousFriction)?;
                [gain(l0)?, gain(l1)?, gain(l2 * ACCEL_SCALE)?]
            }
        };
        Ok(config)
    }

    /// The estimator's kind.
    pub fn kind(&self) -> EstimatorKind {
        self.kind
    }

    /// The speed of one count per period \[rad/s\]: the plain difference's resolution.
    pub fn count_speed(&self) -> S {
        self.speed_per_count
    }

    /// A state at rest at the counter readings `counts`.
    pub fn reset<C: EncoderCounter>(&self, counts: Wheels<C>) -> EstimatorState<S, C> {
        EstimatorState {
            last: counts,
            angle: Wheels::splat(self.half),
            speed: Wheels::splat(S::ZERO),
            accel: Wheels::splat(S::ZERO),
            edges: Wheels::splat(EdgeRef::default()),
        }
    }

    /// One period: the counter readings `counts` at the sampling instant and the torque
    /// `torque` \[N m\] applied since the previous sample (after every clamp, as the
    /// wheels got it). Never fails; a counter that jumps moves the estimate as far as the
    /// correction gains let it.
    #[inline]
    pub fn step<C: EncoderCounter>(
        &self,
        state: &mut EstimatorState<S, C>,
        counts: Wheels<C>,
        torque: Wheels<S>,
    ) -> SpeedEstimate<S> {
        match self.kind {
            EstimatorKind::Pll | EstimatorKind::Observer => self.track_step(state, counts, torque),
            EstimatorKind::Difference => self.difference_step(state, counts),
            EstimatorKind::EdgeTiming => self.edge_step(state, counts, None),
        }
    }

    /// The movement since the last reading, within what one step reads.
    #[inline(always)]
    fn moved<C: EncoderCounter>(
        state: &mut EstimatorState<S, C>,
        counts: Wheels<C>,
    ) -> Wheels<i32> {
        let moved = counts.zip_with(state.last, C::counts_since);
        state.last = counts;
        moved
    }

    /// One period of [`EstimatorKind::Difference`].
    #[inline(never)]
    fn difference_step<C: EncoderCounter>(
        &self,
        state: &mut EstimatorState<S, C>,
        counts: Wheels<C>,
    ) -> SpeedEstimate<S> {
        let moved = Self::moved(state, counts);
        let (lo, hi) = COUNTS_PER_STEP;
        state.speed = moved.map(|m| S::from_count(m.clamp(lo, hi)));
        self.estimate(state, moved)
    }

    /// One period of the tracking kinds ([`EstimatorKind::Pll`], [`EstimatorKind::Observer`]).
    #[inline(always)]
    fn track_step<C: EncoderCounter>(
        &self,
        state: &mut EstimatorState<S, C>,
        counts: Wheels<C>,
        torque: Wheels<S>,
    ) -> SpeedEstimate<S> {
        let moved = Self::moved(state, counts);
        // Within Q16.16's integer range the conversion cannot saturate, which the compiler
        // then sees (no range check left, on the M0 a leading-zero count in software).
        let (lo, hi) = COUNTS_PER_STEP;
        let delta = moved.map(|m| S::from_count(m.clamp(lo, hi)));
        // Prediction: a = M_n⁻¹·(τ − b_w·w) + d, one period of the chain, then the
        // frame moved to the new count. Only the model term couples the wheels; the
        // rest runs one wheel after the other, which keeps the M0's eight low
        // registers from spilling.
        let drive = sub(torque, scale(self.viscous, state.speed));
        let model = mat_vec(&self.inertia_inv, drive);
        let right = self.track(
            state.angle.right,
            state.speed.right,
            state.accel.right,
            model.right,
            delta.right,
        );
        let left = self.track(
            state.angle.left,
            state.speed.left,
            state.accel.left,
            model.left,
            delta.left,
        );
        state.angle = Wheels::new(right[0], left[0]);
        state.speed = Wheels::new(right[1], left[1]);
        state.accel = Wheels::new(right[2], left[2]);
        self.estimate(state, moved)
    }

    /// The estimate of `state`, `moved` counts since the last reading.
    #[inline(always)]
    fn estimate<C>(&self, state: &EstimatorState<S, C>, moved: Wheels<i32>) -> SpeedEstimate<S> {
        SpeedEstimate {
            w: scale(self.speed_per_count, state.speed),
            counts_moved: moved,
        }
    }

    /// The disturbance acceleration d̂ of `state` [rad/s²]: the lumped d of the nominal
    /// model M_n·ẇ = τ − b_w·w + M_n·d ([`EstimatorKind::Observer`]; zero for the other
    /// kinds). Not part of [`step`](Self::step)'s estimate: no law reads it, and the board
    /// would pay for it every period.
    pub fn disturbance<C>(&self, state: &EstimatorState<S, C>) -> Wheels<S> {
        scale(self.accel_per_count, state.accel)
    }

    /// [`step`](Self::step) with the capture timer's readings `times` of the same
    /// instant, which [`EstimatorKind::EdgeTiming`] needs (the other kinds ignore them).
    pub fn step_timed<C: EncoderCounter>(
        &self,
        state: &mut EstimatorState<S, C>,
        counts: Wheels<C>,
        times: EdgeTimes,
        torque: Wheels<S>,
    ) -> SpeedEstimate<S> {
        if self.kind == EstimatorKind::EdgeTiming {
            self.edge_step(state, counts, Some(times))
        } else {
            self.step(state, counts, torque)
        }
    }

    /// One wheel's prediction and correction: the state [angle, speed, scaled
    /// acceleration] after one period from `angle`, `speed`, `accel`, the model's
    /// acceleration `model` [counts per period²] and the counts moved `delta`.
    #[inline(always)]
    fn track(&self, angle: S, speed: S, accel: S, model: S, delta: S) -> [S; 3] {
        let a = model.add(accel.shift_down(ACCEL_SHIFT));
        let x = angle.add(speed.add(a.half())).sub(delta);
        let v = speed.add(a);
        // The true angle is in [0, 1) counts of the new frame: correct by the distance
        // of the prediction outside it.
        let error = x.clamp_to(S::ZERO, S::ONE).sub(x);
        let [g0, g1, g2] = self.gains;
        [
            x.add(g0.mul(error)),
            v.add(g1.mul(error)),
            accel.add(g2.mul(error)),
        ]
    }
}

#[cfg(test)]
mod tests;
