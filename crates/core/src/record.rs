//! The per-step output record of a velocity controller.

use crate::Wheels;

/// Everything one control step produced, for actuation and telemetry.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct StepRecord<S> {
    /// Applied (clamped) torque τ [N m]: send this to the motors.
    pub torque: Wheels<S>,
    /// Torque before the clamp [N m].
    pub torque_unsat: Wheels<S>,
    /// Sliding variable s = w − w_d [rad/s] (also reported by the PI baseline).
    pub s: Wheels<S>,
    /// Disturbance estimate d̂ used in this step [rad/s²]; zero without an observer.
    pub d_hat: Wheels<S>,
    /// `true` where the unsaturated torque was outside the wheel's limits.
    pub saturated: Wheels<bool>,
}

impl<S: crate::Scalar> StepRecord<S> {
    /// The record of a rejected step: the safe torque (also as the unsaturated one),
    /// s = 0, the given d̂ (held, or zero without an observer), no saturation.
    pub(crate) fn rejected(safe_torque: Wheels<S>, d_hat: Wheels<S>) -> Self {
        Self {
            torque: safe_torque,
            torque_unsat: safe_torque,
            s: Wheels::splat(S::ZERO),
            d_hat,
            saturated: Wheels::splat(false),
        }
    }
}

impl<S> StepRecord<S> {
    /// The same record with every number converted by `f` (e.g. `S::to_f32` for
    /// telemetry), the saturation flags kept. Lets callers convert without naming the
    /// fields, so new fields do not break them.
    pub fn map<T>(self, mut f: impl FnMut(S) -> T) -> StepRecord<T> {
        StepRecord {
            torque: self.torque.map(&mut f),
            torque_unsat: self.torque_unsat.map(&mut f),
            s: self.s.map(&mut f),
            d_hat: self.d_hat.map(&mut f),
            saturated: self.saturated,
        }
    }
}
