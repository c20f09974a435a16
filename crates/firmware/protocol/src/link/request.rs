//! What the host sends.

use serde::{Deserialize, Serialize};

use super::Params;
use super::params::ParamGroup;

/// One frame's body from the host.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct HostMessage {
    /// The host's session: chosen afresh at every host start and opened with
    /// [`Request::Identify`] (see [`super::Session`]).
    pub session: u32,
    /// Sequence number within the session; each must be newer than the last accepted
    /// one (serial-number arithmetic, [`crate::SequenceFilter`]).
    pub seq: u32,
    /// What to do.
    pub request: Request,
}

/// A request. The variant order is part of the wire format (postcard writes the index):
/// append, never reorder; a change of meaning needs a new [`super::PROTOCOL_VERSION`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Request {
    /// Track these wheel speeds (not acknowledged: it is repeated at the command rate;
    /// a refusal is answered with a rejection, and counted in the telemetry).
    Reference {
        /// w_d `[right, left]` [rad/s]; finite.
        w_ref: [f32; 2],
        /// ẇ_d `[right, left]` [rad/s²]; finite.
        w_ref_dot: [f32; 2],
    },
    /// Opens the session (resets the sequence rule) and asks for the board's identity.
    Identify,
    /// Enable the drive from a zero reference. Refused while a fault is latched.
    Arm,
    /// Stop driving: the configured safe output.
    Disarm,
    /// Stop driving and brake both wheels, whatever the safe output.
    Brake,
    /// Clear a latched fault or a link-loss stop (the drive stays disarmed), and the
    /// fault register's first fault.
    ClearFaults,
    /// Read one parameter group.
    GetParams(ParamGroup),
    /// Replace one parameter group; validated with the rest of the configuration and
    /// applied at the next control tick, or rejected with nothing changed.
    SetParams(Params),
    /// Write the running parameters to the board's store (refused unless the drive is
    /// disarmed with the bridges in their safe output: not running, not holding zero).
    SaveParams,
    /// Read the fault register ([`super::FaultReport`]).
    ReadFaults,
    /// Restart the board (answered first; refused while the drive runs or a save is
    /// running).
    Reboot,
    /// Erase the stored parameters and restart on the defaults (answered first; refused
    /// while the drive runs or a save is running).
    FactoryReset,
    /// Drive the bridges open loop (the velocity law off) at the duty that gives these
    /// wheel torques at standstill, for commissioning: finding which way each wheel
    /// counts. Accepted only while disarmed and not faulted (or already open loop, which
    /// it refreshes); the board clamps the torque, stops on its own after its time
    /// limit and when no `OpenLoop` came for `safety.command_timeout_s`, and keeps its
    /// over-speed and stale-encoder checks. Appended in version 5.
    OpenLoop {
        /// Wheel torques `[right, left]` [N m]; finite.
        torque: [f32; 2],
    },
}

impl Request {
    /// `true` if every number it carries is finite.
    pub fn is_finite(&self) -> bool {
        match self {
            Request::Reference { w_ref, w_ref_dot } => {
                w_ref.iter().chain(w_ref_dot.iter()).all(|x| x.is_finite())
            }
            Request::SetParams(p) => p.is_finite(),
            Request::OpenLoop { torque } => torque.iter().all(|x| x.is_finite()),
            _ => true,
        }
    }
}
