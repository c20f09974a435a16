//! One operating point on the paper's circle, shared by the tests, the benchmarks and the
//! fuzz targets (included by `#[path]`, so it uses nothing but the core).
#![allow(dead_code)]

use ndo_smc::{Pose, ReferenceState, Scalar, VelocityInput, Wheels};

/// Wheel speeds near the circle's 16 rad/s with a small error and a reference
/// acceleration [rad/s, rad/s²], in `S`.
pub fn nominal<S: Scalar>() -> VelocityInput<S> {
    let q = |r: f32, l: f32| Wheels::new(S::from_f32(r), S::from_f32(l));
    VelocityInput {
        w: q(16.0, 15.8),
        w_ref: q(16.2, 15.75),
        w_ref_dot: q(1.5, -0.7),
    }
}

/// A reference point on the circle (0.8 m/s, 0.4 rad/s).
pub fn reference() -> ReferenceState {
    ReferenceState {
        pose: Pose {
            x: 3.9,
            y: 2.6,
            theta: 2.1,
        },
        v: 0.8,
        omega: 0.4,
        v_dot: 0.0,
        omega_dot: 0.0,
    }
}

/// The robot's pose just off [`reference`].
pub fn pose() -> Pose {
    Pose {
        x: 3.91,
        y: 2.59,
        theta: 2.09,
    }
}
