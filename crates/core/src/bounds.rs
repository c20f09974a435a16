//! What a velocity law accepts and what it may output: the plausible input ranges, the
//! configured torque limits and the safe torque of a rejected step. Both laws (PI and
//! SMC/SMC-NDO) hold one [`LawBounds`], so the two read their limits the same way.

use crate::actuator::{configured_limits, safe_torque};
use crate::limits::VelocityLimits;
use crate::{
    ConfigError, InputFault, InputLimits, LimitError, RobotParams, Scalar, VelocityInput, Wheels,
};

/// A velocity law's validated, quantised bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct LawBounds<S> {
    torque_min: Wheels<S>,
    torque_max: Wheels<S>,
    /// Zero torque clamped into the limits: the output on a rejected input [N m].
    safe_torque: Wheels<S>,
    limits: VelocityLimits<S>,
}

impl<S: Scalar> LawBounds<S> {
    /// `p`'s torque limits with the [`InputLimits::DEFAULT`] input ranges.
    ///
    /// # Errors
    /// A torque limit that `S` cannot represent.
    pub(crate) fn new(p: &RobotParams) -> Result<Self, ConfigError> {
        let (torque_min, torque_max) = configured_limits(p)?;
        Ok(Self {
            torque_min,
            torque_max,
            safe_torque: safe_torque(torque_min, torque_max),
            limits: VelocityLimits::default_limits(),
        })
    }

    /// Replaces the input ranges with `limits`.
    ///
    /// # Errors
    /// A limit that is non-finite, not positive, below `S`'s resolution or not below
    /// its largest value ([`LimitError`] names it).
    pub(crate) fn set_input_limits(&mut self, limits: &InputLimits) -> Result<(), LimitError> {
        self.limits = VelocityLimits::new(limits)?;
        Ok(())
    }

    /// The inputs of `input` outside the ranges; ẇ_d only when `with_accel`.
    #[inline(always)]
    pub(crate) fn check(&self, input: &VelocityInput<S>, with_accel: bool) -> InputFault {
        self.limits.check(input, with_accel)
    }

    /// Torque limits (min, max) per wheel [N m], quantised.
    pub fn torque_limits(&self) -> (Wheels<S>, Wheels<S>) {
        (self.torque_min, self.torque_max)
    }

    /// The torque a step outputs on a rejected input: 0 clamped into the limits [N m].
    pub fn safe_torque(&self) -> Wheels<S> {
        self.safe_torque
    }

    /// The plausible input ranges, as quantised in `S`.
    pub fn input_limits(&self) -> InputLimits {
        self.limits.to_input_limits()
    }
}
