//! PI baseline per wheel with conditional-integration anti-windup (spec §4).
//!
//! e = w_d − w [rad/s]; τ = clamp(k_p·e + k_i·∫e dt, τ_min, τ_max) [N m].
//! Order of operations in one step (per wheel), with the integral term
//! u_I = k_i·∫e dt [N m] as the state:
//! 1. candidate u_I' = u_I + (k_i·T_s)·e;
//! 2. candidate output v = k_p·e + u_I';
//! 3. u_I' is accepted unless v > τ_max with e > 0, or v < τ_min with e < 0 (the
//!    integral would push the output further into saturation); otherwise u_I stays;
//! 4. τ_unsat = k_p·e + u_I (the accepted integral), τ = clamp(τ_unsat).
//!
//! Storing k_i·∫e rather than ∫e makes a retune of k_i bumpless.
//!
//! A step whose w or w_d is NaN, ±∞ or beyond the configured [`InputLimits`] outputs
//! zero torque (clamped into the limits) and leaves the integral alone
//! (`docs/hardening.md`). ẇ_d is not read.

use crate::error::{non_negative, positive};
use crate::matrix::sub;
use crate::scalar::quantise;
use crate::{
    ConfigError, Field, InputFault, InputLimits, LawBounds, LimitError, NominalModel, Scalar,
    StepRecord, VelocityController, VelocityInput, Wheels,
};

/// The inertia a PI tuning is matched to.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum InertiaMode {
    /// Turning mode (wheels opposite): `J_yaw = M_n[0,0] − M_n[0,1]`; the `pid` baseline.
    #[default]
    Yaw,
    /// Forward mode (wheels together): `J_fwd = M_n[0,0] + M_n[0,1]`; the `pid_fwd` baseline.
    Forward,
}

/// PI gains in physical units.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct PiGains {
    /// Proportional gain k_p [N m s/rad], ≥ 0.
    pub kp: f32,
    /// Integral gain k_i [N m/rad], ≥ 0.
    pub ki: f32,
}

impl PiGains {
    /// k_p = bandwidth·J, k_i = k_p·bandwidth/4, with J the inertia of `mode` [kg m²]
    /// and `bandwidth_rad_s` [rad/s]. Spec §4: bandwidth 25 gives `pid` (Yaw) and
    /// `pid_fwd` (Forward). Invalid bandwidths yield gains that [`PiConfig::new`] rejects.
    pub fn tuned_on_mode(model: &NominalModel, mode: InertiaMode, bandwidth_rad_s: f32) -> Self {
        let [[m00, m01], _] = model.inertia_f64();
        let j = match mode {
            InertiaMode::Yaw => m00 - m01,
            InertiaMode::Forward => m00 + m01,
        };
        let bw = f64::from(bandwidth_rad_s);
        let kp = bw * j;
        let ki = kp * bw / 4.0;
        #[allow(clippy::cast_possible_truncation)] // round-to-nearest narrowing is the intent
        Self {
            kp: kp as f32,
            ki: ki as f32,
        }
    }
}

/// Validated, quantised PI configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct PiConfig<S> {
    kp: S,
    ki_ts: S,
    bounds: LawBounds<S>,
}

impl<S: Scalar> PiConfig<S> {
    /// Builds the PI baseline with `model`'s torque limits at period `period_s` \[s\],
    /// with the [`InputLimits::DEFAULT`] input ranges (see [`Self::with_input_limits`]).
    ///
    /// # Errors
    /// Non-finite or negative k_p, k_i; non-positive period; k_p, k_i·T_s or a limit that
    /// `S` cannot represent.
    pub fn new(model: &NominalModel, gains: &PiGains, period_s: f32) -> Result<Self, ConfigError> {
        let ts = positive(period_s, Field::Period)?;
        let kp = non_negative(gains.kp, Field::Kp)?;
        let ki = non_negative(gains.ki, Field::Ki)?;
        Ok(Self {
            kp: quantise(kp, Field::Kp)?,
            ki_ts: quantise(ki * ts, Field::Ki)?,
            bounds: LawBounds::new(model.params())?,
        })
    }

    /// The same configuration with the plausible input ranges `limits` (w and w_d are
    /// checked; `wheel_accel_ref` is validated but not used).
    ///
    /// # Errors
    /// A limit that is non-finite, not positive, below `S`'s resolution or not below
    /// its largest value ([`LimitError`] names it).
    pub fn with_input_limits(mut self, limits: &InputLimits) -> Result<Self, LimitError> {
        self.bounds.set_input_limits(limits)?;
        Ok(self)
    }

    /// One control period (see the module doc for the order of operations).
    /// The record has s = w − w_d and d̂ = 0.
    ///
    /// If w or w_d is NaN, ±∞ or beyond its limit: zero torque (clamped into the limits)
    /// in `torque` and `torque_unsat`, s = 0, no saturation flag, the integral unchanged,
    /// and [`PiState::fault`] names the rejected inputs.
    pub fn step(&self, state: &mut PiState<S>, input: &VelocityInput<S>) -> StepRecord<S> {
        let fault = self.bounds.check(input, false);
        state.fault = fault;
        if !fault.is_empty() {
            return StepRecord::rejected(self.bounds.safe_torque(), Wheels::splat(S::ZERO));
        }
        let (torque_min, torque_max) = self.bounds.torque_limits();
        let (w, w_ref) = (input.w, input.w_ref);
        let e = sub(w_ref, w);
        let r = self.wheel(
            &mut state.integral.right,
            e.right,
            torque_min.right,
            torque_max.right,
        );
        let l = self.wheel(
            &mut state.integral.left,
            e.left,
            torque_min.left,
            torque_max.left,
        );
        StepRecord {
            torque: Wheels::new(r.0, l.0),
            torque_unsat: Wheels::new(r.1, l.1),
            s: sub(w, w_ref),
            d_hat: Wheels::splat(S::ZERO),
            saturated: Wheels::new(r.2, l.2),
        }
    }

    /// One wheel: returns (τ, τ_unsat, saturated) and updates the integral term.
    fn wheel(&self, integral: &mut S, e: S, lo: S, hi: S) -> (S, S, bool) {
        let p = self.kp.mul(e);
        let candidate = integral.add(self.ki_ts.mul(e));
        let v = p.add(candidate);
        let winds_up = (v > hi && e > S::ZERO) || (v < lo && e < S::ZERO);
        if !winds_up {
            *integral = candidate;
        }
        let unsat = p.add(*integral);
        (unsat.clamp_to(lo, hi), unsat, unsat < lo || unsat > hi)
    }

    /// The input ranges, torque limits and safe torque.
    pub fn bounds(&self) -> &LawBounds<S> {
        &self.bounds
    }
}

/// Mutable PI state: the integral term u_I = k_i·∫e dt per wheel [N m] and the fault
/// flags of the last step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct PiState<S> {
    integral: Wheels<S>,
    fault: InputFault,
}

impl<S: Scalar> PiState<S> {
    /// Zero integral.
    pub fn new() -> Self {
        Self::with_integral(Wheels::splat(S::ZERO))
    }

    /// Starts from integral term `integral` [N m], e.g. the torque of the controller
    /// being handed over from, for a bumpless switch.
    pub fn with_integral(integral: Wheels<S>) -> Self {
        Self {
            integral: integral.map(S::sanitize),
            fault: InputFault::NONE,
        }
    }

    /// Clears the integral.
    pub fn reset(&mut self) {
        *self = Self::new();
    }

    /// The integral term u_I [N m].
    pub fn integral(&self) -> Wheels<S> {
        self.integral
    }

    /// The inputs the last step rejected ([`InputFault::NONE`] if it ran the law).
    pub fn fault(&self) -> InputFault {
        self.fault
    }
}

impl<S: Scalar> VelocityController<S> for PiConfig<S> {
    type State = PiState<S>;

    fn new_state(&self, _w0: Wheels<S>) -> PiState<S> {
        PiState::new()
    }

    fn reset_state(&self, state: &mut PiState<S>, _w: Wheels<S>) {
        state.reset();
    }

    fn step(&self, state: &mut PiState<S>, input: &VelocityInput<S>) -> StepRecord<S> {
        PiConfig::step(self, state, input)
    }

    fn fault(&self, state: &PiState<S>) -> InputFault {
        state.fault()
    }
}
