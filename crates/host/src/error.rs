//! Everything that can go wrong on the host side, each with what to do about it.

use ndo_smc_protocol::link::Rejection;

/// A host-side error.
#[derive(Debug, thiserror::Error)]
pub enum HostError {
    /// The serial port does not exist or cannot be opened.
    #[error("cannot open {port}: {reason} (serial ports found: {available})")]
    Port {
        /// The port asked for.
        port: String,
        /// The system's reason.
        reason: String,
        /// What `ports` would list, comma-separated, or "none".
        available: String,
    },
    /// Reading or writing the transport failed.
    #[error("link I/O: {0}")]
    Io(#[from] std::io::Error),
    /// No answer in time.
    #[error(
        "no answer to {what} within {ms} ms (is the board powered, on this port, at this baud rate?)"
    )]
    Timeout {
        /// The request.
        what: String,
        /// The time waited.
        ms: u128,
    },
    /// The board speaks another protocol version.
    #[error(
        "incompatible board: it speaks protocol version {board}, this host {host}; update the \
         firmware or the host tool so that both match"
    )]
    Incompatible {
        /// The board's version.
        board: u8,
        /// Ours.
        host: u8,
    },
    /// The board refused the request; nothing changed on the board.
    #[error("board rejected {what}: {reason}")]
    Rejected {
        /// The request.
        what: String,
        /// Its reason.
        reason: Rejection,
    },
    /// The board answered something that does not fit the request.
    #[error("unexpected answer to {what}: {answer}")]
    Unexpected {
        /// The request.
        what: String,
        /// What came.
        answer: String,
    },
    /// A value cannot be sent (NaN or infinite).
    #[error("cannot send {what}: {reason}")]
    Encode {
        /// The request.
        what: String,
        /// Why.
        reason: ndo_smc_protocol::EncodeError,
    },
    /// A file (TOML parameters, CSV profile or log) is wrong; names the place.
    #[error("{path}: {reason}")]
    File {
        /// The file.
        path: String,
        /// What is wrong, with the field or line.
        reason: String,
    },
}
