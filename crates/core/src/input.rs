//! What a velocity controller reads each period.

use crate::Wheels;

/// Measured wheel speeds and the wheel-speed reference with its derivative.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct VelocityInput<S> {
    /// Measured wheel speeds w [rad/s].
    pub w: Wheels<S>,
    /// Wheel-speed reference w_d [rad/s].
    pub w_ref: Wheels<S>,
    /// Derivative of the reference ẇ_d [rad/s²].
    pub w_ref_dot: Wheels<S>,
}
