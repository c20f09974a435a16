//! Sliding-mode wheel-velocity law, with or without the disturbance observer (spec §4).
//!
//! s = w − w_d [rad/s];
//! τ = clamp(M_n·(ẇ_d − λ·s − K·sat(s/Φ) − d̂) + b_w·w, τ_min, τ_max) [N m].
//! Plain SMC is this same code with the observer off (d̂ ≡ 0).

use crate::error::{non_negative, positive};
use crate::matrix::{add, mat_vec, scale, sub};
use crate::scalar::{quantise, quantise_matrix};
use crate::{
    ConfigError, Field, NdoConfig, NominalModel, ObserverGains, Scalar, StepRecord,
    VelocityController, VelocityInput, Wheels,
};

/// The switching term of the sliding-mode law.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum SwitchingLaw {
    /// sat(s/Φ), the clamp of s/Φ to [−1, 1]: continuous, no chattering inside |s| < Φ.
    #[default]
    BoundaryLayer,
    /// sgn(s) with sgn(0) = 0: the discontinuous law (Φ is ignored by the step).
    Sign,
}

/// Sliding-mode tuning in physical units.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct SmcGains {
    /// Linear reaching gain λ [1/s], ≥ 0.
    pub lambda: f32,
    /// Switching gain K [rad/s²], ≥ 0.
    pub switching_gain: f32,
    /// Boundary-layer width Φ [rad/s], > 0.
    pub boundary_layer: f32,
    /// Switching term.
    pub law: SwitchingLaw,
}

impl SmcGains {
    /// Table 2 of the paper as read by spec §4: λ = 25, K = 12, Φ = 0.1, boundary layer.
    pub const fn paper() -> Self {
        Self {
            lambda: 25.0,
            switching_gain: 12.0,
            boundary_layer: 0.1,
            law: SwitchingLaw::BoundaryLayer,
        }
    }
}

/// Validated, quantised sliding-mode configuration (immutable in the loop).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct SmcConfig<S> {
    inertia: [[S; 2]; 2],
    viscous: S,
    lambda: S,
    switching_gain: S,
    inv_boundary: S,
    law: SwitchingLaw,
    torque_min: Wheels<S>,
    torque_max: Wheels<S>,
    observer: Option<NdoConfig<S>>,
}

impl<S: Scalar> SmcConfig<S> {
    /// Builds SMC (`observer = None`) or SMC-NDO for `model` at period `period_s` \[s\].
    ///
    /// # Errors
    /// Non-finite or negative λ or K, non-positive Φ or period, any observer error
    /// (see [`NdoConfig::new`]), or a coefficient (M_n, b_w, λ, K, 1/Φ, limits) that `S`
    /// cannot represent.
    pub fn new(
        model: &NominalModel,
        gains: &SmcGains,
        observer: Option<&ObserverGains>,
        period_s: f32,
    ) -> Result<Self, ConfigError> {
        positive(period_s, Field::Period)?;
        let lambda = non_negative(gains.lambda, Field::Lambda)?;
        let k = non_negative(gains.switching_gain, Field::SwitchingGain)?;
        let phi = positive(gains.boundary_layer, Field::BoundaryLayer)?;
        let p = model.params();
        let observer = match observer {
            Some(o) => Some(NdoConfig::new(model, o, period_s)?),
            None => None,
        };
        Ok(Self {
            inertia: quantise_matrix(model.inertia, Field::Inertia)?,
            viscous: quantise(f64::from(p.viscous_friction), Field::ViscousFriction)?,
            lambda: quantise(lambda, Field::Lambda)?,
            switching_gain: quantise(k, Field::SwitchingGain)?,
            inv_boundary: quantise(1.0 / phi, Field::BoundaryLayer)?,
            law: gains.law,
            torque_min: Wheels::new(
                quantise(f64::from(p.torque_min.right), Field::TorqueMinRight)?,
                quantise(f64::from(p.torque_min.left), Field::TorqueMinLeft)?,
            ),
            torque_max: Wheels::new(
                quantise(f64::from(p.torque_max.right), Field::TorqueMaxRight)?,
                quantise(f64::from(p.torque_max.left), Field::TorqueMaxLeft)?,
            ),
            observer,
        })
    }

    /// One control period. Never fails: inputs are sanitised, every store saturates,
    /// the torque is clamped. The observer (if any) is fed the clamped torque.
    pub fn step(&self, state: &mut SmcState<S>, input: &VelocityInput<S>) -> StepRecord<S> {
        let w = input.w.map(S::sanitize);
        let w_ref = input.w_ref.map(S::sanitize);
        let w_ref_dot = input.w_ref_dot.map(S::sanitize);

        let s = sub(w, w_ref);
        let switching = s.map(|s| self.switch(s));
        let d_hat = match &self.observer {
            Some(o) => o.estimate(state.z, w),
            None => Wheels::splat(S::ZERO),
        };
        // ẇ_d − λ·s − K·sat(s/Φ) − d̂, left to right.
        let accel = sub(
            sub(
                sub(w_ref_dot, scale(self.lambda, s)),
                scale(self.switching_gain, switching),
            ),
            d_hat,
        );
        let torque_unsat = add(mat_vec(&self.inertia, accel), scale(self.viscous, w));
        let torque = Wheels::new(
            torque_unsat
                .right
                .clamp_to(self.torque_min.right, self.torque_max.right),
            torque_unsat
                .left
                .clamp_to(self.torque_min.left, self.torque_max.left),
        );
        if let Some(o) = &self.observer {
            state.z = o.update(state.z, w, torque);
        }
        StepRecord {
            torque,
            torque_unsat,
            s,
            d_hat,
            saturated: Wheels::new(
                torque_unsat.right < self.torque_min.right
                    || torque_unsat.right > self.torque_max.right,
                torque_unsat.left < self.torque_min.left
                    || torque_unsat.left > self.torque_max.left,
            ),
        }
    }

    fn switch(&self, s: S) -> S {
        match self.law {
            SwitchingLaw::BoundaryLayer => s.mul(self.inv_boundary).clamp_to(S::ONE.neg(), S::ONE),
            SwitchingLaw::Sign => s.sign(),
        }
    }

    /// The observer, if this is SMC-NDO.
    pub fn observer(&self) -> Option<&NdoConfig<S>> {
        self.observer.as_ref()
    }

    /// Torque limits (min, max) per wheel [N m], quantised.
    pub fn torque_limits(&self) -> (Wheels<S>, Wheels<S>) {
        (self.torque_min, self.torque_max)
    }
}

/// Mutable state of the sliding-mode controller: the observer's z per wheel [rad/s²]
/// (unused, and kept at zero, without an observer).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct SmcState<S> {
    z: Wheels<S>,
}

impl<S: Scalar> SmcState<S> {
    /// A state whose first estimate at wheel speeds `w0` [rad/s] is d̂ = 0 (z₀ = −c·w₀).
    pub fn new(config: &SmcConfig<S>, w0: Wheels<S>) -> Self {
        Self::with_estimate(config, w0, Wheels::splat(S::ZERO))
    }

    /// A state whose next estimate at wheel speeds `w` is `d_hat` [rad/s²] (a warm start).
    pub fn with_estimate(config: &SmcConfig<S>, w: Wheels<S>, d_hat: Wheels<S>) -> Self {
        let z = match config.observer() {
            Some(o) => o.seed(w.map(S::sanitize), d_hat.map(S::sanitize)),
            None => Wheels::splat(S::ZERO),
        };
        Self { z }
    }

    /// Re-seeds the observer so that the next estimate at `w` is d̂ = 0.
    pub fn reset(&mut self, config: &SmcConfig<S>, w: Wheels<S>) {
        *self = Self::new(config, w);
    }

    /// Moves the state from config `from` to config `to` keeping the next estimate at
    /// `w` unchanged, for retunes that change the observer gain (its c). Retunes of λ, K,
    /// Φ, the law or the limits need nothing: swap the config and keep the state.
    pub fn retune(&mut self, from: &SmcConfig<S>, to: &SmcConfig<S>, w: Wheels<S>) {
        let d_hat = self.estimate(from, w);
        *self = Self::with_estimate(to, w, d_hat);
    }

    /// The estimate d̂ = z + c·w [rad/s²] this state gives at `w` (zero without observer).
    pub fn estimate(&self, config: &SmcConfig<S>, w: Wheels<S>) -> Wheels<S> {
        match config.observer() {
            Some(o) => o.estimate(self.z, w.map(S::sanitize)),
            None => Wheels::splat(S::ZERO),
        }
    }

    /// The observer state z [rad/s²].
    pub fn z(&self) -> Wheels<S> {
        self.z
    }
}

impl<S: Scalar> VelocityController<S> for SmcConfig<S> {
    type State = SmcState<S>;

    fn new_state(&self, w0: Wheels<S>) -> SmcState<S> {
        SmcState::new(self, w0)
    }

    fn reset_state(&self, state: &mut SmcState<S>, w: Wheels<S>) {
        state.reset(self, w);
    }

    fn step(&self, state: &mut SmcState<S>, input: &VelocityInput<S>) -> StepRecord<S> {
        SmcConfig::step(self, state, input)
    }
}
