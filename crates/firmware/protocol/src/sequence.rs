//! Drops duplicated and out-of-order messages by their sequence number.

/// Accepts a sequence number only if it is newer than the last accepted one, in
/// serial-number arithmetic (RFC 1982): `seq − last` (wrapping) in `1 ..= 2³¹ − 1`.
/// The first number after construction or [`reset`](Self::reset) is always accepted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct SequenceFilter {
    last: Option<u32>,
}

/// Largest forward step that still counts as newer (half the number space).
const WINDOW: u32 = i32::MAX as u32;

impl SequenceFilter {
    /// A filter that has accepted nothing yet.
    pub const fn new() -> Self {
        Self { last: None }
    }

    /// Accepts `seq` (and remembers it) if it is newer than the last accepted number;
    /// otherwise returns that last number and remembers nothing.
    pub fn accept(&mut self, seq: u32) -> Result<(), u32> {
        match self.last {
            Some(last) if !(1..=WINDOW).contains(&seq.wrapping_sub(last)) => Err(last),
            _ => {
                self.last = Some(seq);
                Ok(())
            }
        }
    }

    /// The last accepted sequence number.
    pub fn last(&self) -> Option<u32> {
        self.last
    }

    /// Forgets the last number: the next one is accepted whatever it is.
    pub fn reset(&mut self) {
        self.last = None;
    }
}
