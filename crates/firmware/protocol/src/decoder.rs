//! The receiving side: bytes in, messages (or the reason for a drop) out.

use crate::{FrameError, LinkStats, MAX_ENCODED, Message, SequenceFilter, frame};

/// Reassembles frames from a byte stream, checks them and counts every outcome.
///
/// Holds at most [`MAX_ENCODED`] bytes (no allocation); safe to call from an
/// interrupt handler, one byte at a time.
#[derive(Clone, Debug, Default)]
pub struct Decoder {
    buf: heapless::Vec<u8, MAX_ENCODED>,
    overflowed: bool,
    line_error: bool,
    sequence: SequenceFilter,
    stats: LinkStats,
}

impl Decoder {
    /// An empty decoder that accepts any first sequence number.
    pub const fn new() -> Self {
        Self {
            buf: heapless::Vec::new(),
            overflowed: false,
            line_error: false,
            sequence: SequenceFilter::new(),
            stats: LinkStats {
                accepted: 0,
                oversize: 0,
                line: 0,
                cobs: 0,
                truncated: 0,
                checksum: 0,
                payload: 0,
                non_finite: 0,
                replayed: 0,
            },
        }
    }

    /// Feeds one received byte. Returns `None` until a delimiter (`0x00`) ends a
    /// non-empty frame, then the message or why the frame was dropped (already
    /// counted in [`stats`](Self::stats)). Empty frames (repeated delimiters, which a
    /// sender may use to resynchronise the line) return `None` and count nothing.
    pub fn push(&mut self, byte: u8) -> Option<Result<Message, FrameError>> {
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
            Err(FrameError::Oversize)
        } else if self.line_error {
            Err(FrameError::Line)
        } else {
            frame::decode(&self.buf).and_then(|message| {
                self.sequence
                    .accept(message.seq)
                    .map(|()| message)
                    .map_err(|last| FrameError::Replayed {
                        seq: message.seq,
                        last,
                    })
            })
        };
        self.buf.clear();
        self.overflowed = false;
        self.line_error = false;
        match result {
            Ok(_) => self.stats.accepted = self.stats.accepted.saturating_add(1),
            Err(e) => self.stats.count(e),
        }
        Some(result)
    }

    /// Marks the frame being received as broken because the receiver lost or garbled
    /// a byte (UART overrun, framing, noise or parity error). The frame is dropped, as
    /// [`FrameError::Line`], at its delimiter, however valid its remaining bytes look.
    pub fn line_error(&mut self) {
        self.line_error = true;
    }

    /// What has been accepted and dropped so far.
    pub fn stats(&self) -> LinkStats {
        self.stats
    }

    /// The last accepted sequence number.
    pub fn last_seq(&self) -> Option<u32> {
        self.sequence.last()
    }
}
