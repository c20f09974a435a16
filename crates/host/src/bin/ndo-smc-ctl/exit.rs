//! How a command ends: one exit code per kind of outcome, so that scripts can tell a
//! board that refused from one that is not there (the table is in docs/board.md).

use ndo_smc_host::HostError;

/// Done as asked.
pub const OK: u8 = 0;
/// The board stopped driving on its own during `drive` or `play` (a latched fault, a
/// link-loss stop, disarmed by someone else); `commission`: a test stopped (a fault,
/// the speed limit) or a wheel did not move.
pub const BOARD_STOPPED: u8 = 1;
/// The command line is wrong (clap's own code for a usage error).
pub const USAGE: u8 = 2;
/// The board refused the request, or a file, assignment or option value is wrong:
/// nothing was changed.
pub const REFUSED: u8 = 65;
/// No such port, nothing listening, the link broke.
pub const UNAVAILABLE: u8 = 69;
/// No answer in time.
pub const TIMEOUT: u8 = 75;
/// The board speaks another protocol version or answered out of turn.
pub const PROTOCOL: u8 = 76;
/// Stopped by Ctrl-C (after disarming): 128 + SIGINT, as shells report it.
pub const INTERRUPTED: u8 = 130;

/// Why a command did not finish as asked.
#[derive(Debug)]
pub enum Failure {
    /// The host library's error.
    Host(HostError),
    /// The command line is wrong (beyond what clap checks).
    Usage(String),
    /// The board stopped on its own; what it said.
    BoardStopped(String),
    /// Ctrl-C.
    Interrupted,
    /// `commission` found no polarity.
    Commission(ndo_smc_host::commission::CommissionError),
}

impl From<HostError> for Failure {
    fn from(e: HostError) -> Self {
        Self::Host(e)
    }
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Host(e) => write!(f, "{e}"),
            Self::Usage(why) => write!(f, "{why}"),
            Self::BoardStopped(what) => write!(f, "the board stopped on its own: {what}"),
            Self::Interrupted => write!(f, "interrupted"),
            Self::Commission(e) => write!(f, "commission: {e}"),
        }
    }
}

impl Failure {
    /// The process exit code.
    pub fn code(&self) -> u8 {
        match self {
            Self::Host(e) => host_code(e),
            Self::Usage(_) => USAGE,
            Self::BoardStopped(_) => BOARD_STOPPED,
            Self::Interrupted => INTERRUPTED,
            Self::Commission(e) => {
                use ndo_smc_host::commission::CommissionError as E;
                match e {
                    E::Host(h) => host_code(h),
                    E::Option { .. } => REFUSED,
                    E::DidNotMove { .. } | E::OverSpeed { .. } | E::BoardStopped { .. } => {
                        BOARD_STOPPED
                    }
                    E::Interrupted => INTERRUPTED,
                }
            }
        }
    }
}

/// The code of a host library error.
fn host_code(e: &HostError) -> u8 {
    match e {
        HostError::Rejected { .. } | HostError::File { .. } | HostError::Encode { .. } => REFUSED,
        HostError::Port { .. } | HostError::Io(_) => UNAVAILABLE,
        HostError::Timeout { .. } => TIMEOUT,
        HostError::Incompatible { .. } | HostError::Unexpected { .. } => PROTOCOL,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndo_smc_host::protocol::Rejection;

    #[test]
    fn each_kind_of_outcome_has_its_own_code() {
        let rejected = Failure::from(HostError::Rejected {
            what: "set".into(),
            reason: Rejection::UnknownSession,
        });
        let port = Failure::from(HostError::Port {
            port: "/dev/x".into(),
            reason: "gone".into(),
            available: "none".into(),
        });
        let timeout = Failure::from(HostError::Timeout {
            what: "identify".into(),
            ms: 500,
        });
        let version = Failure::from(HostError::Incompatible { board: 1, host: 3 });
        let codes = [
            rejected.code(),
            port.code(),
            timeout.code(),
            version.code(),
            Failure::Usage(String::new()).code(),
            Failure::BoardStopped(String::new()).code(),
            Failure::Interrupted.code(),
        ];
        assert_eq!(
            codes,
            [
                REFUSED,
                UNAVAILABLE,
                TIMEOUT,
                PROTOCOL,
                USAGE,
                BOARD_STOPPED,
                INTERRUPTED
            ]
        );
        assert!(codes.iter().all(|&c| c != OK));
    }

    #[test]
    fn commission_outcomes_reuse_the_table() {
        use ndo_smc_host::commission::CommissionError as E;
        let code = |e| Failure::Commission(e).code();
        let moved = E::DidNotMove {
            side: "right",
            counts: 0,
            time_s: 1.0,
            torque: 0.3,
        };
        assert_eq!(code(moved), BOARD_STOPPED);
        let option = E::Option {
            field: "--torque",
            reason: String::new(),
        };
        assert_eq!(code(option), REFUSED);
        assert_eq!(code(E::Interrupted), INTERRUPTED);
        let timeout = E::Host(HostError::Timeout {
            what: "open loop".into(),
            ms: 500,
        });
        assert_eq!(code(timeout), TIMEOUT);
    }
}
