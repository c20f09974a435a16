//! Nonlinear disturbance observer (Chen et al. 2000), discretised (spec §4).
//!
//! Continuous form, with constant gain l [1/s] and p(w) = l·w:
//! d̂ = z + p(w), ż = −l·z − l·(p(w) + f(w) + M_n⁻¹·τ), f(w) = −M_n⁻¹·b_w·w,
//! so that for a constant lumped disturbance d [rad/s²] the error obeys ė = −l·e.
//!
//! Discrete form (both discretisations share it, only β differs):
//! d̂_k = z_k + c·w_k,
//! z_{k+1} = β·z_k − (1 − β)·(c·w_k + f(w_k) + M_n⁻¹·τ_k), c = (1 − β)/T_s,
//! with β = exp(−l·T_s) (exact, zero-order hold) or β = 1 − l·T_s (forward Euler,
//! where c = l). τ_k must be the torque actually applied, after the clamp.

use crate::error::positive;
use crate::matrix::{add, mat_vec, scale, sub};
use crate::scalar::{quantise, quantise_matrix};
use crate::{ConfigError, Field, NominalModel, Scalar, Wheels};

/// How the observer's continuous dynamics are turned into a difference equation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Discretisation {
    /// β = exp(−l·T_s): exact for a zero-order-held input; stable for every l·T_s > 0.
    #[default]
    Exact,
    /// β = 1 − l·T_s: stable only for 0 < l·T_s < 2.
    ForwardEuler,
}

/// Observer tuning in physical units.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ObserverGains {
    /// Observer gain l [1/s] (error time constant 1/l), > 0.
    pub gain: f32,
    /// Discretisation of the observer dynamics.
    pub discretisation: Discretisation,
}

impl Default for ObserverGains {
    /// [`ObserverGains::paper`].
    fn default() -> Self {
        Self::paper()
    }
}

impl ObserverGains {
    /// The paper's observer: l = 50 s⁻¹, exact discretisation.
    pub const fn paper() -> Self {
        Self {
            gain: 50.0,
            discretisation: Discretisation::Exact,
        }
    }
}

/// Quantised observer coefficients for scalar `S`. The observer state is z [rad/s²],
/// one per wheel, held by the caller (see [`crate::SmcState`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct NdoConfig<S> {
    beta: S,
    one_minus_beta: S,
    c: S,
    inertia_inv: [[S; 2]; 2],
    viscous: S,
}

impl<S: Scalar> NdoConfig<S> {
    /// Builds the observer for `model` at control period `period_s` \[s\].
    ///
    /// β is quantised first; 1 − β is then formed exactly in `S`, and c from that
    /// quantised 1 − β, so that c·T_s = 1 − β holds to the resolution of c (a mismatch
    /// would bias the steady-state estimate by (c·T_s − (1 − β))/(1 − β) of M_n⁻¹·τ).
    ///
    /// # Errors
    /// Non-finite or non-positive gain or period; forward Euler with l·T_s ∉ (0, 2)
    /// ([`ConfigError::Unstable`]); a coefficient out of `S`'s range or rounding to zero.
    pub fn new(
        model: &NominalModel,
        gains: &ObserverGains,
        period_s: f32,
    ) -> Result<Self, ConfigError> {
        let l = positive(gains.gain, Field::ObserverGain)?;
        let ts = positive(period_s, Field::Period)?;
        let lts = l * ts;
        let beta = match gains.discretisation {
            Discretisation::Exact => libm::exp(-lts),
            Discretisation::ForwardEuler => {
                if lts >= 2.0 {
                    return Err(ConfigError::Unstable(Field::ObserverGain));
                }
                1.0 - lts
            }
        };
        // |β| < 1 fits every scalar; β rounding to 0 is a valid deadbeat observer.
        let beta_exact = beta;
        let beta = S::from_f64(beta);
        let one_minus_beta = S::ONE.sub(beta);
        if one_minus_beta <= S::ZERO {
            // l·T_s below the resolution of S: the observer would never move.
            return Err(crate::scalar::unrepresentable::<S>(
                1.0 - beta_exact,
                Field::ObserverGain,
            ));
        }
        let c = quantise(one_minus_beta.to_f64() / ts, Field::ObserverGain)?;
        Ok(Self {
            beta,
            one_minus_beta,
            c,
            inertia_inv: quantise_matrix(model.inertia_inv, Field::InertiaInverse)?,
            viscous: quantise(
                f64::from(model.params().viscous_friction),
                Field::ViscousFriction,
            )?,
        })
    }

    /// Disturbance estimate d̂ = z + c·w [rad/s²] for state `z` and wheel speeds `w` [rad/s].
    pub fn estimate(&self, z: Wheels<S>, w: Wheels<S>) -> Wheels<S> {
        add(z, scale(self.c, w))
    }

    /// Next state z_{k+1} = β·z − (1 − β)·(c·w + f(w) + M_n⁻¹·τ), f(w) = −M_n⁻¹·(b_w·w),
    /// from the applied torque `torque` [N m].
    pub fn update(&self, z: Wheels<S>, w: Wheels<S>, torque: Wheels<S>) -> Wheels<S> {
        let f = mat_vec(&self.inertia_inv, scale(self.viscous, w)).map(S::neg);
        let inner = add(add(scale(self.c, w), f), mat_vec(&self.inertia_inv, torque));
        sub(scale(self.beta, z), scale(self.one_minus_beta, inner))
    }

    /// The state z = d̂ − c·w that makes the estimate at `w` equal `d_hat`
    /// (`d_hat` = 0 is the reset of spec §4: z₀ = −c·w₀).
    pub fn seed(&self, w: Wheels<S>, d_hat: Wheels<S>) -> Wheels<S> {
        sub(d_hat, scale(self.c, w))
    }

    /// β, the per-period decay of the estimation error.
    pub fn beta(&self) -> S {
        self.beta
    }

    /// 1 − β.
    pub fn one_minus_beta(&self) -> S {
        self.one_minus_beta
    }

    /// c = (1 − β)/T_s [1/s], the discrete counterpart of l.
    pub fn c(&self) -> S {
        self.c
    }
}
