//! Bytes in, frames out: delimiter framing and COBS, for either direction.

use super::codec::{BOARD_WIRE_MAX, HOST_WIRE_MAX, decode_body};
use super::{BoardMessage, HostMessage, LinkError};

/// Reassembles frames of at most `N` COBS bytes from a byte stream. No allocation;
/// one byte at a time, so it may run in an interrupt handler.
#[derive(Clone, Debug)]
struct FrameReader<const N: usize> {
    buf: heapless::Vec<u8, N>,
    overflowed: bool,
    line_error: bool,
}

impl<const N: usize> FrameReader<N> {
    const fn new() -> Self {
        Self {
            buf: heapless::Vec::new(),
            overflowed: false,
            line_error: false,
        }
    }

    /// One byte; at a delimiter ending a non-empty frame, the decoded COBS body in
    /// `out` (its length) or why the frame is dropped.
    fn push(&mut self, byte: u8, out: &mut [u8; N]) -> Option<Result<usize, LinkError>> {
        if byte != 0 {
            if self.buf.push(byte).is_err() {
                self.overflowed = true;
            }
            return None;
        }
        if self.buf.is_empty() && !self.overflowed && !self.line_error {
            return None;
        }
        let result = if self.overflowed {
            Err(LinkError::Oversize)
        } else if self.line_error {
            Err(LinkError::Line)
        } else {
            // Streaming `cobs::decode` into a buffer of our own, not `decode_in_place`:
            // the in-place decoder indexes its buffer with a bounds check the optimiser
            // cannot remove (cobs 0.3.0 `src/dec.rs:287`; unreachable, but a panic path
            // in the firmware). The two accept the same frames (`tests/link_properties.rs`).
            cobs::decode(&self.buf, out).map_err(|_| LinkError::Cobs)
        };
        self.buf.clear();
        self.overflowed = false;
        self.line_error = false;
        Some(result)
    }
}

/// The board's reader of host frames (see [`super::Receiver`] for the session rule).
#[derive(Clone, Debug)]
pub struct HostReader {
    frames: FrameReader<{ HOST_WIRE_MAX - 1 }>,
}

impl Default for HostReader {
    fn default() -> Self {
        Self::new()
    }
}

impl HostReader {
    /// An empty reader.
    pub const fn new() -> Self {
        Self {
            frames: FrameReader::new(),
        }
    }

    /// Feeds one byte. `None` until a delimiter ends a non-empty frame, then the
    /// message or why it was dropped.
    pub fn push(&mut self, byte: u8) -> Option<Result<HostMessage, LinkError>> {
        let mut decoded = [0u8; HOST_WIRE_MAX - 1];
        let result = self.frames.push(byte, &mut decoded)?;
        Some(result.and_then(|n| {
            let message: HostMessage = decode_body(decoded.get(..n).ok_or(LinkError::Cobs)?)?;
            if message.request.is_finite() {
                Ok(message)
            } else {
                Err(LinkError::NonFinite)
            }
        }))
    }

    /// The frame being received lost or garbled a byte: drop it at its delimiter.
    pub fn line_error(&mut self) {
        self.frames.line_error = true;
    }
}

/// The host's reader of board frames.
#[derive(Clone, Debug)]
pub struct BoardReader {
    frames: FrameReader<{ BOARD_WIRE_MAX - 1 }>,
}

impl Default for BoardReader {
    fn default() -> Self {
        Self::new()
    }
}

impl BoardReader {
    /// An empty reader.
    pub const fn new() -> Self {
        Self {
            frames: FrameReader::new(),
        }
    }

    /// Feeds one byte. `None` until a delimiter ends a non-empty frame, then the
    /// message or why it was dropped.
    pub fn push(&mut self, byte: u8) -> Option<Result<BoardMessage, LinkError>> {
        let mut decoded = [0u8; BOARD_WIRE_MAX - 1];
        let result = self.frames.push(byte, &mut decoded)?;
        Some(result.and_then(|n| decode_body(decoded.get(..n).ok_or(LinkError::Cobs)?)))
    }
}
