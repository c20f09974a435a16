//! The host link: protocol messages → application commands.

use ndo_smc_app::{Command, Wheels};
use ndo_smc_protocol::{Command as Wire, LinkStats, Message};

/// A decoded, checked message as the application's command.
pub fn command(message: &Message) -> Command {
    match message.command {
        Wire::Reference { w_ref, w_ref_dot } => Command::Reference {
            w_ref: Wheels::from(w_ref),
            w_ref_dot: Wheels::from(w_ref_dot),
        },
        Wire::Arm => Command::Arm,
        Wire::Disarm => Command::Disarm,
    }
}

/// What the UART task reports to the telemetry loop.
#[derive(Clone, Copy, Debug, Default, defmt::Format)]
pub struct LinkStatus {
    /// Frames accepted and dropped by cause.
    pub frames: LinkStats,
    /// Accepted commands dropped because the command queue was full.
    pub queue_full: u32,
}
