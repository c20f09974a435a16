//! Velocity and acceleration limits on the commanded twist, and the command timeout.
//!
//! As `diff_drive_controller` does: each step clamps the target to ±the velocity limit,
//! then moves the command towards it by at most the acceleration limit × the time since
//! the last step. A target older than the timeout is zero, so the robot ramps to a stop.

/// Symmetric limits on one axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisLimits {
    /// Largest |velocity| \[m/s or rad/s\].
    pub velocity: f64,
    /// Largest |acceleration| \[m/s² or rad/s²\].
    pub acceleration: f64,
}

impl AxisLimits {
    /// The next command from `current` towards `target` after `dt` \[s\].
    fn step(&self, current: f64, target: f64, dt: f64) -> f64 {
        let target = if target.is_finite() {
            target.clamp(-self.velocity, self.velocity)
        } else {
            0.0
        };
        let dv = self.acceleration * dt.max(0.0);
        target.clamp(current - dv, current + dv)
    }
}

/// A twist \[m/s, rad/s\].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Twist2 {
    /// Forward speed v \[m/s\].
    pub v: f64,
    /// Yaw rate ω \[rad/s\].
    pub omega: f64,
}

/// The command the wheels get: the last target, limited, with its timeout.
#[derive(Clone, Copy, Debug)]
pub struct Limiter {
    linear: AxisLimits,
    angular: AxisLimits,
    timeout_s: f64,
    target: Twist2,
    /// Time of the last target \[s\], on the caller's clock; `None`: none yet.
    target_at: Option<f64>,
    command: Twist2,
    /// Acceleration of the last step \[m/s², rad/s²\].
    rate: Twist2,
    last_step: Option<f64>,
}

impl Limiter {
    /// At rest; no target yet.
    pub fn new(linear: AxisLimits, angular: AxisLimits, timeout_s: f64) -> Self {
        Self {
            linear,
            angular,
            timeout_s,
            target: Twist2::default(),
            target_at: None,
            command: Twist2::default(),
            rate: Twist2::default(),
            last_step: None,
        }
    }

    /// A new target received at `now` \[s\].
    pub fn set_target(&mut self, target: Twist2, now: f64) {
        self.target = target;
        self.target_at = Some(now);
    }

    /// `true` if the last target is older than the timeout (or there is none).
    pub fn timed_out(&self, now: f64) -> bool {
        self.target_at.is_none_or(|t| now - t > self.timeout_s)
    }

    /// Advances to `now` \[s\]; the limited command.
    pub fn step(&mut self, now: f64) -> Twist2 {
        let dt = self.last_step.map_or(0.0, |t| now - t);
        self.last_step = Some(now);
        let target = if self.timed_out(now) {
            Twist2::default()
        } else {
            self.target
        };
        let next = Twist2 {
            v: self.linear.step(self.command.v, target.v, dt),
            omega: self.angular.step(self.command.omega, target.omega, dt),
        };
        self.rate = if dt > 0.0 {
            Twist2 {
                v: (next.v - self.command.v) / dt,
                omega: (next.omega - self.command.omega) / dt,
            }
        } else {
            Twist2::default()
        };
        self.command = next;
        next
    }

    /// The acceleration of the last step \[m/s², rad/s²\].
    pub fn rate(&self) -> Twist2 {
        self.rate
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIN: AxisLimits = AxisLimits {
        velocity: 1.0,
        acceleration: 2.0,
    };
    const ANG: AxisLimits = AxisLimits {
        velocity: 2.0,
        acceleration: 4.0,
    };

    #[test]
    fn the_command_ramps_to_the_clamped_target_and_stops_after_the_timeout() {
        let mut l = Limiter::new(LIN, ANG, 0.5);
        l.step(0.0);
        l.set_target(
            Twist2 {
                v: 3.0,
                omega: -1.0,
            },
            0.0,
        );
        let c = l.step(0.1);
        assert!(
            (c.v - 0.2).abs() < 1e-12 && (c.omega + 0.4).abs() < 1e-12,
            "{c:?}"
        );
        assert!((l.rate().v - 2.0).abs() < 1e-9);
        let c = l.step(0.45);
        assert!(
            (c.v - 0.9).abs() < 1e-12 && (c.omega + 1.0).abs() < 1e-12,
            "{c:?}"
        );
        let c = l.step(0.5);
        assert!(
            (c.v - 1.0).abs() < 1e-12,
            "clamped to the velocity limit: {c:?}"
        );
        // Past the timeout the target is zero: the command ramps down.
        assert!(l.timed_out(0.51));
        let c = l.step(0.6);
        assert!(
            (c.v - 0.8).abs() < 1e-12 && (c.omega + 0.6).abs() < 1e-12,
            "{c:?}"
        );
        let c = l.step(2.0);
        assert_eq!(c, Twist2::default());
    }

    #[test]
    fn a_non_finite_target_is_zero() {
        let mut l = Limiter::new(LIN, ANG, 0.5);
        l.step(0.0);
        l.set_target(
            Twist2 {
                v: f64::NAN,
                omega: f64::INFINITY,
            },
            0.0,
        );
        assert_eq!(l.step(0.1), Twist2::default());
    }
}
