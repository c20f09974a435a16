//! Why a frame could not be built (why one was dropped: `link::LinkError`).

use core::fmt;

/// Why `link::encode_host` or `link::encode_board` refused a message.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum EncodeError {
    /// A reference or parameter value is NaN or infinite: the board would drop the frame.
    NonFinite,
    /// The body does not fit the direction's largest frame (no message the board or the
    /// host builds is longer: `tests/link_frames.rs`; kept so that the encoder never
    /// panics).
    Serialize,
}

impl fmt::Display for EncodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EncodeError::NonFinite => f.write_str("command.reference: must be finite"),
            EncodeError::Serialize => f.write_str("message does not fit a frame"),
        }
    }
}

impl core::error::Error for EncodeError {}
