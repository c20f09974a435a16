//! Counters of accepted and dropped frames.

use crate::FrameError;

/// How many frames the decoder accepted and how many it dropped, by cause.
/// Counters saturate at `u32::MAX` instead of wrapping.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct LinkStats {
    /// Frames decoded and passed on.
    pub accepted: u32,
    /// Dropped: longer than [`crate::MAX_ENCODED`].
    pub oversize: u32,
    /// Dropped: the receiver lost or garbled a byte of it.
    pub line: u32,
    /// Dropped: invalid COBS.
    pub cobs: u32,
    /// Dropped: too short.
    pub truncated: u32,
    /// Dropped: CRC mismatch.
    pub checksum: u32,
    /// Dropped: not one postcard message.
    pub payload: u32,
    /// Dropped: NaN or infinite reference.
    pub non_finite: u32,
    /// Dropped: sequence number not newer than the last accepted one.
    pub replayed: u32,
}

impl LinkStats {
    /// All dropped frames, every cause.
    pub fn dropped(&self) -> u32 {
        [
            self.oversize,
            self.line,
            self.cobs,
            self.truncated,
            self.checksum,
            self.payload,
            self.non_finite,
            self.replayed,
        ]
        .iter()
        .fold(0u32, |sum, n| sum.saturating_add(*n))
    }

    /// Counts one dropped frame under its cause.
    pub(crate) fn count(&mut self, error: FrameError) {
        let counter = match error {
            FrameError::Oversize => &mut self.oversize,
            FrameError::Line => &mut self.line,
            FrameError::Cobs => &mut self.cobs,
            FrameError::Truncated => &mut self.truncated,
            FrameError::Checksum => &mut self.checksum,
            FrameError::Payload => &mut self.payload,
            FrameError::NonFinite => &mut self.non_finite,
            FrameError::Replayed { .. } => &mut self.replayed,
        };
        *counter = counter.saturating_add(1);
    }
}
