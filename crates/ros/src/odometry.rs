//! Pose from the accumulated wheel angles, twist from the wheel speeds.

use ndo_smc_host::kinematics::{Geometry, Odometry};

/// Dead reckoning from wheel angles `[right, left]` [rad].
#[derive(Clone, Copy, Debug)]
pub struct WheelOdometry {
    geometry: Geometry,
    pose: Odometry,
    last: Option<[f64; 2]>,
}

impl WheelOdometry {
    /// At the origin, heading +x.
    pub fn new(geometry: Geometry) -> Self {
        Self {
            geometry,
            pose: Odometry::default(),
            last: None,
        }
    }

    /// Advances to wheel angles `angles` [rad]: the pose moves by the wheels' arc since
    /// the last call (midpoint heading). The first call only sets the start.
    pub fn update(&mut self, angles: [f64; 2]) -> Odometry {
        if let Some(last) = self.last {
            let turned = [angles[0] - last[0], angles[1] - last[1]];
            // An arc over "one unit of time" at the wheel speeds `turned` per unit.
            self.pose.advance(&self.geometry, turned, 1.0);
        }
        self.last = Some(angles);
        self.pose
    }

    /// The pose so far.
    pub fn pose(&self) -> Odometry {
        self.pose
    }

    /// The body twist (v \[m/s\], ω \[rad/s\]) of wheel speeds `w` [rad/s].
    pub fn twist(&self, w: [f64; 2]) -> (f64, f64) {
        self.geometry.twist(w)
    }

    /// The wheel speeds [rad/s] of body twist (v \[m/s\], ω \[rad/s\]).
    pub fn wheels(&self, v: f64, omega: f64) -> [f64; 2] {
        self.geometry.wheels(v, omega)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quarter_circle_from_wheel_angles_ends_where_it_should() {
        let g = Geometry {
            wheel_radius: 0.05,
            track_width: 0.4,
        };
        let mut o = WheelOdometry::new(g);
        // v = 0.5 m/s, ω = 0.5 rad/s: radius 1 m; a quarter turn takes π s.
        let w = g.wheels(0.5, 0.5);
        let steps = 1000;
        let dt = std::f64::consts::PI / f64::from(steps);
        for k in 0..=steps {
            let t = f64::from(k) * dt;
            o.update([w[0] * t, w[1] * t]);
        }
        let p = o.pose();
        assert!(
            (p.x - 1.0).abs() < 1e-6 && (p.y - 1.0).abs() < 1e-6,
            "{p:?}"
        );
        assert!((p.theta - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
    }
}
