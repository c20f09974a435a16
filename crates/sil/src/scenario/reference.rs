//! The reference trajectory a scenario asks the robot to follow.

use serde::Deserialize;

/// The circular reference trajectory, started at angle 0 on the circle.
///
/// x_r = c_x + R cos(Ω t), y_r = c_y + R sin(Ω t), θ_r = Ω t + sgn(Ω)·π/2,
/// v_r = R |Ω|, ω_r = Ω (spec §4 with c = (2, 2), R = 2 m, Ω = 0.4 rad/s).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CircleReference {
    /// Centre (c_x, c_y) \[m\].
    pub center: [f64; 2],
    /// Radius R \[m\], > 0.
    pub radius: f64,
    /// Angular rate Ω \[rad/s\], ≠ 0 (positive: counter-clockwise).
    pub angular_rate: f64,
}

impl Default for CircleReference {
    fn default() -> Self {
        Self {
            center: [2.0, 2.0],
            radius: 2.0,
            angular_rate: 0.4,
        }
    }
}

/// The reference at one instant, in `f64` (the loop converts it to `f32` for the controller).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReferencePoint {
    /// x_r \[m\].
    pub x: f64,
    /// y_r \[m\].
    pub y: f64,
    /// θ_r \[rad\] (not wrapped).
    pub theta: f64,
    /// v_r \[m/s\].
    pub v: f64,
    /// ω_r \[rad/s\].
    pub omega: f64,
}

impl CircleReference {
    /// The reference at time `t` \[s\] (libm trig: the same bits on every machine).
    pub fn at(&self, t: f64) -> ReferencePoint {
        let phase = self.angular_rate * t;
        let heading_offset = if self.angular_rate >= 0.0 {
            std::f64::consts::FRAC_PI_2
        } else {
            -std::f64::consts::FRAC_PI_2
        };
        ReferencePoint {
            x: self.center[0] + self.radius * libm::cos(phase),
            y: self.center[1] + self.radius * libm::sin(phase),
            theta: phase + heading_offset,
            v: self.radius * self.angular_rate.abs(),
            omega: self.angular_rate,
        }
    }
}
