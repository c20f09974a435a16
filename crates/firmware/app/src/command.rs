//! What the host asks for (already decoded and checked by the link layer).

use ndo_smc::Wheels;

/// A command to the drive.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Command {
    /// Track these wheel speeds: reference w_d [rad/s] and its derivative ẇ_d
    /// [rad/s²], both clamped to the configured limits; ignored unless running, and if
    /// any value is not finite.
    Reference {
        /// w_d [rad/s].
        w_ref: Wheels<f32>,
        /// ẇ_d [rad/s²].
        w_ref_dot: Wheels<f32>,
    },
    /// Clear a latched fault (unless a wheel is still over speed) and run, starting
    /// from a zero reference and a fresh observer.
    Arm,
    /// Stop driving: bridges to the safe state.
    Disarm,
    /// Stop driving and brake, whatever `safety.safe_output` says (until the next
    /// `Arm` or `Disarm`).
    Brake,
    /// Clear a latched fault or a link-loss stop, staying disarmed.
    ClearFaults,
    /// Drive the bridges open loop at the duty that gives these wheel torques \[N m\] at
    /// standstill (clamped to ± [`crate::OPEN_LOOP_TORQUE_MAX`] and the robot's
    /// limits), for commissioning. Accepted while disarmed and not faulted, or while
    /// already open loop (then it sets the new torque and restarts the command
    /// timeout); ends after [`crate::OPEN_LOOP_MAX_S`], after `safety.command_timeout_s`
    /// without one (a link-loss stop), on `Disarm`, `Brake`, `Arm` or a fault.
    OpenLoop {
        /// τ [N m], wheel coordinates.
        torque: Wheels<f32>,
    },
}

/// Why [`crate::AppConfig::command`] did not carry out a command.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Refusal {
    /// A reference while the drive is not running (disarmed, faulted, stopped after a
    /// link loss): `Arm` first.
    NotRunning,
    /// A reference value is NaN or infinite.
    NonFinite,
    /// `Arm` while a wheel is over speed: the fault is latched again.
    Faulted(crate::Fault),
    /// `Arm` while a fault is latched: `ClearFaults` first.
    FaultLatched(crate::Fault),
    /// `Arm` while `encoder.polarity_confirmed` is `false`: commission the wheels first.
    PolarityUnconfirmed,
    /// `OpenLoop` while the velocity loop drives the bridges: `Disarm` first.
    Driving,
}

impl core::fmt::Display for Refusal {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Refusal::NotRunning => f.write_str("drive not running (arm first)"),
            Refusal::NonFinite => f.write_str("reference not finite"),
            Refusal::Faulted(fault) => write!(f, "fault latched: {fault:?}"),
            Refusal::FaultLatched(fault) => write!(f, "fault latched: {fault:?} (clear it first)"),
            Refusal::PolarityUnconfirmed => {
                f.write_str("wheel polarity not confirmed (run ndo-smc-ctl commission)")
            }
            Refusal::Driving => f.write_str("the velocity loop drives (disarm first)"),
        }
    }
}
