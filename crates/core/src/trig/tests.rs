//! Accuracy of [`sin_cos`] against sin and cos of the same f32 input in f64 (`libm`), in
//! ulps of the exact result, and its agreement with libm's `sincosf`.

extern crate std;
use std::eprintln;

use super::{MAX_ULP, REDUCED_MAX, sin_cos};
use core::f32::consts::{FRAC_PI_2, PI};
use proptest::prelude::*;

/// The f32 ulp at the magnitude of `exact` (the smallest subnormal below the normal range).
fn ulp_f32(exact: f64) -> f64 {
    let a = exact.abs();
    if a < f64::from(f32::MIN_POSITIVE) {
        return f64::from(f32::from_bits(1));
    }
    let exponent = ((a.to_bits() >> 52) & 0x7FF) as i32 - 1023;
    libm::ldexp(1.0, exponent - 23)
}

/// Errors of sin and cos at `x`, in ulps.
fn errors(x: f32) -> (f64, f64) {
    let (s, c) = sin_cos(x);
    let xd = f64::from(x);
    let (es, ec) = (libm::sin(xd), libm::cos(xd));
    (
        (f64::from(s) - es).abs() / ulp_f32(es),
        (f64::from(c) - ec).abs() / ulp_f32(ec),
    )
}

/// The worst error over `xs`, with the input where it occurs.
#[derive(Debug, Default)]
struct Worst {
    sin: (f64, f32),
    cos: (f64, f32),
    count: u64,
}

impl Worst {
    fn add(&mut self, x: f32) {
        let (s, c) = errors(x);
        if s > self.sin.0 {
            self.sin = (s, x);
        }
        if c > self.cos.0 {
            self.cos = (c, x);
        }
        self.count += 1;
    }

    fn assert_within(&self, bound: f64, what: &str) {
        eprintln!("{what}: {self:?}");
        assert!(
            self.sin.0 <= bound && self.cos.0 <= bound,
            "{what}: worst {self:?} exceeds {bound} ulp"
        );
    }
}

/// Every `stride`-th f32 bit pattern from 0 up to `hi`, both signs, plus the 4 096
/// neighbours on either side of each multiple of π/2 up to `hi` (where sin or cos is
/// near zero and the reduction cancels).
fn sweep(worst: &mut Worst, hi: f32, stride: u32) {
    let top = hi.to_bits();
    let mut bits = 0u32;
    while bits <= top {
        let x = f32::from_bits(bits);
        worst.add(x);
        worst.add(-x);
        bits += stride;
    }
    let mut k = 1.0f64;
    while k * core::f64::consts::FRAC_PI_2 <= f64::from(hi) {
        let centre = (k * core::f64::consts::FRAC_PI_2) as f32;
        let c = centre.to_bits();
        for b in c - 4096..=c + 4096 {
            let x = f32::from_bits(b);
            worst.add(x);
            worst.add(-x);
        }
        k += 1.0;
    }
}

#[test]
fn within_the_bound_densely_on_minus_pi_to_pi() {
    let mut worst = Worst::default();
    // Stride 997 (prime) over the 1.08·10⁹ patterns of [0, π]: every exponent, ~10⁶ points.
    sweep(&mut worst, PI, 997);
    // And a uniform grid in value, which weights the large arguments.
    for i in 0..=200_000 {
        worst.add(-PI + 2.0 * PI * (i as f32 / 200_000.0));
    }
    worst.assert_within(MAX_ULP, "[-pi, pi]");
}

/// Every f32 in [−π, π] (2.2·10⁹ inputs; about two minutes in release):
/// `cargo test -p ndo-smc --release --lib every_f32 -- --ignored --nocapture`.
#[test]
#[ignore = "exhaustive: run in release on demand"]
fn within_the_bound_for_every_f32_in_minus_pi_to_pi() {
    let mut worst = Worst::default();
    for bits in 0..=PI.to_bits() {
        let x = f32::from_bits(bits);
        worst.add(x);
        worst.add(-x);
    }
    worst.assert_within(MAX_ULP, "every f32 in [-pi, pi]");
}

#[test]
fn within_the_bound_over_the_reduced_range() {
    let mut worst = Worst::default();
    // Up to 8π every multiple of π/2 with its neighbours; beyond that a coarser stride.
    sweep(&mut worst, 8.0 * PI, 4099);
    let mut bits = (8.0 * PI).to_bits();
    while bits <= REDUCED_MAX.to_bits() {
        let x = f32::from_bits(bits);
        worst.add(x);
        worst.add(-x);
        bits += 101;
    }
    worst.assert_within(MAX_ULP, "[8 pi, REDUCED_MAX]");
}

#[test]
fn zero_and_signed_zero() {
    assert_eq!(sin_cos(0.0), (0.0, 1.0));
    // The sign of a zero sine is not kept (nothing downstream distinguishes ±0).
    assert_eq!(sin_cos(-0.0), (0.0, 1.0));
}

#[test]
fn at_and_beyond_the_reduction_limit_values_stay_exact() {
    let mut worst = Worst::default();
    let top = REDUCED_MAX.to_bits();
    for b in top - 10_000..top + 10_000 {
        worst.add(f32::from_bits(b));
    }
    for x in [1.0e6f32, 1.0e10, 1.0e20, f32::MAX, -f32::MAX, 4.0e37] {
        worst.add(x);
    }
    worst.assert_within(MAX_ULP, "around REDUCED_MAX and huge");
}

#[test]
fn non_finite_inputs_give_nan_without_panicking() {
    for x in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        let (s, c) = sin_cos(x);
        assert!(s.is_nan() && c.is_nan(), "{x}");
    }
}

#[test]
fn quadrants_give_the_right_signs() {
    // Points well inside each quadrant: the signs a swapped branch would get wrong.
    for (x, s, c) in [
        (0.5f32, 1.0, 1.0),
        (FRAC_PI_2 + 0.5, 1.0, -1.0),
        (PI - 0.5, 1.0, -1.0),
        (PI + 0.5, -1.0, -1.0),
        (-0.5, -1.0, 1.0),
        (-FRAC_PI_2 - 0.5, -1.0, -1.0),
        (2.0 * PI - 0.5, -1.0, 1.0),
    ] {
        let (sx, cx) = sin_cos(x);
        assert_eq!((sx.signum(), cx.signum()), (s, c), "{x}");
    }
}

/// Largest |Δ| against libm's own f32 `sinf`/`cosf` over [−π, π] (what the outer loop's
/// outputs change by), printed for the record and bounded by 2 ulp of 1.
#[test]
fn difference_from_libm_sinf_cosf_on_minus_pi_to_pi() {
    let (mut ds, mut dc) = (0.0f32, 0.0f32);
    let mut bits = 0u32;
    while bits <= PI.to_bits() {
        for x in [f32::from_bits(bits), -f32::from_bits(bits)] {
            let (s, c) = sin_cos(x);
            ds = ds.max((s - libm::sinf(x)).abs());
            dc = dc.max((c - libm::cosf(x)).abs());
        }
        bits += 997;
    }
    eprintln!("max |sin - libm::sinf| = {ds:e}, max |cos - libm::cosf| = {dc:e}");
    assert!(ds <= 2.0 * f32::EPSILON && dc <= 2.0 * f32::EPSILON);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]
    /// Any f32 bit pattern at all: finite inputs within the bound, never a panic.
    #[test]
    fn any_bit_pattern(bits in any::<u32>()) {
        let x = f32::from_bits(bits);
        if x.is_finite() {
            let (s, c) = errors(x);
            prop_assert!(s <= MAX_ULP && c <= MAX_ULP, "{x}: {s} {c} ulp");
        } else {
            let _ = sin_cos(x);
        }
    }
}
