//! I16F16 at its rails: every saturating operation hit on purpose, and the whole SMC-NDO
//! and PI steps checked bit for bit against an independent integer model of saturating
//! Q16.16 (i128 arithmetic, clamped after every operation), over the full input range.
//! A wrap-around anywhere (a `+` instead of a saturating add, an i32 product) would
//! flip a sign and break the bitwise agreement.
#![cfg(feature = "fixed-point")]

mod common;

use common::*;
use ndo_smc::{
    I16F16, InputFault, InputLimits, ObserverGains, PiConfig, PiGains, PiState, Scalar, SmcConfig,
    SmcGains, SmcState, SwitchingLaw, VelocityInput, Wheels,
};
use proptest::prelude::*;

const LSB: I16F16 = I16F16::from_bits(1);

/// Saturating Q16.16 on raw i32 bit patterns, written from the definition.
mod q {
    pub const ONE: i64 = 1 << 16;

    pub fn sat(x: i128) -> i64 {
        x.clamp(i128::from(i32::MIN), i128::from(i32::MAX)) as i64
    }
    pub fn add(a: i64, b: i64) -> i64 {
        sat(i128::from(a) + i128::from(b))
    }
    pub fn sub(a: i64, b: i64) -> i64 {
        sat(i128::from(a) - i128::from(b))
    }
    /// Exact product, shifted right by 16 (an arithmetic shift: rounds toward −∞).
    pub fn mul(a: i64, b: i64) -> i64 {
        sat((i128::from(a) * i128::from(b)) >> 16)
    }
    pub fn neg(a: i64) -> i64 {
        sat(-i128::from(a))
    }
    pub fn clamp(x: i64, lo: i64, hi: i64) -> i64 {
        x.max(lo).min(hi)
    }
    pub fn sign(x: i64) -> i64 {
        ONE * x.signum()
    }
    /// Round to nearest, ties to even, saturating (the builders' quantisation).
    pub fn from_f64(x: f64) -> i64 {
        sat((x * 65536.0).round_ties_even() as i128)
    }
    pub fn within(x: i64, limit: i64) -> bool {
        x >= neg(limit) && x <= limit
    }
}

fn bits(x: I16F16) -> i64 {
    i64::from(x.to_bits())
}

fn pair(w: Wheels<I16F16>) -> [i64; 2] {
    [bits(w.right), bits(w.left)]
}

fn mat_vec(m: [[i64; 2]; 2], v: [i64; 2]) -> [i64; 2] {
    [
        q::add(q::mul(m[0][0], v[0]), q::mul(m[0][1], v[1])),
        q::add(q::mul(m[1][0], v[0]), q::mul(m[1][1], v[1])),
    ]
}

/// The integer model of one SMC(-NDO) configuration, coefficients quantised from the
/// physical values independently of the crate's builder.
struct Model {
    inertia: [[i64; 2]; 2],
    inertia_inv: [[i64; 2]; 2],
    viscous: i64,
    lambda: i64,
    k: i64,
    inv_phi: i64,
    sign_law: bool,
    lo: [i64; 2],
    hi: [i64; 2],
    beta: i64,
    one_minus_beta: i64,
    c: i64,
    limit: i64,
}

impl Model {
    fn new(g: &SmcGains, observer_gain: f32, limit: f32) -> Self {
        let m = model();
        let quant = |a: [[f64; 2]; 2]| a.map(|r| r.map(q::from_f64));
        let beta = q::from_f64((-(f64::from(observer_gain) * f64::from(TS))).exp());
        let one_minus_beta = q::sub(q::ONE, beta);
        Self {
            inertia: quant(m.inertia_f64()),
            inertia_inv: quant(m.inertia_inv_f64()),
            viscous: q::from_f64(f64::from(0.005f32)),
            lambda: q::from_f64(f64::from(g.lambda)),
            k: q::from_f64(f64::from(g.switching_gain)),
            inv_phi: q::from_f64(1.0 / f64::from(g.boundary_layer)),
            sign_law: g.law == SwitchingLaw::Sign,
            lo: [q::from_f64(-3.0); 2],
            hi: [q::from_f64(3.0); 2],
            beta,
            one_minus_beta,
            c: q::from_f64(one_minus_beta as f64 / 65536.0 / f64::from(TS)),
            limit: q::from_f64(f64::from(limit)),
        }
    }
}

/// The model's state: z, the held d̂, the resume flag.
#[derive(Clone, Copy, Debug)]
struct ModelState {
    z: [i64; 2],
    d_hold: [i64; 2],
    resume: bool,
}

/// One SMC-NDO step of the model, in the documented order of operations.
/// Returns (torque, torque_unsat, s, d̂, rejected).
fn model_step(
    m: &Model,
    st: &mut ModelState,
    w: [i64; 2],
    w_ref: [i64; 2],
    w_ref_dot: [i64; 2],
) -> ([i64; 2], [i64; 2], [i64; 2], [i64; 2], bool) {
    let ok = |v: [i64; 2]| q::within(v[0], m.limit) && q::within(v[1], m.limit);
    if !(ok(w) && ok(w_ref) && ok(w_ref_dot)) {
        st.resume = true;
        return ([0; 2], [0; 2], [0; 2], st.d_hold, true);
    }
    let cw = [q::mul(m.c, w[0]), q::mul(m.c, w[1])];
    let (d_hat, z) = if st.resume {
        (
            st.d_hold,
            [q::sub(st.d_hold[0], cw[0]), q::sub(st.d_hold[1], cw[1])],
        )
    } else {
        ([q::add(st.z[0], cw[0]), q::add(st.z[1], cw[1])], st.z)
    };
    let mut s = [0; 2];
    let mut accel = [0; 2];
    for i in 0..2 {
        s[i] = q::sub(w[i], w_ref[i]);
        let sigma = if m.sign_law {
            q::sign(s[i])
        } else {
            q::clamp(q::mul(s[i], m.inv_phi), -q::ONE, q::ONE)
        };
        accel[i] = q::sub(
            q::sub(
                q::sub(w_ref_dot[i], q::mul(m.lambda, s[i])),
                q::mul(m.k, sigma),
            ),
            d_hat[i],
        );
    }
    let ma = mat_vec(m.inertia, accel);
    let unsat = [
        q::add(ma[0], q::mul(m.viscous, w[0])),
        q::add(ma[1], q::mul(m.viscous, w[1])),
    ];
    let tau = [
        q::clamp(unsat[0], m.lo[0], m.hi[0]),
        q::clamp(unsat[1], m.lo[1], m.hi[1]),
    ];
    let bw = [q::mul(m.viscous, w[0]), q::mul(m.viscous, w[1])];
    let f = mat_vec(m.inertia_inv, bw).map(q::neg);
    let g = mat_vec(m.inertia_inv, tau);
    for i in 0..2 {
        let inner = q::add(q::add(cw[i], f[i]), g[i]);
        st.z[i] = q::sub(q::mul(m.beta, z[i]), q::mul(m.one_minus_beta, inner));
    }
    st.d_hold = d_hat;
    st.resume = false;
    (tau, unsat, s, d_hat, false)
}

fn extreme_gains(sign: bool) -> SmcGains {
    SmcGains {
        lambda: 30000.0,
        switching_gain: 30000.0,
        boundary_layer: 1.0e-4,
        law: if sign {
            SwitchingLaw::Sign
        } else {
            SwitchingLaw::BoundaryLayer
        },
    }
}

/// Inputs over the whole range, with the rails and their neighbours over-represented.
fn fx() -> impl Strategy<Value = I16F16> {
    prop_oneof![
        4 => any::<i32>().prop_map(I16F16::from_bits),
        1 => prop_oneof![
            Just(I16F16::MIN),
            Just(I16F16::MAX),
            Just(I16F16::MIN.add(LSB)),
            Just(I16F16::MAX.sub(LSB)),
            Just(I16F16::ZERO),
            Just(LSB),
            Just(LSB.neg()),
        ],
        2 => (-30.0f64..30.0).prop_map(I16F16::from_f64),
    ]
}

fn fx_wheels() -> impl Strategy<Value = Wheels<I16F16>> {
    (fx(), fx()).prop_map(|(r, l)| Wheels::new(r, l))
}

proptest! {
    #[test]
    fn smc_ndo_sequences_match_the_saturating_integer_model(
        steps in proptest::collection::vec((fx_wheels(), fx_wheels(), fx_wheels()), 1..40),
        seed in (fx_wheels(), fx_wheels()),
        which in 0usize..3,
    ) {
        // Limits as wide as a builder accepts, so almost every input runs the law.
        let limit = 32767.0;
        let gains = [SmcGains::paper(), extreme_gains(false), extreme_gains(true)][which];
        let cfg = SmcConfig::<I16F16>::new(&model(), &gains, Some(&ObserverGains::paper()), TS)
            .unwrap()
            .with_input_limits(&InputLimits { wheel_speed: limit, wheel_speed_ref: limit, wheel_accel_ref: limit })
            .unwrap();
        let m = Model::new(&gains, 50.0, limit);
        let o = cfg.observer().unwrap();
        prop_assert_eq!((bits(o.beta()), bits(o.one_minus_beta()), bits(o.c())), (m.beta, m.one_minus_beta, m.c));

        let (w0, d0) = seed;
        let mut st = SmcState::with_estimate(&cfg, w0, d0);
        let (w0, d0) = (pair(w0), pair(d0));
        let mut ms = ModelState {
            z: [q::sub(d0[0], q::mul(m.c, w0[0])), q::sub(d0[1], q::mul(m.c, w0[1]))],
            d_hold: d0,
            resume: false,
        };
        prop_assert_eq!(pair(st.z()), ms.z);
        for (k, (w, w_ref, w_ref_dot)) in steps.into_iter().enumerate() {
            let rec = cfg.step(&mut st, &VelocityInput { w, w_ref, w_ref_dot });
            let (tau, unsat, s, d_hat, rejected) =
                model_step(&m, &mut ms, pair(w), pair(w_ref), pair(w_ref_dot));
            prop_assert_eq!(pair(rec.torque), tau, "τ at step {}", k);
            prop_assert_eq!(pair(rec.torque_unsat), unsat, "τ_unsat at step {}", k);
            prop_assert_eq!(pair(rec.s), s, "s at step {}", k);
            prop_assert_eq!(pair(rec.d_hat), d_hat, "d̂ at step {}", k);
            prop_assert_eq!(pair(st.z()), ms.z, "z at step {}", k);
            prop_assert_eq!(!st.fault().is_empty(), rejected);
        }
    }

    #[test]
    fn pi_sequences_match_the_saturating_integer_model(
        steps in proptest::collection::vec((fx_wheels(), fx_wheels()), 1..40),
        seed in fx_wheels(),
        big in any::<bool>(),
    ) {
        let limit = 32767.0;
        let gains = if big { PiGains { kp: 30000.0, ki: 30000.0 } } else {
            PiGains::tuned_on_mode(&model(), ndo_smc::InertiaMode::Yaw, 25.0)
        };
        let cfg = PiConfig::<I16F16>::new(&model(), &gains, TS)
            .unwrap()
            .with_input_limits(&InputLimits { wheel_speed: limit, wheel_speed_ref: limit, wheel_accel_ref: limit })
            .unwrap();
        let (kp, ki_ts) = (
            q::from_f64(f64::from(gains.kp)),
            q::from_f64(f64::from(gains.ki) * f64::from(TS)),
        );
        let (lo, hi, lim) = (q::from_f64(-3.0), q::from_f64(3.0), q::from_f64(f64::from(limit)));
        let mut st = PiState::with_integral(seed);
        let mut integral = pair(seed);
        for (w, w_ref) in steps {
            let rec = cfg.step(&mut st, &VelocityInput { w, w_ref, w_ref_dot: Wheels::splat(I16F16::ZERO) });
            let (wv, rv) = (pair(w), pair(w_ref));
            let ok = (0..2).all(|i| q::within(wv[i], lim) && q::within(rv[i], lim));
            prop_assert_eq!(st.fault().is_empty(), ok);
            if !ok {
                prop_assert_eq!(pair(rec.torque), [0, 0]);
                prop_assert_eq!(pair(st.integral()), integral);
                continue;
            }
            for i in 0..2 {
                let e = q::sub(rv[i], wv[i]);
                let p = q::mul(kp, e);
                let candidate = q::add(integral[i], q::mul(ki_ts, e));
                let v = q::add(p, candidate);
                if !((v > hi && e > 0) || (v < lo && e < 0)) {
                    integral[i] = candidate;
                }
                let unsat = q::add(p, integral[i]);
                prop_assert_eq!(pair(rec.torque_unsat)[i], unsat);
                prop_assert_eq!(pair(rec.torque)[i], q::clamp(unsat, lo, hi));
            }
            prop_assert_eq!(pair(st.integral()), integral);
        }
    }
}

#[test]
fn products_at_the_rails_saturate_without_wrapping() {
    let (min, max, one) = (I16F16::MIN, I16F16::MAX, I16F16::ONE);
    // i32 products of these bit patterns would wrap; the 64-bit product saturates.
    assert_eq!(max.mul(max), max);
    assert_eq!(min.mul(min), max);
    assert_eq!(min.mul(max), min);
    assert_eq!(max.mul(min), min);
    assert_eq!(min.mul(one.neg()), max);
    assert_eq!(max.mul(one.neg()).to_bits(), -i32::MAX);
    assert_eq!(min.mul(one), min);
    // Just below the rail: 181.0² = 32761 is exact, 181.02² = 32768.2 saturates.
    assert_eq!(
        I16F16::from_num(181).mul(I16F16::from_num(181)),
        I16F16::from_num(32761)
    );
    assert_eq!(I16F16::from_f64(181.02).mul(I16F16::from_f64(181.02)), max);
    // Underflow rounds toward −∞, never wraps to a large value.
    assert_eq!(LSB.mul(LSB), I16F16::ZERO);
    assert_eq!(LSB.neg().mul(LSB), LSB.neg());
    assert_eq!(min.add(min).sub(max), min);
    assert_eq!(max.sub(min), max);
    assert_eq!(min.sub(max), min);
}

#[test]
fn quantising_huge_tiny_and_special_values() {
    let (min, max) = (I16F16::MIN, I16F16::MAX);
    for (x, e) in [
        (1.0e30f32, max),
        (-1.0e30, min),
        (f32::MAX, max),
        (f32::MIN, min),
        (32768.0, max),
        (-32768.0, min),
        (-32769.0, min),
        (f32::from_bits(1), I16F16::ZERO), // smallest subnormal
        (-f32::from_bits(1), I16F16::ZERO),
        (-0.0, I16F16::ZERO),
        (f32::INFINITY, max),
        (f32::NEG_INFINITY, min),
        (f32::NAN, min),
    ] {
        assert_eq!(I16F16::from_f32(x), e, "{x}");
    }
    for (x, e) in [
        (1.0e300f64, max),
        (-1.0e300, min),
        (f64::MAX, max),
        (f64::MIN, min),
        (f64::INFINITY, max),
        (f64::NEG_INFINITY, min),
        (f64::NAN, min),
        (32768.0 - 1.0 / 65536.0, max),  // MAX exactly
        (32768.0 - 0.5 / 65536.0, max),  // half an LSB above MAX: saturates
        (-32768.0 - 0.5 / 65536.0, min), // half an LSB below MIN
    ] {
        assert_eq!(I16F16::from_f64(x), e, "{x}");
    }
}

#[test]
fn clamps_signs_and_range_checks_at_the_rails() {
    let (min, max, one) = (I16F16::MIN, I16F16::MAX, I16F16::ONE);
    assert_eq!(min.clamp_to(one.neg(), one), one.neg());
    assert_eq!(max.clamp_to(one.neg(), one), one);
    assert_eq!(min.clamp_to(min, max), min);
    assert_eq!(max.sign(), one);
    assert_eq!(min.sign(), one.neg());
    // The largest limit a builder accepts still leaves both rails outside.
    let limit = I16F16::from_num(32767);
    assert!(!min.within(limit) && !max.within(limit));
    assert!(limit.within(limit) && limit.neg().within(limit));
    assert!(!limit.add(LSB).within(limit));
    // MIN has no positive counterpart: −MIN saturates to MAX, and within() never negates x.
    assert_eq!(min.neg(), max);
    assert!(!min.within(max));
}

#[test]
fn mat_vec_at_the_rails_in_the_observer_update() {
    // w and τ at the rails drive every product and sum of z' = β z − (1 − β)(c w + f + M⁻¹τ)
    // into saturation; the model says exactly where it lands.
    let cfg = smc_ndo::<I16F16>();
    let o = cfg.observer().unwrap();
    let m = Model::new(&SmcGains::paper(), 50.0, 500.0);
    for (w, tau, z) in [
        (
            [i32::MAX, i32::MAX],
            [i32::MAX, i32::MAX],
            [i32::MAX, i32::MAX],
        ),
        (
            [i32::MIN, i32::MIN],
            [i32::MIN, i32::MIN],
            [i32::MIN, i32::MIN],
        ),
        (
            [i32::MAX, i32::MIN],
            [i32::MIN, i32::MAX],
            [i32::MIN, i32::MAX],
        ),
        ([i32::MIN, 0], [i32::MAX, 1], [0, i32::MIN]),
    ] {
        let fx = |v: [i32; 2]| Wheels::new(I16F16::from_bits(v[0]), I16F16::from_bits(v[1]));
        let w64 = w.map(i64::from);
        let tau64 = tau.map(i64::from);
        let next = o.update(fx(z), fx(w), fx(tau));
        let bw = [q::mul(m.viscous, w64[0]), q::mul(m.viscous, w64[1])];
        let f = mat_vec(m.inertia_inv, bw).map(q::neg);
        let g = mat_vec(m.inertia_inv, tau64);
        let expect: Vec<i64> = (0..2)
            .map(|i| {
                let inner = q::add(q::add(q::mul(m.c, w64[i]), f[i]), g[i]);
                q::sub(
                    q::mul(m.beta, i64::from(z[i])),
                    q::mul(m.one_minus_beta, inner),
                )
            })
            .collect();
        assert_eq!(pair(next).to_vec(), expect, "w {w:?} τ {tau:?} z {z:?}");
        // And the estimate at the rails: z + c·w.
        let est = o.estimate(fx(z), fx(w));
        for i in 0..2 {
            assert_eq!(pair(est)[i], q::add(i64::from(z[i]), q::mul(m.c, w64[i])));
        }
    }
}

#[test]
fn a_rail_input_is_rejected_not_saturated_into_the_law() {
    // With the default limits a measurement at either rail (or a NaN, quantised to MIN)
    // never reaches the arithmetic: safe output, flagged, z untouched.
    let cfg = smc_ndo::<I16F16>();
    let w = Wheels::new(I16F16::from_num(16), I16F16::from_num(15));
    let mut st = SmcState::new(&cfg, w);
    let z = st.z();
    for rail in [I16F16::MIN, I16F16::MAX, I16F16::from_f32(f32::NAN)] {
        let rec = cfg.step(
            &mut st,
            &VelocityInput {
                w: Wheels::new(rail, w.left),
                w_ref: w,
                w_ref_dot: Wheels::splat(I16F16::ZERO),
            },
        );
        assert_eq!(rec.torque, Wheels::splat(I16F16::ZERO));
        assert_eq!(st.fault(), InputFault::MEASURED_SPEED);
        assert_eq!(st.z(), z);
    }
}
