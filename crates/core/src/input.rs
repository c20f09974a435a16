//! What a velocity controller reads each period.

use crate::{Scalar, Wheels};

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

impl<S: Scalar> VelocityInput<S> {
    /// The input for measured speeds `w`, reference `w_ref` [rad/s] and its derivative
    /// `w_ref_dot` [rad/s²] given in `f32`, each quantised with [`Scalar::from_f32`]: the
    /// one conversion every caller (outer loop, host link, harness) goes through.
    pub fn from_f32(w: Wheels<f32>, w_ref: Wheels<f32>, w_ref_dot: Wheels<f32>) -> Self {
        Self {
            w: w.map(S::from_f32),
            w_ref: w_ref.map(S::from_f32),
            w_ref_dot: w_ref_dot.map(S::from_f32),
        }
    }
}
