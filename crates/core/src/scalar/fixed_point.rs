//! `Scalar` for signed Q16.16 fixed point (`fixed::types::I16F16`).
//!
//! Range [−32768, 32768 − 2⁻¹⁶], resolution 2⁻¹⁶ ≈ 1.5·10⁻⁵. All arithmetic saturates;
//! the product is the exact 64-bit product shifted right by 16 (rounded toward −∞).
//! Quantising NaN gives `MIN` (see the parent module's overflow policy).

use ::fixed::types::I16F16;

use super::Scalar;

/// Saturating quantisation without a panic path: `checked_from_num` is `None` on
/// overflow and on NaN (`saturating_from_num` panics on NaN, and that branch stayed
/// linked even behind an `is_nan` guard). NaN is not `> 0`, so it maps to `MIN`, the
/// one value whose magnitude no limit admits: a NaN must not pass as a plausible 0.
fn quantise(q: Option<I16F16>, positive: bool) -> I16F16 {
    match q {
        Some(q) => q,
        None if positive => I16F16::MAX,
        None => I16F16::MIN,
    }
}

impl Scalar for I16F16 {
    const ZERO: Self = I16F16::ZERO;
    const ONE: Self = I16F16::ONE;
    const SIGNAL_MAX: Self = I16F16::MAX;
    const SIGNAL_MIN: Self = I16F16::MIN;

    fn from_f32(x: f32) -> Self {
        quantise(I16F16::checked_from_num(x), x > 0.0)
    }
    fn from_f64(x: f64) -> Self {
        quantise(I16F16::checked_from_num(x), x > 0.0)
    }
    fn to_f32(self) -> f32 {
        self.to_num::<f32>()
    }
    fn to_f64(self) -> f64 {
        self.to_num::<f64>()
    }
    fn add(self, rhs: Self) -> Self {
        self.saturating_add(rhs)
    }
    fn sub(self, rhs: Self) -> Self {
        self.saturating_sub(rhs)
    }
    fn mul(self, rhs: Self) -> Self {
        self.saturating_mul(rhs)
    }
    fn neg(self) -> Self {
        self.saturating_neg()
    }
    fn sanitize(self) -> Self {
        self
    }
}
