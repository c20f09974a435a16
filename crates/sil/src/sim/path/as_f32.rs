//! The reference as the controller sees it: `f64` points rounded to `f32`, the heading
//! reduced first.

use crate::scenario::ReferencePoint;
use ndo_smc::{Pose, ReferenceState};

/// `x` rounded to the nearest `f32`.
#[allow(clippy::cast_possible_truncation)] // f64 → f32 round-to-nearest is the intent
pub fn f32_of(x: f64) -> f32 {
    x as f32
}

/// A heading reduced to [−π, π] in `f64`, before it becomes `f32`: the f32 rounding of an
/// unreduced heading grows with |θ| (2·10⁻⁶ rad at 16 rad, 3·10⁻⁵ rad at 400 rad), and
/// the high-gain velocity law turns it into torque jitter over a long run. Both headings
/// are reduced alike, so e_θ = wrap(θ_r − θ) is the same angle.
pub fn heading_f32(theta: f64) -> f32 {
    f32_of(theta - std::f64::consts::TAU * libm::round(theta / std::f64::consts::TAU))
}

/// The reference point as the controller sees it.
pub fn reference_state(r: &ReferencePoint) -> ReferenceState {
    ReferenceState {
        pose: Pose {
            x: f32_of(r.x),
            y: f32_of(r.y),
            theta: heading_f32(r.theta),
        },
        v: f32_of(r.v),
        omega: f32_of(r.omega),
        v_dot: f32_of(r.v_dot),
        omega_dot: f32_of(r.omega_dot),
    }
}
