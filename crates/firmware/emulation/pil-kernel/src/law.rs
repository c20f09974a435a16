//! The step under test: the core's `Cascade` (the `ndo-smc` Kanayama outer loop in
//! `f32` feeding a velocity law over scalar `S`), the same type the SIL harness's
//! `CoreLaw` runs, so both convert with `S::from_f32` and create the velocity state from
//! the first measured speeds (SMC-NDO: z₀ = −c·w₀, so d̂₀ = 0) in one place.
//!
//! [`build`] turns a [`Header`] into a concrete [`Law`] and hands it to a [`Visit`]or,
//! so that the replay loop is monomorphised per law and no dispatch happens inside
//! the measured window.

use crate::header::{Header, Probe, ScalarKind, VelocityKind};
use crate::record::{Input, Output};
pub use crate::scalar::WireScalar;
#[cfg(feature = "fixed-point")]
use ndo_smc::I16F16;
use ndo_smc::{
    Cascade, ConfigError, EncoderSpeed, NominalModel, OuterLoop, PiConfig, SmcConfig,
    SpeedEstimator, VelocityController, VelocityInput,
};

/// Where the measured part of a step runs: the image brackets it with the
/// instruction-count markers, the host runs it plainly ([`Unmeasured`]).
pub trait Window {
    /// Runs `f(input)` inside the window and returns its result.
    fn measure<T, U>(&mut self, input: T, f: impl FnOnce(T) -> U) -> U;
}

/// A [`Window`] that measures nothing (the host side).
#[derive(Clone, Copy, Debug, Default)]
pub struct Unmeasured;

impl Window for Unmeasured {
    fn measure<T, U>(&mut self, input: T, f: impl FnOnce(T) -> U) -> U {
        f(input)
    }
}

/// The core's [`Cascade`] (outer loop + velocity law `C` over `S`, with its state), the
/// speed estimator it may read, and what the probe measures of it.
#[derive(Clone, Debug)]
pub struct Law<S: WireScalar, C: VelocityController<S>> {
    cascade: Cascade<S, C>,
    /// With an estimator the law reads its speed from the input's counts, as the SIL's
    /// `CoreLaw` does: estimate → `to_f32` → cascade, then the applied torque fed back.
    encoder: Option<EncoderSpeed<S, u32>>,
    probe: Probe,
}

impl<S: WireScalar, C: VelocityController<S>> Law<S, C> {
    /// A law with fresh state; `probe` selects what [`Law::step`] measures; with
    /// `estimator` the law reads the speed it estimates from the counts.
    pub fn new(
        outer: OuterLoop,
        velocity: C,
        estimator: Option<SpeedEstimator<S>>,
        probe: Probe,
    ) -> Self {
        Self {
            cascade: Cascade::new(outer, velocity),
            encoder: estimator.map(EncoderSpeed::new),
            probe,
        }
    }

    /// One control period. Never fails. The state is created before the window on
    /// the first call, so no window holds that one-off cost. The estimator (if any)
    /// runs outside the window: its own run (`estimator`) measures it.
    pub fn step<W: Window>(&mut self, x: &Input, window: &mut W) -> Output {
        let w_hat = self.encoder.as_mut().map(|e| e.read(x.counts).w);
        let w = w_hat.map_or(x.w, |w| w.map(S::to_f32));
        let cascade = &mut self.cascade;
        cascade.prime(w);
        let (wheel_ref, record, fault) = match self.probe {
            Probe::Step => {
                let s = window.measure(x, |x| cascade.step(&x.reference, &x.pose, w));
                (s.wheel_ref, s.record, s.fault)
            }
            Probe::Velocity => {
                let (r, outer_fault) = cascade.outer_step(&x.reference, &x.pose, w);
                let input = VelocityInput::from_f32(w, r.w_ref, r.w_ref_dot);
                let (record, fault) = window.measure(&input, |i| cascade.velocity_step(i));
                (r, record, outer_fault | fault)
            }
            Probe::Outer => {
                let (r, outer_fault) =
                    window.measure(x, |x| cascade.outer_step(&x.reference, &x.pose, w));
                let input = VelocityInput::from_f32(w, r.w_ref, r.w_ref_dot);
                let (record, fault) = cascade.velocity_step(&input);
                (r, record, outer_fault | fault)
            }
        };
        if let Some(e) = self.encoder.as_mut() {
            e.applied(record.torque);
        }
        Output::new(&wheel_ref, &record, fault, w_hat)
    }
}

/// Receives the concrete law [`build`] made.
pub trait Visit {
    /// What the visit returns.
    type Out;
    /// Called once with the law.
    fn visit<S: WireScalar, C: VelocityController<S>>(self, law: Law<S, C>) -> Self::Out;
}

/// Why [`build`] made no law.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BuildError {
    /// The core rejected a parameter (the error names the field).
    Config(ConfigError),
    /// The header asks for a scalar this build leaves out (Q16.16 without the
    /// `fixed-point` feature).
    NotBuilt(ScalarKind),
}

impl core::fmt::Display for BuildError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Config(e) => e.fmt(f),
            Self::NotBuilt(s) => write!(f, "this build leaves out the {s:?} laws"),
        }
    }
}

impl From<ConfigError> for BuildError {
    fn from(e: ConfigError) -> Self {
        Self::Config(e)
    }
}

/// Builds the law `header` describes (the core validates every parameter) and passes
/// it to `visitor`.
///
/// # Errors
/// The core's [`ConfigError`] naming the offending field, or [`BuildError::NotBuilt`].
pub fn build<V: Visit>(header: &Header, visitor: V) -> Result<V::Out, BuildError> {
    let h = header;
    let model = NominalModel::new(&h.robot)?;
    let outer = OuterLoop::new(&model, &h.outer)?;
    let observer = match h.velocity {
        VelocityKind::SmcNdo => Some(&h.observer),
        VelocityKind::Pi | VelocityKind::Smc => None,
    };
    Ok(match (h.velocity, h.scalar) {
        (VelocityKind::Pi, ScalarKind::F32) => visitor.visit(Law::<f32, _>::new(
            outer,
            PiConfig::new(&model, &h.pi, h.period_s)?,
            speed_estimator(&model, h)?,
            h.probe,
        )),
        #[cfg(feature = "fixed-point")]
        (VelocityKind::Pi, ScalarKind::I16F16) => visitor.visit(Law::<I16F16, _>::new(
            outer,
            PiConfig::new(&model, &h.pi, h.period_s)?,
            speed_estimator(&model, h)?,
            h.probe,
        )),
        (VelocityKind::Smc | VelocityKind::SmcNdo, ScalarKind::F32) => {
            visitor.visit(Law::<f32, _>::new(
                outer,
                SmcConfig::new(&model, &h.smc, observer, h.period_s)?,
                speed_estimator(&model, h)?,
                h.probe,
            ))
        }
        #[cfg(feature = "fixed-point")]
        (VelocityKind::Smc | VelocityKind::SmcNdo, ScalarKind::I16F16) => {
            visitor.visit(Law::<I16F16, _>::new(
                outer,
                SmcConfig::new(&model, &h.smc, observer, h.period_s)?,
                speed_estimator(&model, h)?,
                h.probe,
            ))
        }
        #[cfg(not(feature = "fixed-point"))]
        (_, ScalarKind::I16F16) => return Err(BuildError::NotBuilt(ScalarKind::I16F16)),
    })
}

/// The header's speed estimator in the law's scalar, built as the SIL builds it.
fn speed_estimator<S: WireScalar>(
    model: &NominalModel,
    h: &Header,
) -> Result<Option<SpeedEstimator<S>>, ConfigError> {
    h.estimator
        .map(|p| SpeedEstimator::new(model, &p, h.period_s))
        .transpose()
}

#[cfg(test)]
mod tests;
