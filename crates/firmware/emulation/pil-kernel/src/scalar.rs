//! The number types of the laws under test, with their 32-bit wire form.

use crate::header::ScalarKind;
#[cfg(feature = "fixed-point")]
use ndo_smc::I16F16;
use ndo_smc::Scalar;

/// A scalar with a 32-bit wire form, bit-exact both ways.
pub trait WireScalar: Scalar {
    /// Which [`ScalarKind`] this is.
    const KIND: ScalarKind;
    /// The value's 32 bits (`f32` IEEE bits; Q16.16 raw two's complement).
    fn to_word(self) -> u32;
    /// The value from its 32 bits.
    fn from_word(word: u32) -> Self;
}

impl WireScalar for f32 {
    const KIND: ScalarKind = ScalarKind::F32;
    fn to_word(self) -> u32 {
        self.to_bits()
    }
    fn from_word(word: u32) -> Self {
        f32::from_bits(word)
    }
}

#[cfg(feature = "fixed-point")]
impl WireScalar for I16F16 {
    const KIND: ScalarKind = ScalarKind::I16F16;
    fn to_word(self) -> u32 {
        self.to_bits().cast_unsigned()
    }
    fn from_word(word: u32) -> Self {
        I16F16::from_bits(word.cast_signed())
    }
}
