//! The wheel-speed reference: last command, clamped, ramped to zero after a timeout.

use ndo_smc::Wheels;

/// Reference limits and the timeout ramp (validated by [`crate::AppConfig::new`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub(crate) struct ReferenceLimits {
    pub(crate) limit: f32,
    pub(crate) rate_limit: f32,
    pub(crate) timeout_us: u32,
    pub(crate) decel: f32,
    pub(crate) decel_step: f32,
}

/// The reference the controller tracks, and when it was last commanded.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ReferenceState {
    target: Wheels<f32>,
    target_dot: Wheels<f32>,
    w_ref: Wheels<f32>,
    w_ref_dot: Wheels<f32>,
    last_command_us: u32,
    timed_out: bool,
}

impl ReferenceState {
    /// At rest, and timed out: nothing moves until a reference arrives.
    pub fn at_rest() -> Self {
        Self {
            timed_out: true,
            ..Self::default()
        }
    }

    /// At rest and freshly commanded at `now_us` \[µs\] (the state after `Arm`): the
    /// command timeout runs from the arming, so a host that arms and then falls silent
    /// is caught like one that stops sending references.
    pub fn armed(now_us: u32) -> Self {
        Self {
            last_command_us: now_us,
            ..Self::default()
        }
    }

    /// Takes a new reference at time `now_us` \[µs\], clamped to the limits. Returns
    /// `false` and changes nothing if a value is NaN or infinite.
    pub(crate) fn command(
        &mut self,
        limits: &ReferenceLimits,
        w_ref: Wheels<f32>,
        w_ref_dot: Wheels<f32>,
        now_us: u32,
    ) -> bool {
        let finite = |w: Wheels<f32>| w.right.is_finite() && w.left.is_finite();
        if !finite(w_ref) || !finite(w_ref_dot) {
            return false;
        }
        self.target = w_ref.map(|x| clamp_sym(x, limits.limit));
        self.target_dot = w_ref_dot.map(|x| clamp_sym(x, limits.rate_limit));
        self.last_command_us = now_us;
        self.timed_out = false;
        true
    }

    /// Advances one period at `now_us` \[µs\] and returns (w_d [rad/s], ẇ_d [rad/s²]).
    ///
    /// Within the timeout the reference is the last command. Once the timeout has
    /// passed (latched until the next command, so the 32-bit clock wrapping after
    /// 71 minutes cannot revive an old command) each wheel's reference moves towards
    /// zero by `decel·T_s` per period with ẇ_d = ∓decel, and ends exactly at zero.
    pub(crate) fn update(
        &mut self,
        limits: &ReferenceLimits,
        now_us: u32,
    ) -> (Wheels<f32>, Wheels<f32>) {
        if !self.timed_out && now_us.wrapping_sub(self.last_command_us) > limits.timeout_us {
            self.timed_out = true;
        }
        if self.timed_out {
            let ramp = self.w_ref.map(|r| ramp_to_zero(r, limits));
            self.w_ref = ramp.map(|(r, _)| r);
            self.w_ref_dot = ramp.map(|(_, r_dot)| r_dot);
        } else {
            self.w_ref = self.target;
            self.w_ref_dot = self.target_dot;
        }
        (self.w_ref, self.w_ref_dot)
    }

    /// `true` once the last command is older than the timeout (or there was none).
    pub fn timed_out(&self) -> bool {
        self.timed_out
    }

    /// `true` once timed out and the ramp has reached zero on both wheels.
    pub fn stopped(&self) -> bool {
        self.timed_out && self.w_ref == Wheels::splat(0.0)
    }

    /// Time since the last accepted command (or the arming) at `now_us` \[µs\].
    pub fn age_us(&self, now_us: u32) -> u32 {
        now_us.wrapping_sub(self.last_command_us)
    }
}

/// One ramp step of `r` towards 0: (new reference, its slope).
fn ramp_to_zero(r: f32, limits: &ReferenceLimits) -> (f32, f32) {
    if r > limits.decel_step {
        (r - limits.decel_step, -limits.decel)
    } else if r < -limits.decel_step {
        (r + limits.decel_step, limits.decel)
    } else {
        (0.0, 0.0)
    }
}

/// `x` limited to `[−limit, limit]` (`limit > 0`; `x` finite).
fn clamp_sym(x: f32, limit: f32) -> f32 {
    if x > limit {
        limit
    } else if x < -limit {
        -limit
    } else {
        x
    }
}
