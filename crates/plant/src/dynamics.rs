//! Equations of motion and the fixed-step RK4 integrator.
//!
//! State s = [x, y, θ, w_R, w_L, φ_R, φ_L] (m, m, rad, rad/s, rad/s, rad, rad).
//! Wheel dynamics M_p·ẇ = τ − b_w·w − r·F − Tᵀ·c(η), with the Coriolis vector
//! c(η) = [−m d_c ω², m d_c ω v] of a CoM d_c ahead of the axle (zero when d_c = 0).

use crate::motor::Motor;
use crate::robot::RobotConfig;
use crate::terrain::{COULOMB_SMOOTHING_SPEED, GRAVITY};

/// Integrated state, see the module doc.
pub(crate) type State = [f64; 7];

/// A symmetric 2×2 matrix [[diagonal, coupling], [coupling, diagonal]] and its use.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Symmetric2 {
    diagonal: f64,
    coupling: f64,
}

impl Symmetric2 {
    /// The inverse of `m`, which must be symmetric with equal diagonal (as M(m, I) is).
    pub(crate) fn inverse_of(m: [[f64; 2]; 2]) -> Self {
        let [[a, c], _] = m;
        let det = a * a - c * c;
        Self {
            diagonal: a / det,
            coupling: -c / det,
        }
    }

    pub(crate) fn apply(&self, v: [f64; 2]) -> [f64; 2] {
        [
            self.diagonal * v[0] + self.coupling * v[1],
            self.coupling * v[0] + self.diagonal * v[1],
        ]
    }
}

/// What drives the wheels over one period (zero-order hold).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Drive {
    /// Wheel torques [N m], already clamped.
    Torque([f64; 2]),
    /// H-bridge voltages [V], already clamped to the supply.
    Voltage([f64; 2], Motor),
}

/// Inputs held over one period: the drive and the terrain at the period start.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Held {
    pub(crate) drive: Drive,
    /// μ_rr·N per wheel [N] (per wheel so that one wheel can lose traction).
    pub(crate) coulomb: [f64; 2],
    /// c_v per wheel [N s/m].
    pub(crate) viscous: [f64; 2],
    /// σ_f·n_i for each wheel [N].
    pub(crate) random: [f64; 2],
}

/// One evaluation of the right-hand side, with the forces that went into it.
pub(crate) struct Rate {
    pub(crate) ds: State,
    /// Wheel torque actually applied [N m].
    pub(crate) torque: [f64; 2],
    /// Contact resistance F per wheel [N].
    pub(crate) contact: [f64; 2],
}

/// Constant coefficients of the plant.
#[derive(Debug, Clone)]
pub(crate) struct Dynamics {
    radius: f64,
    track: f64,
    viscous_friction: f64,
    torque_limit: f64,
    /// m_p·d_c [kg m].
    mass_offset: f64,
    plant_inverse: Symmetric2,
    /// Per-wheel normal load N = m_p·g/2 [N].
    pub(crate) normal_load: f64,
}

impl Dynamics {
    pub(crate) fn new(robot: &RobotConfig) -> Self {
        Self {
            radius: robot.wheel_radius,
            track: robot.track_width,
            viscous_friction: robot.viscous_friction,
            torque_limit: robot.torque_limit,
            mass_offset: robot.plant_mass() * robot.com_offset,
            plant_inverse: Symmetric2::inverse_of(robot.plant_inertia()),
            normal_load: robot.plant_mass() * GRAVITY / 2.0,
        }
    }

    /// The torque limit the actuator delivers at most [N m].
    pub(crate) fn torque_limit(&self) -> f64 {
        self.torque_limit
    }

    /// The same dynamics with the actuator's torque limit set to `limit` [N m].
    pub(crate) fn with_torque_limit(mut self, limit: f64) -> Self {
        self.torque_limit = limit;
        self
    }

    /// Clamps a torque to the limit; NaN becomes 0 (a safe value, never propagated).
    pub(crate) fn limit(&self, torque: f64) -> f64 {
        if torque.is_nan() {
            0.0
        } else {
            torque.clamp(-self.torque_limit, self.torque_limit)
        }
    }

    /// ṡ at state `s` with inputs `held`.
    #[inline(always)] // four calls per step: let the optimiser drop unused outputs
    pub(crate) fn rate(&self, s: &State, held: &Held) -> Rate {
        let r = self.radius;
        let w = [s[3], s[4]];
        let v = r * (w[0] + w[1]) / 2.0;
        let omega = r * (w[0] - w[1]) / self.track;
        let (sin, cos) = libm::sincos(s[2]);

        let torque = match held.drive {
            Drive::Torque(t) => t,
            Drive::Voltage(volts, motor) => {
                [0, 1].map(|i| self.limit(motor.torque(volts[i], w[i])))
            }
        };
        let contact = [0, 1].map(|i| {
            let vi = r * w[i];
            held.coulomb[i] * libm::tanh(vi / COULOMB_SMOOTHING_SPEED)
                + held.viscous[i] * vi
                + held.random[i]
        });
        // Tᵀ·[−m d ω², m d ω v], T = [[r/2, r/2], [r/b, −r/b]].
        let forward = -self.mass_offset * omega * omega;
        let yaw = self.mass_offset * omega * v;
        let coriolis = [
            r / 2.0 * forward + r / self.track * yaw,
            r / 2.0 * forward - r / self.track * yaw,
        ];
        let net =
            [0, 1].map(|i| torque[i] - self.viscous_friction * w[i] - r * contact[i] - coriolis[i]);
        let accel = self.plant_inverse.apply(net);
        Rate {
            ds: [v * cos, v * sin, omega, accel[0], accel[1], w[0], w[1]],
            torque,
            contact,
        }
    }

    /// `substeps` classical RK4 steps covering `period` [s]; returns the first stage's rate.
    pub(crate) fn advance(&self, s: &mut State, held: &Held, period: f64, substeps: u32) -> Rate {
        let h = period / f64::from(substeps);
        let first = self.rate(s, held);
        let mut k1 = first.ds;
        for step in 0..substeps {
            if step > 0 {
                k1 = self.rate(s, held).ds;
            }
            let k2 = self.rate(&offset(s, &k1, h / 2.0), held).ds;
            let k3 = self.rate(&offset(s, &k2, h / 2.0), held).ds;
            let k4 = self.rate(&offset(s, &k3, h), held).ds;
            for i in 0..s.len() {
                s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        first
    }
}

/// s + h·k.
#[inline(always)]
fn offset(s: &State, k: &State, h: f64) -> State {
    let mut out = *s;
    for (o, d) in out.iter_mut().zip(k) {
        *o += h * d;
    }
    out
}
