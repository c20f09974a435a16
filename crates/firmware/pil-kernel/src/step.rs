//! The step under test.
//!
//! PLACEHOLDER: `placeholder_step` stands in for the two-wheel `ndo-smc` step until
//! the core's API lands; it only exercises the same kinds of arithmetic (products,
//! sums, a clamp, `libm` transcendentals in software) so that the replay plumbing
//! is tested for bit-exactness end to end. Replace it, keeping the same contract:
//! a pure function of its input, no panics, no std float methods, no `mul_add`.

use crate::record::{Input, Output};

/// PLACEHOLDER for the `ndo-smc` control step (see the module docs).
///
/// `y0 = clamp(a·b + c, −3, 3)` and `y1 = sin(d)·exp(−|a|)`, all dimensionless.
/// A NaN in `a·b + c` passes the clamp unchanged (`f32::clamp` semantics).
pub fn placeholder_step(x: Input) -> Output {
    let [a, b, c, d] = x.0;
    // Two roundings (product, then sum), never fused: the target has no fused
    // multiply-add in this code path either.
    let y0 = (a * b + c).clamp(-3.0, 3.0);
    let y1 = libm::sinf(d) * libm::expf(-libm::fabsf(a));
    Output([y0, y1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed_values() {
        // 2·3 + 1 = 7 → clamped to 3; sin(0)·e^0 = 0.
        assert_eq!(placeholder_step(Input([2.0, 3.0, 1.0, 0.0])).0, [3.0, 0.0]);
        // 0.5·(−2) + 0.25 = −0.75 exactly; sin(π/2)·e^−0.5 ≈ 0.60653066.
        let y = placeholder_step(Input([0.5, -2.0, 0.25, core::f32::consts::FRAC_PI_2])).0;
        assert_eq!(y[0], -0.75);
        assert!((y[1] - 0.606_530_66).abs() < 1e-6, "{}", y[1]);
    }

    #[test]
    fn product_and_sum_round_separately() {
        // (1 + 2^-12)^2 = 1 + 2^-11 + 2^-24. The 2^-24 term is exactly half an ulp of
        // [1, 2) (ulp 2^-23): a tie, rounded to even, i.e. to 1 + 2^-11. So the unfused
        // a·b − 1 is exactly 2^-11; a fused one would give 2^-11 + 2^-24.
        let a = 1.0f32 + libm::ldexpf(1.0, -12);
        let y = placeholder_step(Input([a, a, -1.0, 0.0])).0;
        assert_eq!(y[0], libm::ldexpf(1.0, -11));
    }
}
