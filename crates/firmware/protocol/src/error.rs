//! Why a frame was dropped, or could not be built.

use core::fmt;

/// Why a received frame was dropped (see the crate docs for each cause).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum FrameError {
    /// More than [`crate::MAX_ENCODED`] bytes before the delimiter.
    Oversize,
    /// The receiver reported a byte lost or garbled in this frame (UART overrun,
    /// framing, noise or parity error; see [`crate::Decoder::line_error`]).
    Line,
    /// Not a valid COBS encoding.
    Cobs,
    /// Too short to hold a message and its checksum.
    Truncated,
    /// The CRC-32 does not match the payload.
    Checksum,
    /// The checksum matches but the bytes are not one postcard `Message`.
    Payload,
    /// A reference value is NaN or infinite.
    NonFinite,
    /// The sequence number `seq` is not newer than the last accepted `last`.
    Replayed {
        /// The rejected message's sequence number.
        seq: u32,
        /// The last accepted sequence number.
        last: u32,
    },
}

impl fmt::Display for FrameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FrameError::Oversize => write!(f, "frame longer than {} bytes", crate::MAX_ENCODED),
            FrameError::Line => f.write_str("byte lost or garbled on the line"),
            FrameError::Cobs => f.write_str("frame is not valid COBS"),
            FrameError::Truncated => f.write_str("frame too short for a message and its CRC"),
            FrameError::Checksum => f.write_str("CRC-32 mismatch"),
            FrameError::Payload => f.write_str("payload is not one message"),
            FrameError::NonFinite => f.write_str("reference is not finite"),
            FrameError::Replayed { seq, last } => {
                write!(f, "sequence number {seq} is not newer than {last}")
            }
        }
    }
}

impl core::error::Error for FrameError {}

/// Why [`crate::encode`] refused a message.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum EncodeError {
    /// A reference value is NaN or infinite: the board would drop the frame.
    NonFinite,
    /// The serialiser failed (cannot happen for a `Message`: its size is bounded by
    /// [`crate::MAX_PAYLOAD`]; kept so that the encoder never panics).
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
