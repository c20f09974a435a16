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
    const RESOLUTION: f64 = 1.0 / 65_536.0;

    fn from_f32(x: f32) -> Self {
        quantise(I16F16::checked_from_num(x), x > 0.0)
    }
    fn from_f64(x: f64) -> Self {
        quantise(I16F16::checked_from_num(x), x > 0.0)
    }
    fn from_count(x: i32) -> Self {
        // Within the 16 integer bits a count is its bits shifted up (what `checked_from_num`
        // gives, without its leading-zero count, a library call on the M0); beyond them it
        // saturates.
        match i16::try_from(x) {
            Ok(n) => I16F16::from_bits(i32::from(n).wrapping_shl(16)),
            Err(_) => quantise(None, x > 0),
        }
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
        #[cfg(ndo_smc_no_long_multiply)]
        let product = split_mul(self, rhs);
        #[cfg(not(ndo_smc_no_long_multiply))]
        let product = self.saturating_mul(rhs);
        product
    }
    fn half(self) -> Self {
        // x · 0x8000 / 2¹⁶ rounded toward −∞ is x >> 1; it cannot saturate.
        I16F16::from_bits(self.to_bits().wrapping_shr(1))
    }
    fn shift_down(self, n: u32) -> Self {
        // x · 2¹⁶⁻ⁿ / 2¹⁶ rounded toward −∞ is x >> n; it cannot saturate.
        I16F16::from_bits(self.to_bits().wrapping_shr(n))
    }
    fn neg(self) -> Self {
        self.saturating_neg()
    }
    fn sanitize(self) -> Self {
        self
    }
}

/// `a.saturating_mul(b)`, bit for bit, from four 16 × 16-bit multiplies and 32-bit
/// adds.
///
/// For cores without a 32 × 32 → 64-bit multiply (Cortex-M0/M0+, see `build.rs`), where
/// the 64-bit product `fixed` forms is a software `__aeabi_lmul` call that dominated
/// the fixed-point step. With `a = aₕ·2¹⁶ + aₗ` (aₕ signed, aₗ ∈ [0, 2¹⁶)) and `b` alike,
///
/// `⌊a·b / 2¹⁶⌋ = aₕbₕ·2¹⁶ + aₕbₗ + aₗbₕ + ⌊aₗbₗ / 2¹⁶⌋`
///
/// exactly (the other terms are whole multiples of 2¹⁶): `fixed`'s floor rounding.
/// Splitting the two cross products the same way gathers everything into
/// `top·2¹⁶ + bottom` with `bottom ∈ [0, 2¹⁶)`, and the result fits `i32` exactly when
/// `top` fits 16 signed bits; otherwise the sign of `top` says which rail.
#[cfg(any(test, ndo_smc_no_long_multiply))]
pub(super) fn split_mul(a: I16F16, b: I16F16) -> I16F16 {
    let (a, b) = (a.to_bits(), b.to_bits());
    let (a_hi, a_lo) = (a >> 16, a & 0xFFFF);
    let (b_hi, b_lo) = (b >> 16, b & 0xFFFF);
    // A factor in [0, 1) (most gains and coefficients: aₕ or bₕ = 0) leaves two partial
    // products and no saturation: |a·b| < |the other factor|, and
    // |bₕ·aₗ| + ⌊aₗbₗ / 2¹⁶⌋ < 2¹⁵·2¹⁶ fits `i32`.
    if a_hi == 0 {
        return I16F16::from_bits(fraction_mul(a_lo, b_hi, b_lo));
    }
    if b_hi == 0 {
        return I16F16::from_bits(fraction_mul(b_lo, a_hi, a_lo));
    }
    // No `wrapping_` operation below wraps: |aₕbₕ| ≤ 2³⁰, |aₕbₗ|, |aₗbₕ| < 2³¹,
    // aₗbₗ < 2³² (unsigned; both low halves are ≥ 0, so `unsigned_abs` only changes the
    // type), `low` < 3·2¹⁶ and |top| < 2³⁰ + 2¹⁷.
    let hi_hi = a_hi.wrapping_mul(b_hi);
    let hi_lo = a_hi.wrapping_mul(b_lo);
    let lo_hi = a_lo.wrapping_mul(b_hi);
    let lo_lo = a_lo.unsigned_abs().wrapping_mul(b_lo.unsigned_abs()) >> 16;
    let low = (hi_lo & 0xFFFF)
        .wrapping_add(lo_hi & 0xFFFF)
        .wrapping_add(lo_lo.cast_signed());
    let top = hi_hi
        .wrapping_add(hi_lo >> 16)
        .wrapping_add(lo_hi >> 16)
        .wrapping_add(low >> 16);
    if top > i32::from(i16::MAX) {
        I16F16::MAX
    } else if top < i32::from(i16::MIN) {
        I16F16::MIN
    } else {
        I16F16::from_bits(top.wrapping_shl(16) | (low & 0xFFFF))
    }
}

/// ⌊f·x / 2¹⁶⌋ for a fraction f = `f_lo`·2⁻¹⁶ ∈ [0, 1) and x = `x_hi`·2¹⁶ + `x_lo`
/// (bits): `x_hi`·f_lo + ⌊x_lo·f_lo / 2¹⁶⌋, exact (the first term is whole), and within
/// `i32` (|x_hi·f_lo| ≤ 2¹⁵·(2¹⁶ − 1), the second below 2¹⁶).
#[cfg(any(test, ndo_smc_no_long_multiply))]
fn fraction_mul(f_lo: i32, x_hi: i32, x_lo: i32) -> i32 {
    let whole = x_hi.wrapping_mul(f_lo);
    let part = (x_lo.unsigned_abs().wrapping_mul(f_lo.unsigned_abs()) >> 16).cast_signed();
    whole.wrapping_add(part)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The bit patterns where the split's parts change behaviour: 0, ±1 ulp, the
    /// 16-bit boundaries of both halves, and the ends of the range.
    const EDGES: [i32; 16] = [
        0,
        1,
        -1,
        0xFFFF,
        0x1_0000,
        -0x1_0000,
        0x1_0001,
        -0xFFFF,
        0x7FFF_FFFF,
        -0x8000_0000,
        0x7FFF_0000,
        -0x7FFF_0000,
        0x8000,
        -0x8000,
        0x0000_B505, // ≈ 0.707, whose square straddles a floor boundary
        0x00B5_04F3, // ≈ √2¹⁵ ≈ 181.02: its square is at the saturation boundary
    ];

    #[test]
    fn split_product_equals_fixed_on_every_edge_pair() {
        for a in EDGES {
            for b in EDGES {
                let (x, y) = (I16F16::from_bits(a), I16F16::from_bits(b));
                assert_eq!(split_mul(x, y), x.saturating_mul(y), "{a:#x} · {b:#x}");
            }
        }
    }

    #[test]
    fn half_is_the_product_by_one_half_on_every_edge() {
        let one_half = I16F16::from_bits(0x8000);
        for a in EDGES {
            let x = I16F16::from_bits(a);
            assert_eq!(Scalar::half(x), x.saturating_mul(one_half), "{a:#x}");
            assert_eq!(Scalar::half(x), split_mul(x, one_half), "{a:#x}");
        }
    }

    /// The library's saturating conversion, which `from_count` must equal.
    fn library_count(x: i32) -> I16F16 {
        quantise(I16F16::checked_from_num(x), x > 0)
    }

    #[test]
    fn a_count_converts_as_the_library_does_at_every_boundary() {
        for x in [
            0,
            1,
            -1,
            i32::from(i16::MAX),
            i32::from(i16::MAX) + 1,
            i32::from(i16::MIN),
            i32::from(i16::MIN) - 1,
            i32::MAX,
            i32::MIN,
        ] {
            assert_eq!(<I16F16 as Scalar>::from_count(x), library_count(x), "{x}");
        }
        for x in -70_000..=70_000 {
            assert_eq!(<I16F16 as Scalar>::from_count(x), library_count(x), "{x}");
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]
        #[test]
        fn a_count_converts_as_the_library_does(x in any::<i32>()) {
            prop_assert_eq!(<I16F16 as Scalar>::from_count(x), library_count(x));
        }

        #[test]
        fn half_is_the_product_by_one_half(a in any::<i32>()) {
            let x = I16F16::from_bits(a);
            prop_assert_eq!(Scalar::half(x), x.saturating_mul(I16F16::from_bits(0x8000)));
        }

        #[test]
        fn shift_down_is_the_product_by_its_power_of_two(a in any::<i32>(), n in 1u32..=16) {
            let x = I16F16::from_bits(a);
            prop_assert_eq!(Scalar::shift_down(x, n), x.saturating_mul(I16F16::from_bits(1 << (16 - n))));
        }

        #[test]
        fn split_product_equals_fixed(a in any::<i32>(), b in any::<i32>()) {
            let (x, y) = (I16F16::from_bits(a), I16F16::from_bits(b));
            prop_assert_eq!(split_mul(x, y), x.saturating_mul(y));
        }

        /// A fraction in [0, 1) on either side: the two-product path.
        #[test]
        fn split_product_equals_fixed_with_a_fraction(f in 0i32..0x1_0000, x in any::<i32>(), swap: bool) {
            let (x, f) = (I16F16::from_bits(x), I16F16::from_bits(f));
            let (a, b) = if swap { (x, f) } else { (f, x) };
            prop_assert_eq!(split_mul(a, b), a.saturating_mul(b));
        }

        /// Products near the ±2¹⁵ rails, where saturation decides the result.
        #[test]
        fn split_product_equals_fixed_near_the_rails(a in 0x00B0_0000i32..0x00BA_0000, b in 0x00B0_0000i32..0x00BA_0000, sa: bool, sb: bool) {
            let a = if sa { -a } else { a };
            let b = if sb { -b } else { b };
            let (x, y) = (I16F16::from_bits(a), I16F16::from_bits(b));
            prop_assert_eq!(split_mul(x, y), x.saturating_mul(y));
        }
    }
}
