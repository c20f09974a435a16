//! The encoder's hardware counter: a wrapping 16- or 32-bit register.

/// A quadrature counter register as a timer holds it: it wraps at its width, and the
/// movement between two reads is the wrapping difference.
pub trait EncoderCounter: Copy + core::fmt::Debug + PartialEq {
    /// Counts moved from `before` to `self`, exact while the true movement between the
    /// two reads is within half the counter's range (in either direction, across the wrap).
    fn counts_since(self, before: Self) -> i32;
}

impl EncoderCounter for u16 {
    fn counts_since(self, before: Self) -> i32 {
        i32::from(self.wrapping_sub(before).cast_signed())
    }
}

impl EncoderCounter for u32 {
    fn counts_since(self, before: Self) -> i32 {
        self.wrapping_sub(before).cast_signed()
    }
}
