//! Plausible input ranges: what a step accepts before it falls back to its safe output.
//!
//! The builders take the magnitudes in physical units and validate them once; the steps
//! then compare each input against them (`|x| ≤ limit`, false for NaN) and flag the
//! rejected inputs in an [`InputFault`]. Policy and its reasons: `docs/hardening.md`.

use core::fmt;

use crate::{InputFault, Scalar, VelocityInput, Wheels};

/// Largest plausible magnitudes of a velocity law's inputs. Beyond them (or NaN, ±∞) an
/// input is a fault: the step outputs its safe torque and leaves its state alone.
///
/// For the f32 and I16F16 builds to reject exactly the same inputs, use limits that are
/// multiples of 2⁻¹⁶ (integers are); the default ones are.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct InputLimits {
    /// Largest plausible |w| of a measured wheel speed [rad/s], > 0.
    pub wheel_speed: f32,
    /// Largest plausible |w_d| of a wheel-speed reference [rad/s], > 0.
    pub wheel_speed_ref: f32,
    /// Largest plausible |ẇ_d| of a wheel-acceleration reference [rad/s²], > 0.
    /// The PI baseline does not read ẇ_d and ignores this limit.
    pub wheel_accel_ref: f32,
}

impl InputLimits {
    /// What [`crate::SmcConfig::new`] and [`crate::PiConfig::new`] use: 500 rad/s
    /// (25 m/s at r = 0.05 m, 30× the paper's wheel speeds), 500 rad/s, 20 000 rad/s².
    /// With them the paper's Q16.16 observer term c·w ≤ 48.8·500 stays unsaturated.
    pub const DEFAULT: Self = Self {
        wheel_speed: 500.0,
        wheel_speed_ref: 500.0,
        wheel_accel_ref: 20_000.0,
    };
}

impl Default for InputLimits {
    /// [`InputLimits::DEFAULT`].
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Largest plausible magnitudes of the outer loop's inputs (f32). Beyond them (or NaN,
/// ±∞) the outer loop commands a stop (w_d = ẇ_d = 0) and flags the input.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct PoseLimits {
    /// Largest |x|, |y| of the pose and of the reference pose \[m\], > 0 (f32 resolves
    /// 1 mm up to 10⁴ m).
    pub position: f32,
    /// Largest |θ|, |θ_r| \[rad\], > 0 (headings need not be wrapped below it).
    pub heading: f32,
    /// Largest |v_r| [m/s], > 0.
    pub speed: f32,
    /// Largest |ω_r| [rad/s], > 0.
    pub yaw_rate: f32,
    /// Largest |w| of a measured wheel speed [rad/s], > 0.
    pub wheel_speed: f32,
}

impl PoseLimits {
    /// What [`crate::OuterLoop::new`] uses: 10⁴ m, 10⁵ rad, 100 m/s, 1 000 rad/s, 500 rad/s.
    pub const DEFAULT: Self = Self {
        position: 1.0e4,
        heading: 1.0e5,
        speed: 100.0,
        yaw_rate: 1000.0,
        wheel_speed: 500.0,
    };
}

impl Default for PoseLimits {
    /// [`PoseLimits::DEFAULT`].
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The limit a [`LimitError`] is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum LimitField {
    /// [`InputLimits::wheel_speed`].
    WheelSpeed,
    /// [`InputLimits::wheel_speed_ref`].
    WheelSpeedRef,
    /// [`InputLimits::wheel_accel_ref`].
    WheelAccelRef,
    /// [`PoseLimits::position`].
    Position,
    /// [`PoseLimits::heading`].
    Heading,
    /// [`PoseLimits::speed`].
    Speed,
    /// [`PoseLimits::yaw_rate`].
    YawRate,
    /// [`PoseLimits::wheel_speed`].
    PoseWheelSpeed,
}

impl LimitField {
    /// The field's name as written in configuration files.
    pub const fn name(self) -> &'static str {
        match self {
            LimitField::WheelSpeed => "input_limits.wheel_speed",
            LimitField::WheelSpeedRef => "input_limits.wheel_speed_ref",
            LimitField::WheelAccelRef => "input_limits.wheel_accel_ref",
            LimitField::Position => "pose_limits.position",
            LimitField::Heading => "pose_limits.heading",
            LimitField::Speed => "pose_limits.speed",
            LimitField::YawRate => "pose_limits.yaw_rate",
            LimitField::PoseWheelSpeed => "pose_limits.wheel_speed",
        }
    }
}

impl fmt::Display for LimitField {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a builder rejected a limit. Every variant names the offending [`LimitField`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum LimitError {
    /// NaN or infinite.
    NonFinite(LimitField),
    /// Must be > 0.
    NonPositive(LimitField),
    /// Not below the scalar's largest value (so a saturated or NaN-quantised input could
    /// pass), or below its resolution.
    Unrepresentable(LimitField),
}

impl LimitError {
    /// The field the error is about.
    pub const fn field(self) -> LimitField {
        match self {
            LimitError::NonFinite(f)
            | LimitError::NonPositive(f)
            | LimitError::Unrepresentable(f) => f,
        }
    }
}

impl fmt::Display for LimitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let problem = match self {
            LimitError::NonFinite(_) => "must be finite",
            LimitError::NonPositive(_) => "must be greater than zero",
            LimitError::Unrepresentable(_) => {
                "must be below the scalar type's largest value and above its resolution"
            }
        };
        write!(f, "{}: {problem}", self.field())
    }
}

impl core::error::Error for LimitError {}

/// Quantises one limit: finite, > 0, non-zero in `S` and strictly below `S::SIGNAL_MAX`,
/// so that every saturated value (and I16F16's quantised NaN, `MIN`) lies outside it.
pub(crate) fn limit<S: Scalar>(x: f32, field: LimitField) -> Result<S, LimitError> {
    if !x.is_finite() {
        return Err(LimitError::NonFinite(field));
    }
    if x <= 0.0 {
        return Err(LimitError::NonPositive(field));
    }
    let q = S::from_f32(x);
    if q >= S::SIGNAL_MAX || q == S::ZERO {
        return Err(LimitError::Unrepresentable(field));
    }
    Ok(q)
}

/// [`InputLimits`] quantised for scalar `S`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub(crate) struct VelocityLimits<S> {
    w: S,
    w_ref: S,
    w_ref_dot: S,
}

impl<S: Scalar> VelocityLimits<S> {
    /// Validates and quantises `l`.
    pub(crate) fn new(l: &InputLimits) -> Result<Self, LimitError> {
        Ok(Self {
            w: limit(l.wheel_speed, LimitField::WheelSpeed)?,
            w_ref: limit(l.wheel_speed_ref, LimitField::WheelSpeedRef)?,
            w_ref_dot: limit(l.wheel_accel_ref, LimitField::WheelAccelRef)?,
        })
    }

    /// [`InputLimits::DEFAULT`], which every scalar of this crate represents exactly.
    pub(crate) fn default_limits() -> Self {
        let l = InputLimits::DEFAULT;
        Self {
            w: S::from_f32(l.wheel_speed),
            w_ref: S::from_f32(l.wheel_speed_ref),
            w_ref_dot: S::from_f32(l.wheel_accel_ref),
        }
    }

    /// The limits back in physical units.
    pub(crate) fn to_input_limits(self) -> InputLimits {
        InputLimits {
            wheel_speed: self.w.to_f32(),
            wheel_speed_ref: self.w_ref.to_f32(),
            wheel_accel_ref: self.w_ref_dot.to_f32(),
        }
    }

    /// The inputs of `input` outside the limits; ẇ_d only when `with_accel`.
    pub(crate) fn check(&self, input: &VelocityInput<S>, with_accel: bool) -> InputFault {
        InputFault::when(!pair_within(input.w, self.w), InputFault::MEASURED_SPEED)
            | InputFault::when(
                !pair_within(input.w_ref, self.w_ref),
                InputFault::SPEED_REFERENCE,
            )
            | InputFault::when(
                with_accel & !pair_within(input.w_ref_dot, self.w_ref_dot),
                InputFault::ACCEL_REFERENCE,
            )
    }
}

/// Both wheels within `limit` (non-short-circuit, so no branch per wheel).
pub(crate) fn pair_within<S: Scalar>(v: Wheels<S>, limit: S) -> bool {
    v.right.within(limit) & v.left.within(limit)
}
