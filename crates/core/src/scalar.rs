//! The number type the control laws are written over.
//!
//! Every law is implemented once, generic over [`Scalar`]; `f32` and (with the
//! `fixed-point` feature) [`I16F16`](crate::I16F16) implement it.
//!
//! # Overflow policy
//!
//! | operation | `f32` | `I16F16` |
//! |---|---|---|
//! | [`add`](Scalar::add), [`sub`](Scalar::sub) | IEEE, round to nearest | exact, saturates at `MIN`/`MAX` |
//! | [`mul`](Scalar::mul) | IEEE, round to nearest | 64-bit product rounded toward −∞, saturates |
//! | [`neg`](Scalar::neg) | exact | exact, `−MIN` saturates to `MAX` |
//! | [`clamp_to`](Scalar::clamp_to) | never fails; `lo ≤ hi` assumed | same |
//! | [`sign`](Scalar::sign) | −1, 0, +1 (0 for ±0) | same |
//! | [`within`](Scalar::within) | \|x\| ≤ limit; `false` for NaN | −limit ≤ x ≤ limit |
//! | [`sanitize`](Scalar::sanitize) | NaN → 0, then clamp to ±[`SIGNAL_MAX`](Scalar::SIGNAL_MAX) | identity (every value is in range) |
//! | [`from_f32`](Scalar::from_f32), [`from_f64`](Scalar::from_f64) | round to nearest | round to nearest (ties even), saturates (±∞ → `MAX`/`MIN`), NaN → `MIN` |
//! | [`to_f32`](Scalar::to_f32) | exact | round to nearest (32 significant bits into 24) |
//! | [`to_f64`](Scalar::to_f64) | exact | exact |
//!
//! With `f32`, the steps run their law only on inputs within limits below `SIGNAL_MAX`
//! (others are rejected, see `docs/hardening.md`) and the builders bound every
//! coefficient to the same range, so no intermediate can overflow
//! (10⁶·10⁶·10⁶ ≪ 3.4·10³⁸): the outputs are finite for any input.
//!
//! Fixed point has no NaN, so quantising one must give a value the steps reject:
//! NaN becomes `MIN`, whose magnitude is above every limit a builder accepts (limits
//! must lie strictly below `MAX`), as are the saturated images of ±∞ and of anything
//! beyond the range. A step therefore flags the same inputs in `f32` and in `I16F16`.

#[cfg(feature = "fixed-point")]
mod fixed_point;

use crate::{ConfigError, Field, Unrepresentable};

/// A real-number type for the control laws: plain `f32` or saturating fixed point.
pub trait Scalar: Copy + PartialOrd + PartialEq + Default + core::fmt::Debug {
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// Largest value a signal, state or coefficient may take (see the module's overflow policy).
    const SIGNAL_MAX: Self;
    /// Smallest value a signal, state or coefficient may take.
    const SIGNAL_MIN: Self;
    /// The spacing of representable values near zero (f32: the smallest subnormal,
    /// I16F16: 2⁻¹⁶): a non-zero value below half of it quantises to zero.
    const RESOLUTION: f64;

    /// Quantises an `f32`: round to nearest; fixed point saturates (±∞ → `MAX`/`MIN`)
    /// and maps NaN to `MIN`, which every step's range check rejects.
    fn from_f32(x: f32) -> Self;
    /// Quantises an `f64` (what the builders use): as [`from_f32`](Self::from_f32).
    fn from_f64(x: f64) -> Self;
    /// An integer count (an encoder's count change), rounded to nearest in `f32`
    /// (exact below 2²⁴), saturating in fixed point.
    fn from_count(x: i32) -> Self;
    /// The value as `f32`.
    fn to_f32(self) -> f32;
    /// The value as `f64` (exact for both implementations).
    fn to_f64(self) -> f64;

    /// `self + rhs` (saturating for fixed point).
    fn add(self, rhs: Self) -> Self;
    /// `self − rhs` (saturating for fixed point).
    fn sub(self, rhs: Self) -> Self;
    /// `self · rhs` (saturating for fixed point).
    fn mul(self, rhs: Self) -> Self;
    /// `−self` (saturating for fixed point).
    fn neg(self) -> Self;
    /// `self · ½`, bit for bit what `mul` by one half gives (exact in `f32` but for
    /// subnormals; the fixed-point product's floor, an arithmetic shift).
    fn half(self) -> Self {
        self.mul(Self::from_f64(0.5))
    }

    /// `self · 2⁻ⁿ` for `n` ≤ 16, bit for bit what `mul` by that power of two gives (an
    /// arithmetic shift in fixed point).
    fn shift_down(self, n: u32) -> Self {
        #[allow(clippy::cast_possible_wrap)] // n ≤ 16
        self.mul(Self::from_f64(libm::ldexp(1.0, (n as i32).wrapping_neg())))
    }

    /// `self` limited to `[lo, hi]`; callers guarantee `lo ≤ hi`.
    fn clamp_to(self, lo: Self, hi: Self) -> Self {
        if self < lo {
            lo
        } else if self > hi {
            hi
        } else {
            self
        }
    }

    /// −1, 0 or +1 by the sign of `self` (sgn, with sgn(0) = 0).
    fn sign(self) -> Self {
        if self > Self::ZERO {
            Self::ONE
        } else if self < Self::ZERO {
            Self::ONE.neg()
        } else {
            Self::ZERO
        }
    }

    /// `−limit ≤ self ≤ limit` (callers guarantee `limit ≥ 0`); `false` for NaN. Evaluated
    /// without short-circuit, so it compiles to compares, not branches.
    fn within(self, limit: Self) -> bool {
        (self >= limit.neg()) & (self <= limit)
    }

    /// Brings a value into the signal range: NaN → 0, then clamps to
    /// [`SIGNAL_MIN`](Self::SIGNAL_MIN), [`SIGNAL_MAX`](Self::SIGNAL_MAX). Used by the
    /// state constructors (warm starts); the steps reject such inputs instead.
    fn sanitize(self) -> Self;
}

impl Scalar for f32 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    /// 10⁶: far beyond any wheel speed, torque or gain, small enough that products of
    /// three such values stay finite.
    const SIGNAL_MAX: Self = 1.0e6;
    const SIGNAL_MIN: Self = -1.0e6;
    const RESOLUTION: f64 = 1.401_298_464_324_817e-45; // 2⁻¹⁴⁹

    fn from_f32(x: f32) -> Self {
        x
    }
    #[allow(clippy::cast_possible_truncation)] // round-to-nearest narrowing is the intent
    fn from_f64(x: f64) -> Self {
        x as f32
    }
    #[allow(clippy::cast_precision_loss)] // rounding above 2²⁴ counts is the documented intent
    fn from_count(x: i32) -> Self {
        x as f32
    }
    fn to_f32(self) -> f32 {
        self
    }
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    fn add(self, rhs: Self) -> Self {
        self + rhs
    }
    fn sub(self, rhs: Self) -> Self {
        self - rhs
    }
    fn mul(self, rhs: Self) -> Self {
        self * rhs
    }
    fn neg(self) -> Self {
        -self
    }
    fn within(self, limit: Self) -> bool {
        // One compare instead of two; NaN compares false.
        libm::fabsf(self) <= limit
    }
    fn sanitize(self) -> Self {
        if self.is_nan() {
            0.0
        } else {
            self.clamp_to(Self::SIGNAL_MIN, Self::SIGNAL_MAX)
        }
    }
}

/// Quantises a builder-computed coefficient, rejecting what `S` cannot hold: non-finite
/// values, values outside the signal range, and non-zero values that round to zero.
pub(crate) fn quantise<S: Scalar>(x: f64, field: Field) -> Result<S, ConfigError> {
    if !x.is_finite() {
        return Err(ConfigError::NonFinite(field));
    }
    if x > S::SIGNAL_MAX.to_f64() || x < S::SIGNAL_MIN.to_f64() {
        return Err(unrepresentable::<S>(x, field));
    }
    let q = S::from_f64(x);
    if x != 0.0 && q == S::ZERO {
        return Err(unrepresentable::<S>(x, field));
    }
    Ok(q)
}

/// The error for a value `x` of `field` that `S` cannot hold.
pub(crate) fn unrepresentable<S: Scalar>(x: f64, field: Field) -> ConfigError {
    ConfigError::Unrepresentable(Unrepresentable {
        field,
        value: x,
        min: S::SIGNAL_MIN.to_f64(),
        max: S::SIGNAL_MAX.to_f64(),
        resolution: S::RESOLUTION,
    })
}

/// An entry at most this many f32 epsilons of its matrix's largest entry is zero within
/// the precision of the f32 parameters it was computed from. M_n's off-diagonal
/// m·r²/4 − I·r²/b² is such a difference: each term carries up to 1.5 (resp. 2.5) ε_f32
/// of relative rounding from the f32 inputs, so a robot with m·b² = 4·I exactly on paper
/// gives a residue of up to 4 ε_f32 of the terms, and the diagonal is at least as large.
/// M_n⁻¹ keeps the ratio of off-diagonal to diagonal, so the same bound holds there.
pub(crate) const MATRIX_ZERO_EPSILONS: f64 = 4.0;

/// [`quantise`] for a row-major 2×2 matrix, after setting to an exact zero every entry
/// that is zero up to the rounding of the parameters ([`MATRIX_ZERO_EPSILONS`]): such a
/// residue must not be refused as "below the resolution" by fixed point, and f32 holds
/// the same zero so that both scalar types describe the same model.
pub(crate) fn quantise_matrix<S: Scalar>(
    m: [[f64; 2]; 2],
    field: Field,
) -> Result<[[S; 2]; 2], ConfigError> {
    let scale = m
        .iter()
        .flatten()
        .fold(0.0f64, |acc, x| acc.max(libm::fabs(*x)));
    let tolerance = MATRIX_ZERO_EPSILONS * f64::from(f32::EPSILON) * scale;
    let entry = |x: f64| -> Result<S, ConfigError> {
        // A NaN entry fails the comparison and is refused by `quantise`.
        let x = if libm::fabs(x) <= tolerance { 0.0 } else { x };
        quantise(x, field)
    };
    let [[a, b], [c, d]] = m;
    Ok([[entry(a)?, entry(b)?], [entry(c)?, entry(d)?]])
}
