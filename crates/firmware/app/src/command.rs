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
}
