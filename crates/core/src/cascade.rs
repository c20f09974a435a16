//! The whole controller of one robot: Kanayama outer loop (`f32`) → quantise → velocity
//! law over scalar `S`, with the velocity law's state.
//!
//! Every caller that runs the two loops together (the SIL harness, the processor-in-the-loop
//! image) composes them here, so they agree bit for bit: the outer loop's wheel references
//! and the measured speeds are converted with [`Scalar::from_f32`] once per period, and the
//! velocity state is created from the first measured speeds (for SMC-NDO z₀ = −c·w₀, so
//! d̂₀ = 0).

use crate::{
    InputFault, OuterLoop, Pose, ReferenceState, Scalar, StepRecord, VelocityController,
    VelocityInput, WheelReference, Wheels,
};
use core::marker::PhantomData;

/// Names of the values one period of a [`Cascade`] produces, in the order the replay
/// files of the SIL and the PIL kernel store them: the outer loop's wheel references
/// (w_d \[rad/s\], ẇ_d \[rad/s²\]), pose errors (e_x, e_y \[m\], e_θ \[rad\]) and
/// commands (v_d \[m/s\], ω_d \[rad/s\]), then the velocity law's torque and unclamped
/// torque \[N m\], s \[rad/s\] and d̂ \[rad/s²\], each right then left.
pub const CASCADE_SIGNALS: [&str; 17] = [
    "w_ref_r",
    "w_ref_l",
    "w_ref_dot_r",
    "w_ref_dot_l",
    "e_x",
    "e_y",
    "e_theta",
    "v_d",
    "omega_d",
    "tau_r",
    "tau_l",
    "tau_unsat_r",
    "tau_unsat_l",
    "s_r",
    "s_l",
    "d_hat_r",
    "d_hat_l",
];

/// What one period of a [`Cascade`] produced.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct CascadeStep<S> {
    /// The outer loop's wheel references (w_d \[rad/s\], ẇ_d \[rad/s²\]) and pose errors.
    pub wheel_ref: WheelReference,
    /// The velocity law's record (torque \[N m\], s \[rad/s\], d̂ \[rad/s²\], flags).
    pub record: StepRecord<S>,
    /// The inputs either loop rejected this period (each then gave its safe output).
    pub fault: InputFault,
}

/// Outer loop + velocity law `C` over `S`, with `C`'s state (created at the first step).
#[derive(Clone, Debug)]
pub struct Cascade<S: Scalar, C: VelocityController<S>> {
    outer: OuterLoop,
    velocity: C,
    state: Option<C::State>,
    _scalar: PhantomData<S>,
}

impl<S: Scalar, C: VelocityController<S>> Cascade<S, C> {
    /// Both loops, validated by their builders, with no state yet.
    pub fn new(outer: OuterLoop, velocity: C) -> Self {
        Self {
            outer,
            velocity,
            state: None,
            _scalar: PhantomData,
        }
    }

    /// The outer loop.
    pub fn outer(&self) -> &OuterLoop {
        &self.outer
    }

    /// The velocity law's configuration.
    pub fn velocity(&self) -> &C {
        &self.velocity
    }

    /// The velocity law's state, once the first period (or [`Self::prime`]) created it.
    pub fn state(&self) -> Option<&C::State> {
        self.state.as_ref()
    }

    /// Creates the velocity state from the measured speeds `w` \[rad/s\] if there is none
    /// yet (a caller that times the step primes it first, so no period holds that cost).
    pub fn prime(&mut self, w: Wheels<f32>) {
        let velocity = &self.velocity;
        self.state
            .get_or_insert_with(|| velocity.new_state(w.map(S::from_f32)));
    }

    /// The outer loop alone: wheel references for `reference`, the pose and the measured
    /// speeds `w` \[rad/s\], with the inputs it rejected.
    pub fn outer_step(
        &self,
        reference: &ReferenceState,
        pose: &Pose,
        w: Wheels<f32>,
    ) -> (WheelReference, InputFault) {
        self.outer.step_flagged(reference, pose, w)
    }

    /// The velocity law alone on an already quantised `input`, with the inputs it rejected.
    pub fn velocity_step(&mut self, input: &VelocityInput<S>) -> (StepRecord<S>, InputFault) {
        let velocity = &self.velocity;
        let state = self
            .state
            .get_or_insert_with(|| velocity.new_state(input.w));
        let record = velocity.step(state, input);
        (record, velocity.fault(state))
    }

    /// One control period: the outer loop, the conversion to `S`, the velocity law.
    /// Never fails and never panics.
    pub fn step(
        &mut self,
        reference: &ReferenceState,
        pose: &Pose,
        w: Wheels<f32>,
    ) -> CascadeStep<S> {
        let (wheel_ref, outer_fault) = self.outer_step(reference, pose, w);
        let input = VelocityInput::from_f32(w, wheel_ref.w_ref, wheel_ref.w_ref_dot);
        let (record, velocity_fault) = self.velocity_step(&input);
        CascadeStep {
            wheel_ref,
            record,
            fault: outer_fault | velocity_fault,
        }
    }
}
