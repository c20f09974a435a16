//! The host link's status for telemetry (its messages become commands through
//! `ndo_smc_app::Command::from`).

use ndo_smc_protocol::LinkStats;

/// What the UART task reports to the telemetry loop.
#[derive(Clone, Copy, Debug, Default, defmt::Format)]
pub struct LinkStatus {
    /// Frames accepted and dropped by cause.
    pub frames: LinkStats,
    /// Accepted commands dropped because the command queue was full.
    pub queue_full: u32,
}
