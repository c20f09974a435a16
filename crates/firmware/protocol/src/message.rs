//! What the host sends: a sequence number and a command.

use serde::{Deserialize, Serialize};

/// One message from the host. Wheel pairs are `[right, left]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Message {
    /// Sequence number; each message must be newer than the last accepted one
    /// (serial-number arithmetic, see [`crate::SequenceFilter`]).
    pub seq: u32,
    /// What to do.
    pub command: Command,
}

/// A command to the wheel driver. The variant order is part of the wire format
/// (postcard writes the variant index): append, never reorder.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Command {
    /// Track these wheel speeds (index 0).
    Reference {
        /// Wheel-speed reference w_d, `[right, left]` [rad/s]; finite.
        w_ref: [f32; 2],
        /// Its derivative ẇ_d, `[right, left]` [rad/s²]; finite (0 for a step).
        w_ref_dot: [f32; 2],
    },
    /// Clear a latched fault and enable the drive, starting from a zero reference (index 1).
    Arm,
    /// Put the drive in its safe state until the next `Arm` (index 2).
    Disarm,
}

impl Message {
    /// `true` if every number the command carries is finite.
    pub fn is_finite(&self) -> bool {
        match self.command {
            Command::Reference { w_ref, w_ref_dot } => {
                w_ref.iter().chain(w_ref_dot.iter()).all(|x| x.is_finite())
            }
            Command::Arm | Command::Disarm => true,
        }
    }
}
