//! Kanayama et al. (1990) outer loop: pose tracking → wheel-speed references (spec §4).
//!
//! f32 only. Trig is the crate's own f32 polynomial sin/cos (`trig.rs`: below 1 ulp,
//! +, −, × only, so bit-identical on host and target, and no f64 on the target) unless
//! the `micromath` feature selects micromath's approximations (absolute error of order
//! 10⁻³).
//!
//! An input that is NaN, ±∞ or beyond the configured [`PoseLimits`] makes the step
//! command a stop (every field of [`WheelReference`] 0: the velocity law brakes to
//! w_d = 0 with its valid wheel feedback); [`OuterLoop::step_flagged`] also returns which
//! inputs were rejected (`docs/hardening.md`).

use crate::error::positive;
use crate::limits::limit;
use crate::scalar::quantise;
use crate::{
    ConfigError, Field, InputFault, LimitError, LimitField, NominalModel, PoseLimits, Wheels,
};

/// The reference's accelerations are plausible up to this many times the speed limits
/// per second \[1/s\]: the limit speed reached within 1 ms.
const ACCELERATION_PER_SPEED: f32 = 1.0e3;

/// Kanayama gains.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct KanayamaGains {
    /// Longitudinal gain k_x [1/s], > 0.
    pub kx: f32,
    /// Lateral gain k_y [1/m²] (multiplied by v_r, gives rad/s per m), > 0.
    pub ky: f32,
    /// Heading gain k_θ [1/m] (multiplied by v_r, gives 1/s), > 0.
    pub ktheta: f32,
}

impl Default for KanayamaGains {
    /// [`KanayamaGains::paper`].
    fn default() -> Self {
        Self::paper()
    }
}

impl KanayamaGains {
    /// Spec §4: k_x = 3, k_y = 25, k_θ = 10.
    pub const fn paper() -> Self {
        Self {
            kx: 3.0,
            ky: 25.0,
            ktheta: 10.0,
        }
    }
}

/// A planar pose.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Pose {
    /// x \[m\].
    pub x: f32,
    /// y \[m\].
    pub y: f32,
    /// Heading θ \[rad\], CCW from +x.
    pub theta: f32,
}

/// The reference trajectory at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ReferenceState {
    /// Reference pose (x_r, y_r, θ_r).
    pub pose: Pose,
    /// Reference forward speed v_r [m/s].
    pub v: f32,
    /// Reference yaw rate ω_r [rad/s].
    pub omega: f32,
    /// Its acceleration v̇_r [m/s²] (0 on a circle or a straight line at constant speed).
    pub v_dot: f32,
    /// Its yaw acceleration ω̇_r [rad/s²] (0 on a circle).
    pub omega_dot: f32,
}

/// Tracking error in the robot frame: the reference pose seen from the robot, so a
/// relative [`Pose`]. `x` = e_x, along the robot's heading \[m\]; `y` = e_y, to the
/// robot's left \[m\]; `theta` = e_θ = wrap(θ_r − θ) ∈ [−π, π) \[rad\].
pub type PoseError = Pose;

/// What the outer loop hands to the velocity controller, plus values for logging.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct WheelReference {
    /// Wheel-speed references w_d = T⁻¹·[v_d, ω_d] [rad/s].
    pub w_ref: Wheels<f32>,
    /// Their derivatives ẇ_d = T⁻¹·[v̇_d, ω̇_d] [rad/s²].
    pub w_ref_dot: Wheels<f32>,
    /// Tracking error.
    pub error: PoseError,
    /// Commanded forward speed v_d [m/s].
    pub v_d: f32,
    /// Commanded yaw rate ω_d [rad/s].
    pub omega_d: f32,
}

/// Validated Kanayama outer loop.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct OuterLoop {
    kx: f32,
    ky: f32,
    ktheta: f32,
    wheel_map: [[f32; 2]; 2],
    wheel_map_inv: [[f32; 2]; 2],
    limits: PoseLimits,
}

impl OuterLoop {
    /// Builds the outer loop for `model`'s wheel map, with the [`PoseLimits::DEFAULT`]
    /// input ranges (see [`Self::with_limits`]).
    ///
    /// # Errors
    /// A gain that is non-finite, non-positive or above 10⁶; a wheel-map entry above 10⁶.
    pub fn new(model: &NominalModel, gains: &KanayamaGains) -> Result<Self, ConfigError> {
        Ok(Self {
            kx: quantise(positive(gains.kx, Field::Kx)?, Field::Kx)?,
            ky: quantise(positive(gains.ky, Field::Ky)?, Field::Ky)?,
            ktheta: quantise(positive(gains.ktheta, Field::Ktheta)?, Field::Ktheta)?,
            wheel_map: crate::scalar::quantise_matrix(model.wheel_map, Field::WheelMap)?,
            wheel_map_inv: crate::scalar::quantise_matrix(model.wheel_map_inv, Field::WheelMap)?,
            limits: PoseLimits::DEFAULT,
        })
    }

    /// The same outer loop with the plausible input ranges `limits`.
    ///
    /// # Errors
    /// A limit that is non-finite, not positive or not below 10⁶ ([`LimitError`] names it).
    pub fn with_limits(mut self, limits: &PoseLimits) -> Result<Self, LimitError> {
        self.limits = PoseLimits {
            position: limit(limits.position, LimitField::Position)?,
            heading: limit(limits.heading, LimitField::Heading)?,
            speed: limit(limits.speed, LimitField::Speed)?,
            yaw_rate: limit(limits.yaw_rate, LimitField::YawRate)?,
            wheel_speed: limit(limits.wheel_speed, LimitField::PoseWheelSpeed)?,
        };
        Ok(self)
    }

    /// The plausible input ranges.
    pub fn limits(&self) -> PoseLimits {
        self.limits
    }

    /// The inputs of a step that would be rejected (NaN, ±∞ or beyond the limits).
    pub fn check(&self, reference: &ReferenceState, pose: &Pose, w: Wheels<f32>) -> InputFault {
        let l = &self.limits;
        let pose_ok = |p: &Pose| {
            f32_within(p.x, l.position)
                & f32_within(p.y, l.position)
                & f32_within(p.theta, l.heading)
        };
        InputFault::when(!pose_ok(pose), InputFault::POSE)
            | InputFault::when(!pose_ok(&reference.pose), InputFault::REFERENCE_POSE)
            | InputFault::when(
                !(f32_within(reference.v, l.speed)
                    & f32_within(reference.omega, l.yaw_rate)
                    & f32_within(reference.v_dot, l.speed * ACCELERATION_PER_SPEED)
                    & f32_within(reference.omega_dot, l.yaw_rate * ACCELERATION_PER_SPEED)),
                InputFault::REFERENCE_SPEED,
            )
            | InputFault::when(
                !crate::limits::pair_within(w, l.wheel_speed),
                InputFault::MEASURED_SPEED,
            )
    }

    /// One step from the reference, the (true) pose and the measured wheel speeds
    /// `w_meas` [rad/s] (which give v, ω through T). The output is always finite: an
    /// input that is NaN, ±∞ or beyond the limits gives the stop command (every field
    /// 0); [`Self::step_flagged`] says which.
    pub fn step(
        &self,
        reference: &ReferenceState,
        pose: &Pose,
        w_meas: Wheels<f32>,
    ) -> WheelReference {
        self.step_flagged(reference, pose, w_meas).0
    }

    /// [`Self::step`] together with the inputs it rejected ([`InputFault::NONE`] when the
    /// output is the control law, otherwise the output is the stop command).
    pub fn step_flagged(
        &self,
        reference: &ReferenceState,
        pose: &Pose,
        w_meas: Wheels<f32>,
    ) -> (WheelReference, InputFault) {
        let fault = self.check(reference, pose, w_meas);
        if !fault.is_empty() {
            return (WheelReference::default(), fault);
        }
        (self.law(reference, pose, w_meas), fault)
    }

    /// The Kanayama law on inputs within the limits.
    fn law(&self, reference: &ReferenceState, pose: &Pose, w_meas: Wheels<f32>) -> WheelReference {
        let (x_r, y_r, th_r) = (reference.pose.x, reference.pose.y, reference.pose.theta);
        let (v_r, w_r) = (reference.v, reference.omega);
        let (v_r_dot, w_r_dot) = (reference.v_dot, reference.omega_dot);
        let (x, y, th) = (pose.x, pose.y, pose.theta);
        let w = w_meas;
        let [[t00, t01], [t10, t11]] = self.wheel_map;
        let v = t00 * w.right + t01 * w.left;
        let omega = t10 * w.right + t11 * w.left;

        let (sin_th, cos_th) = sin_cos(th);
        let dx = x_r - x;
        let dy = y_r - y;
        let e_x = cos_th * dx + sin_th * dy;
        let e_y = -sin_th * dx + cos_th * dy;
        let e_th = wrap_angle(th_r - th);
        let (sin_e, cos_e) = sin_cos(e_th);

        let v_d = v_r * cos_e + self.kx * e_x;
        let omega_d = w_r + v_r * (self.ky * e_y + self.ktheta * sin_e);

        let e_x_dot = omega * e_y - v + v_r * cos_e;
        let e_y_dot = -omega * e_x + v_r * sin_e;
        let e_th_dot = w_r - omega;
        // d/dt of v_d and ω_d with the reference's own accelerations: exact on any smooth
        // path (on a circle v̇_r = ω̇_r = 0 and these are the constant-speed terms).
        let v_d_dot = (-v_r * sin_e * e_th_dot + self.kx * e_x_dot) + v_r_dot * cos_e;
        let omega_d_dot = (w_r_dot + v_r * (self.ky * e_y_dot + self.ktheta * cos_e * e_th_dot))
            + v_r_dot * (self.ky * e_y + self.ktheta * sin_e);

        WheelReference {
            w_ref: self.wheels_from(v_d, omega_d),
            w_ref_dot: self.wheels_from(v_d_dot, omega_d_dot),
            error: PoseError {
                x: e_x,
                y: e_y,
                theta: e_th,
            },
            v_d,
            omega_d,
        }
    }

    /// T⁻¹·[v, ω].
    fn wheels_from(&self, v: f32, omega: f32) -> Wheels<f32> {
        let [[a, b], [c, d]] = self.wheel_map_inv;
        Wheels::new(a * v + b * omega, c * v + d * omega)
    }
}

/// `|x| ≤ limit`, false for NaN.
fn f32_within(x: f32, limit: f32) -> bool {
    libm::fabsf(x) <= limit
}

/// `angle` wrapped into [−π, π) \[rad\].
pub fn wrap_angle(angle: f32) -> f32 {
    use core::f32::consts::{PI, TAU};
    let turns = libm::floorf((angle + PI) * (1.0 / TAU));
    let r = angle - TAU * turns;
    // Rounding in the two lines above can leave r a hair outside the interval.
    if r >= PI {
        r - TAU
    } else if r < -PI {
        r + TAU
    } else {
        r
    }
}

#[cfg(not(feature = "micromath"))]
fn sin_cos(x: f32) -> (f32, f32) {
    crate::trig::sin_cos(x)
}

#[cfg(feature = "micromath")]
fn sin_cos(x: f32) -> (f32, f32) {
    (micromath::F32Ext::sin(x), micromath::F32Ext::cos(x))
}
