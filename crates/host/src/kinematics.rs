//! Body twist ↔ wheel speeds, and odometry, for a differential drive.

use ndo_smc_protocol::link::RobotWire;

/// Wheel geometry: radius r and track width b \[m\].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geometry {
    /// Wheel radius r \[m\].
    pub wheel_radius: f64,
    /// Track width b \[m\].
    pub track_width: f64,
}

impl From<&RobotWire> for Geometry {
    fn from(r: &RobotWire) -> Self {
        Self {
            wheel_radius: f64::from(r.wheel_radius),
            track_width: f64::from(r.track_width),
        }
    }
}

impl Geometry {
    /// Wheel speeds `[right, left]` [rad/s] for forward speed `v` [m/s] and yaw rate
    /// `omega` [rad/s] (counter-clockwise positive): w_r = (v + ω·b/2)/r,
    /// w_l = (v − ω·b/2)/r.
    pub fn wheels(&self, v: f64, omega: f64) -> [f64; 2] {
        let half = omega * self.track_width / 2.0;
        [
            (v + half) / self.wheel_radius,
            (v - half) / self.wheel_radius,
        ]
    }

    /// The body twist (v [m/s], ω [rad/s]) of wheel speeds `[right, left]` [rad/s].
    pub fn twist(&self, w: [f64; 2]) -> (f64, f64) {
        let r = self.wheel_radius;
        (
            (w[0] + w[1]) * r / 2.0,
            (w[0] - w[1]) * r / self.track_width,
        )
    }
}

/// Dead-reckoned pose (x, y \[m\], θ \[rad\]) from wheel speeds, integrated with the
/// midpoint heading over each interval.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Odometry {
    /// x \[m\].
    pub x: f64,
    /// y \[m\].
    pub y: f64,
    /// θ \[rad\].
    pub theta: f64,
}

impl Odometry {
    /// Advances by `dt` \[s\] at wheel speeds `w` [rad/s].
    pub fn advance(&mut self, geometry: &Geometry, w: [f64; 2], dt: f64) {
        let (v, omega) = geometry.twist(w);
        let mid = self.theta + omega * dt / 2.0;
        self.x += v * dt * mid.cos();
        self.y += v * dt * mid.sin();
        self.theta += omega * dt;
    }
}

/// The geometry the host's tests use: r = 0.05 m, b = 0.4 m.
#[cfg(test)]
pub(crate) const TEST_GEOMETRY: Geometry = Geometry {
    wheel_radius: 0.05,
    track_width: 0.4,
};

#[cfg(test)]
mod tests {
    use super::TEST_GEOMETRY as G;
    use super::*;

    #[test]
    fn straight_and_turning_twists_map_to_the_expected_wheels() {
        assert_eq!(G.wheels(0.8, 0.0), [16.0, 16.0]);
        // Turning on the spot at 1 rad/s: each wheel moves b/2 = 0.2 m/s.
        let [r, l] = G.wheels(0.0, 1.0);
        assert!((r - 4.0).abs() < 1e-12 && (l + 4.0).abs() < 1e-12);
        let (v, omega) = G.twist(G.wheels(0.3, -0.7));
        assert!((v - 0.3).abs() < 1e-12 && (omega + 0.7).abs() < 1e-12);
    }

    #[test]
    fn a_full_circle_comes_back_to_the_start() {
        let mut odo = Odometry::default();
        // v = 0.5 m/s, ω = 0.5 rad/s: a 1 m radius circle in 4π s.
        let w = G.wheels(0.5, 0.5);
        let steps = 10_000;
        let dt = 4.0 * std::f64::consts::PI / f64::from(steps);
        let mut far = 0.0_f64;
        for _ in 0..steps {
            odo.advance(&G, w, dt);
            far = far.max(odo.x.hypot(odo.y));
        }
        assert!(odo.x.abs() < 1e-6 && odo.y.abs() < 1e-6, "{odo:?}");
        assert!((far - 2.0).abs() < 1e-3, "diameter {far}");
    }
}
