//! sin and cos for the outer loop ([`crate::OuterLoop`]) in plain f32: +, −, × only, in a fixed order, so the
//! host and the target agree bit for bit (no `mul_add`, no std math), and cheap on an
//! FPU with single precision only (libm's `sinf` works in f64, software on the M4F).
//!
//! Method: k = round(x·2/π); r = x − k·π/2 by Cody–Waite with π/2 split into four 8-bit
//! parts and a 24-bit tail, so k times an 8-bit part is exact for |k| < 2¹⁶ and, with
//! Sterbenz's lemma, the first two subtractions are exact and the rounding errors of the
//! later ones are carried as a low part (two-sum) into the polynomials; then the Cephes
//! polynomials for sin and cos on [−π/4, π/4] and the quadrant k mod 4 selects and
//! signs them. Beyond that range (|x| > [`REDUCED_MAX`], NaN, ±∞) the parts' products
//! would round, so those inputs take libm's `sincosf` (f64 Payne–Hanek, exact but slow;
//! the outer loop's inputs never get there with the default heading limit of 10⁵ rad).
//!
//! Accuracy against sin/cos of the f32 input evaluated in f64 (`trig/tests.rs`, dense over
//! [−π, π], the neighbours of every multiple of π/2 up to 8π, strided up to
//! [`REDUCED_MAX`] and random bit patterns over the whole f32 range; every f32 of [−π, π]
//! in an ignored test): below 1 ulp of the exact result everywhere (worst measured
//! 0.85 ulp, cos near π/4; libm's `sincosf` beyond [`REDUCED_MAX`]). Against libm's f32
//! `sinf`/`cosf` it differs by at most 5.96·10⁻⁸.

/// Largest |x| \[rad\] the f32 reduction handles exactly: 2¹⁶·π/2 rounded down, so
/// |k| ≤ 2¹⁶ − 1 for every x within it.
pub const REDUCED_MAX: f32 = 102_900.0;

/// The bound the tests assert: the error is below one ulp of the exact result (the ulp
/// of a subnormal is the smallest subnormal), so the result is one of the two f32s
/// either side of it. Measured worst: 0.85 ulp (every f32 of [−π, π], cos at 0.7856).
#[cfg(test)]
pub(crate) const MAX_ULP: f64 = 1.0;

/// π/2 = PIO2_A + PIO2_B + PIO2_C + PIO2_D + PIO2_E + δ: π/2 truncated to 8 significant
/// bits, the rest truncated to 8 bits, twice more, and the rest rounded to 24 bits
/// (|δ| ≈ 8·10⁻²⁰).
const PIO2_A: f32 = f32::from_bits(0x3FC9_0000); // 1.570 312 5
const PIO2_B: f32 = f32::from_bits(0x39FD_0000); // 4.825 592·10⁻⁴
const PIO2_C: f32 = f32::from_bits(0x35AA_0000); // 1.266 599·10⁻⁶
const PIO2_D: f32 = f32::from_bits(0x3088_0000); // 9.895 302·10⁻¹⁰
const PIO2_E: f32 = f32::from_bits(0x2C34_611A); // 2.563 344·10⁻¹²

/// 1.5·2²³: adding and subtracting it rounds an f32 below 2²² in magnitude to the
/// nearest integer (ties to even).
const ROUND: f32 = 12_582_912.0;

/// Cephes `sinf` on [−π/4, π/4]: sin r ≈ r + r·z·(S3 + z·(S5 + z·S7)), z = r².
const S3: f32 = -1.666_665_5e-1;
const S5: f32 = 8.332_161e-3;
const S7: f32 = -1.951_529_6e-4;
/// Cephes `cosf` on [−π/4, π/4]: cos r ≈ 1 − z/2 + z²·(C4 + z·(C6 + z·C8)).
const C4: f32 = 4.166_664_6e-2;
const C6: f32 = -1.388_731_6e-3;
const C8: f32 = 2.443_315_7e-5;

/// (sin x, cos x) for x \[rad\]: below 1 ulp of the exact values (see the module doc), NaN
/// for NaN and ±∞; never panics.
pub fn sin_cos(x: f32) -> (f32, f32) {
    // NaN fails the comparison and takes the libm path too.
    if libm::fabsf(x) <= REDUCED_MAX {
        reduced(x)
    } else {
        libm::sincosf(x)
    }
}

/// [`sin_cos`] for |x| ≤ [`REDUCED_MAX`].
fn reduced(x: f32) -> (f32, f32) {
    let k = (x * core::f32::consts::FRAC_2_PI + ROUND) - ROUND;
    // x − k·(A + B) is exact: both products have at most 8 + 16 bits, the first
    // difference is exact by Sterbenz's lemma and the second is a multiple of 2⁻²⁴
    // below 1. The three later differences may round; their errors are kept in `lo`.
    let t2 = (x - k * PIO2_A) - k * PIO2_B;
    let (t3, e3) = two_sum(t2, -(k * PIO2_C));
    let (t4, e4) = two_sum(t3, -(k * PIO2_D));
    let (r, e5) = two_sum(t4, -(k * PIO2_E));
    // x − k·π/2 = r + lo up to k·PIO2_E's rounding (≤ 2¹⁶·2.6·10⁻¹²·2⁻²⁴ ≈ 10⁻¹⁴) and δ.
    let lo = (e3 + e4) + e5;
    let z = r * r;
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    // sin(r + lo) ≈ sin r + lo·(1 − r²/2), cos(r + lo) ≈ cos r − lo·r; the polynomial
    // tails and `lo` are summed before the leading term, which rounds once.
    let sin_r = r + (r * z * (S3 + z * (S5 + z * S7)) + lo * w);
    // (1 − w) − hz is the exact rounding error of w (FreeBSD's `k_cosf`).
    let cos_r = w + (((1.0 - w) - hz) + (z * z * (C4 + z * (C6 + z * C8)) - lo * r));
    // |k| < 2¹⁶ here, so the conversion is exact; only its two low bits matter.
    #[allow(clippy::cast_possible_truncation)]
    let quadrant = (k as i32) & 3;
    match quadrant {
        0 => (sin_r, cos_r),
        1 => (cos_r, -sin_r),
        2 => (-sin_r, -cos_r),
        _ => (-cos_r, sin_r),
    }
}

/// (s, e) with s = fl(a + b) and s + e = a + b exactly (Knuth's two-sum: no condition
/// on the magnitudes, six operations).
fn two_sum(a: f32, b: f32) -> (f32, f32) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

#[cfg(test)]
mod tests;
