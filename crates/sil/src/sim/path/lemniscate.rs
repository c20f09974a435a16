//! The lemniscate of Gerono at constant parameter rate, all derivatives analytic.

use super::unwrap::Unwrap;
use crate::scenario::ReferencePoint;
use std::f64::consts::TAU;

/// x_r = c_x + a sin(Ω t), y_r = c_y + a sin(Ω t) cos(Ω t); θ_r = atan2(ẏ_r, ẋ_r)
/// continuous from its value at t = 0, v_r = |ṙ|, ω_r = (ẋ ÿ − ẏ ẍ)/v².
#[derive(Debug, Clone)]
pub struct Lemniscate {
    center: [f64; 2],
    a: f64,
    rate: f64,
    heading: Unwrap,
}

/// (ẋ, ẏ), (ẍ, ÿ), (x⃛, y⃛) at phase φ = Ω t for half-width a and rate Ω.
fn derivatives(a: f64, rate: f64, phi: f64) -> [[f64; 2]; 3] {
    let (s1, c1) = (libm::sin(phi), libm::cos(phi));
    let (s2, c2) = (libm::sin(2.0 * phi), libm::cos(2.0 * phi));
    let (w1, w2, w3) = (a * rate, a * rate * rate, a * rate * rate * rate);
    [
        [w1 * c1, w1 * c2],
        [-w2 * s1, -2.0 * w2 * s2],
        [-w3 * c1, -4.0 * w3 * c2],
    ]
}

impl Lemniscate {
    /// The path about `center` \[m\] of half-width `a` \[m\] at rate `rate` \[rad/s\] (≠ 0).
    pub fn new(center: [f64; 2], a: f64, rate: f64) -> Self {
        // The heading over one period of the phase (the figure-eight turns by 0 in all,
        // so θ_r repeats with the phase).
        let heading = Unwrap::sample(0.0, TAU, 8192, |phi| {
            let [[dx, dy], ..] = derivatives(a, rate, phi);
            libm::atan2(dy, dx)
        });
        Self {
            center,
            a,
            rate,
            heading,
        }
    }

    /// The reference at time `t` \[s\].
    pub fn at(&self, t: f64) -> ReferencePoint {
        let phi = self.rate * t;
        let [[dx, dy], [ddx, ddy], [dddx, dddy]] = derivatives(self.a, self.rate, phi);
        let v2 = dx * dx + dy * dy;
        let v = libm::sqrt(v2);
        let cross = dx * ddy - dy * ddx;
        let dot = dx * ddx + dy * ddy;
        let omega = cross / v2;
        let cross_dot = dx * dddy - dy * dddx;
        ReferencePoint {
            x: self.center[0] + self.a * libm::sin(phi),
            y: self.center[1] + self.a * libm::sin(phi) * libm::cos(phi),
            theta: self.heading.fix(phi.rem_euclid(TAU), libm::atan2(dy, dx)),
            v,
            omega,
            v_dot: dot / v,
            omega_dot: (cross_dot * v2 - 2.0 * cross * dot) / (v2 * v2),
        }
    }
}
