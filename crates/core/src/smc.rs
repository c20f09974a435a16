//! Sliding-mode wheel-velocity law, with or without the disturbance observer (spec §4).
//!
//! s = w − w_d [rad/s];
//! τ = clamp(M_n·(ẇ_d − λ·s − K·sat(s/Φ) − d̂) + b_w·w, τ_min, τ_max) [N m].
//! Plain SMC is this same code with the observer off (d̂ ≡ 0).
//!
//! Inputs outside the configured [`InputLimits`] (or NaN, ±∞) make the step return its
//! safe output instead — zero torque, clamped into the limits — and leave the observer
//! alone; the first good step after such faults continues from the last good estimate d̂
//! (`docs/hardening.md`).

use crate::actuator::safe_torque;
use crate::error::{non_negative, positive};
use crate::matrix::{add, mat_vec, scale, sub};
use crate::scalar::{quantise, quantise_matrix};
use crate::{
    ConfigError, Field, InputFault, InputLimits, LawBounds, LimitError, NdoConfig, NominalModel,
    ObserverGains, Scalar, StepRecord, TorqueRange, VelocityController, VelocityInput, Wheels,
};

/// The switching term of the sliding-mode law.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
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
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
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

impl Default for SmcGains {
    /// [`SmcGains::paper`].
    fn default() -> Self {
        Self::paper()
    }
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
    bounds: LawBounds<S>,
    observer: Option<NdoConfig<S>>,
}

impl<S: Scalar> SmcConfig<S> {
    /// Builds SMC (`observer = None`) or SMC-NDO for `model` at period `period_s` \[s\],
    /// with the [`InputLimits::DEFAULT`] input ranges (see [`Self::with_input_limits`]).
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
            bounds: LawBounds::new(p)?,
            observer,
        })
    }

    /// The same configuration with the plausible input ranges `limits`: a step whose
    /// w, w_d or ẇ_d lies beyond them is rejected (safe output, flagged).
    ///
    /// # Errors
    /// A limit that is non-finite, not positive, below `S`'s resolution or not below
    /// its largest value ([`LimitError`] names it).
    pub fn with_input_limits(mut self, limits: &InputLimits) -> Result<Self, LimitError> {
        self.bounds.set_input_limits(limits)?;
        Ok(self)
    }

    /// One control period. Never fails or panics.
    ///
    /// Inputs within the limits: the law of the module doc, every store saturating, the
    /// torque clamped, the observer (if any) fed the clamped torque. Any input NaN, ±∞
    /// or beyond its limit: zero torque (clamped into the limits) in `torque` and
    /// `torque_unsat`, s = 0, d̂ = the held estimate, no saturation flag; the observer
    /// state is left unchanged and [`SmcState::fault`] names the rejected inputs. The
    /// first good step after a fault re-seeds the observer from the held d̂, so it
    /// neither resets nor absorbs the time it could not see.
    pub fn step(&self, state: &mut SmcState<S>, input: &VelocityInput<S>) -> StepRecord<S> {
        let b = &self.bounds;
        self.step_clamped(state, input, b.torque_limits(), b.safe_torque())
    }

    /// [`step`](Self::step) with the torque clamped to what the drive can deliver this
    /// period, `available` narrowed into the configured limits (see
    /// [`TorqueRange`]); the observer is fed that torque, so a supply that cannot reach
    /// the configured limits is not mistaken for a disturbance. `saturated` flags a clamp
    /// by either bound; a rejected input gives zero torque clamped into the narrowed
    /// range. With a range at least as wide as the limits this is exactly `step`.
    pub fn step_within(
        &self,
        state: &mut SmcState<S>,
        input: &VelocityInput<S>,
        available: &TorqueRange<S>,
    ) -> StepRecord<S> {
        let (min, max) = self.bounds.torque_limits();
        let (lo, hi) = available.narrow(min, max);
        self.step_clamped(state, input, (lo, hi), safe_torque(lo, hi))
    }

    /// The step with the clamp `[lo, hi]` and the safe output `safe` (inside it).
    #[inline(always)]
    fn step_clamped(
        &self,
        state: &mut SmcState<S>,
        input: &VelocityInput<S>,
        (lo, hi): (Wheels<S>, Wheels<S>),
        safe: Wheels<S>,
    ) -> StepRecord<S> {
        let fault = self.bounds.check(input, true);
        state.fault = fault;
        if !fault.is_empty() {
            state.resume = true;
            return StepRecord::rejected(safe, state.d_hold);
        }
        let VelocityInput {
            w,
            w_ref,
            w_ref_dot,
        } = *input;

        let s = sub(w, w_ref);
        let switching = s.map(|s| self.switch(s));
        let (d_hat, z) = match &self.observer {
            // After a fault: continue from the held estimate, z = d̂_hold − c·w.
            Some(o) if state.resume => (state.d_hold, o.seed(w, state.d_hold)),
            Some(o) => (o.estimate(state.z, w), state.z),
            None => (Wheels::splat(S::ZERO), state.z),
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
            torque_unsat.right.clamp_to(lo.right, hi.right),
            torque_unsat.left.clamp_to(lo.left, hi.left),
        );
        if let Some(o) = &self.observer {
            state.z = o.update(z, w, torque);
        }
        state.d_hold = d_hat;
        state.resume = false;
        StepRecord {
            torque,
            torque_unsat,
            s,
            d_hat,
            saturated: Wheels::new(
                torque_unsat.right < lo.right || torque_unsat.right > hi.right,
                torque_unsat.left < lo.left || torque_unsat.left > hi.left,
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

    /// The input ranges, torque limits and safe torque.
    pub fn bounds(&self) -> &LawBounds<S> {
        &self.bounds
    }
}

/// Mutable state of the sliding-mode controller: the observer's z per wheel [rad/s²]
/// (unused, and kept at zero, without an observer), the last good estimate d̂ and the
/// fault flags of the last step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct SmcState<S> {
    z: Wheels<S>,
    /// d̂ of the last good step [rad/s²], held across rejected inputs.
    d_hold: Wheels<S>,
    /// The next good step must re-seed z from `d_hold` (a fault came in between).
    resume: bool,
    fault: InputFault,
}

impl<S: Scalar> SmcState<S> {
    /// A state whose first estimate at wheel speeds `w0` [rad/s] is d̂ = 0 (z₀ = −c·w₀).
    pub fn new(config: &SmcConfig<S>, w0: Wheels<S>) -> Self {
        Self::with_estimate(config, w0, Wheels::splat(S::ZERO))
    }

    /// A state whose next estimate at wheel speeds `w` is `d_hat` [rad/s²] (a warm start).
    pub fn with_estimate(config: &SmcConfig<S>, w: Wheels<S>, d_hat: Wheels<S>) -> Self {
        let d_hat = d_hat.map(S::sanitize);
        match config.observer() {
            Some(o) => Self {
                z: o.seed(w.map(S::sanitize), d_hat),
                d_hold: d_hat,
                resume: false,
                fault: InputFault::NONE,
            },
            None => Self::default(),
        }
    }

    /// Re-seeds the observer so that the next estimate at `w` is d̂ = 0.
    pub fn reset(&mut self, config: &SmcConfig<S>, w: Wheels<S>) {
        *self = Self::new(config, w);
    }

    /// Moves the state from config `from` to config `to` keeping the next estimate at
    /// `w` unchanged, for retunes that change the observer gain (its c). Retunes of λ, K,
    /// Φ, the law or the limits need nothing: swap the config and keep the state.
    /// A pending fault recovery (and the held d̂) carries over.
    pub fn retune(&mut self, from: &SmcConfig<S>, to: &SmcConfig<S>, w: Wheels<S>) {
        let d_hat = self.estimate(from, w);
        let (resume, fault) = (self.resume, self.fault);
        *self = Self::with_estimate(to, w, d_hat);
        self.resume = resume & to.observer().is_some();
        self.fault = fault;
    }

    /// The estimate d̂ [rad/s²] the next good step at `w` [rad/s] would use: z + c·w, or
    /// the held estimate while recovering from a fault (zero without observer).
    pub fn estimate(&self, config: &SmcConfig<S>, w: Wheels<S>) -> Wheels<S> {
        match config.observer() {
            Some(_) if self.resume => self.d_hold,
            Some(o) => o.estimate(self.z, w.map(S::sanitize)),
            None => Wheels::splat(S::ZERO),
        }
    }

    /// The observer state z [rad/s²].
    pub fn z(&self) -> Wheels<S> {
        self.z
    }

    /// The inputs the last step rejected ([`InputFault::NONE`] if it ran the law).
    pub fn fault(&self) -> InputFault {
        self.fault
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

    fn fault(&self, state: &SmcState<S>) -> InputFault {
        state.fault()
    }
}
