//! The interface shared by the velocity controllers (SMC, SMC-NDO, PI).

use crate::{InputFault, StepRecord, VelocityInput, Wheels};

/// A wheel-velocity controller: an immutable configuration driving a separate state.
///
/// Implemented by [`crate::SmcConfig`] (with or without observer) and [`crate::PiConfig`],
/// so a harness can run any of them through one generic loop.
pub trait VelocityController<S> {
    /// The controller's mutable state (plain data: copied, compared, printed).
    type State: Clone + core::fmt::Debug;

    /// A fresh state for a robot whose wheels turn at `w0` [rad/s].
    fn new_state(&self, w0: Wheels<S>) -> Self::State;

    /// Re-seeds `state` as if the controller had just been started at wheel speeds `w` [rad/s].
    fn reset_state(&self, state: &mut Self::State, w: Wheels<S>);

    /// One control period: reads `input`, advances `state`, returns the torque and telemetry.
    fn step(&self, state: &mut Self::State, input: &VelocityInput<S>) -> StepRecord<S>;

    /// The inputs the last [`step`](Self::step) on `state` rejected (it then returned its
    /// safe output). The default is for controllers that check nothing: never a fault.
    fn fault(&self, state: &Self::State) -> InputFault {
        let _ = state;
        InputFault::NONE
    }
}
