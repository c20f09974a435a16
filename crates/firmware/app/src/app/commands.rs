//! The drive's commands, applied between ticks: references, arming, the safe states, the
//! open-loop test.

use ndo_smc::{Scalar, SmcState, Wheels};

use super::{AppConfig, AppState};
use crate::ReferenceState;
use crate::safety::Streak;
use crate::{Command, Mode, Refusal};

impl<S: Scalar> AppConfig<S> {
    /// Applies `command` now (between ticks, or from [`tick`](Self::tick)'s list),
    /// with the speeds and clock of the last tick.
    ///
    /// # Errors
    /// [`Refusal`] if the command was not carried out: a reference while not running
    /// or not finite (also counted in [`AppState::rejected_commands`]), an `Arm` while a
    /// fault is latched (`ClearFaults` first), an `Arm` while a wheel is over speed (the
    /// drive then latches that fault), an `Arm` before the polarity is confirmed, an
    /// `OpenLoop` while the loop drives, a fault is latched or a torque is not finite.
    pub fn command(&self, state: &mut AppState<S>, command: Command) -> Result<(), Refusal> {
        match command {
            Command::Reference { w_ref, w_ref_dot } => {
                let result = if state.mode != Mode::Running {
                    Err(Refusal::NotRunning)
                } else if state.reference.command(
                    &self.reference,
                    w_ref,
                    w_ref_dot,
                    state.last_now_us,
                ) {
                    Ok(())
                } else {
                    Err(Refusal::NonFinite)
                };
                if result.is_err() {
                    state.rejected_commands = state.rejected_commands.saturating_add(1);
                }
                result
            }
            Command::Arm => {
                if state.mode == Mode::Running {
                    return Ok(());
                }
                // A latched fault is cleared only by its own command, after someone has
                // looked at it: arming is not the way to acknowledge a runaway.
                if let Mode::Faulted(fault) = state.mode {
                    return Err(Refusal::FaultLatched(fault));
                }
                if !self.polarity_confirmed {
                    return Err(Refusal::PolarityUnconfirmed);
                }
                if let Some(fault) = self.safety.over_speed(state.last_w, state.moved) {
                    state.mode = Mode::Faulted(fault);
                    return Err(Refusal::Faulted(fault));
                }
                // Holding zero, the loop already runs: keep its observer (no bump).
                if !self.loop_runs(state) {
                    state.controller = SmcState::new(&self.smc, state.w);
                }
                state.reference = ReferenceState::armed(state.last_now_us);
                state.stale_periods = Wheels::splat(0);
                state.direction = Wheels::splat(Streak::default());
                state.off_periods = 0;
                state.brake_override = false;
                state.link_lost = false;
                state.mode = Mode::Running;
                Ok(())
            }
            Command::Disarm | Command::Brake => {
                state.mode = Mode::Disarmed;
                state.brake_override = command == Command::Brake;
                state.link_lost = false;
                Ok(())
            }
            Command::ClearFaults => {
                if matches!(state.mode, Mode::Faulted(_)) {
                    state.mode = Mode::Disarmed;
                }
                state.link_lost = false;
                Ok(())
            }
            Command::OpenLoop { torque } => self.start_open_loop(state, torque),
        }
    }

    /// `OpenLoop`: refused while the loop drives or a fault is latched; the torque
    /// clamped to the open-loop limit.
    fn start_open_loop(&self, state: &mut AppState<S>, torque: Wheels<f32>) -> Result<(), Refusal> {
        if let Mode::Faulted(fault) = state.mode {
            return Err(Refusal::FaultLatched(fault));
        }
        if self.loop_runs(state) {
            return Err(Refusal::Driving);
        }
        if !(torque.right.is_finite() && torque.left.is_finite()) {
            return Err(Refusal::NonFinite);
        }
        let now = state.last_now_us;
        if state.mode != Mode::OpenLoop {
            state.open_loop.started_us = now;
            state.stale_periods = Wheels::splat(0);
            state.off_periods = 0;
            state.brake_override = false;
            state.link_lost = false;
            state.mode = Mode::OpenLoop;
        }
        // Not f32::clamp: its check of the bounds can panic (and links float formatting).
        let clamp = |t: f32, l: f32| {
            if t > l {
                l
            } else if t < -l {
                -l
            } else {
                t
            }
        };
        state.open_loop.torque = torque.zip_with(self.open_loop_limit, clamp);
        state.open_loop.last_us = now;
        Ok(())
    }
}
