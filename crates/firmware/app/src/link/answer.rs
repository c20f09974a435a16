//! What the service hands back for a request: a frame to send, nothing, or work for
//! outside the control task ([`Deferred`]), which the control period passes on to the
//! board's idle task through its outgoing queue ([`super::Outgoing`]).

use ndo_smc_protocol::link::BoardMessage;

use super::Settings;

/// What a request asks the caller to do.
#[derive(Clone, Debug, PartialEq)]
pub enum Answer {
    /// Send this.
    Reply(BoardMessage),
    /// Nothing to send (a reference taken).
    Silent,
    /// Do this outside the control task (slow, or the last thing the board does).
    Defer(Deferred),
}

/// Work a request hands to the board's idle task: too slow for the control task, or a
/// restart.
#[derive(Clone, Debug, PartialEq)]
pub enum Deferred {
    /// Save these settings to the store, then answer `seq` with
    /// [`super::Service::saved`] and report the result with
    /// [`super::Service::save_finished`].
    Save {
        /// The request's sequence number.
        seq: u32,
        /// What to write.
        settings: Settings,
    },
    /// Build `candidate` ([`super::Built::new`], [`super::Prepared::build`]) and hand the
    /// result back for [`super::swap_prepared`] ([`super::Service::adopt_prepared`]
    /// answers `seq`). Until then the service holds the requests that read or change the
    /// settings ([`super::Service::holds`]).
    Apply {
        /// The `SetParams` request's sequence number.
        seq: u32,
        /// The running settings with the request's group replaced.
        candidate: Settings,
    },
    /// Send `ack`, then restart the board; with `erase`, erase the parameter store first
    /// (a factory reset).
    Restart {
        /// The acknowledgement to send before restarting.
        ack: BoardMessage,
        /// Erase the stored parameters before the restart.
        erase: bool,
    },
}
