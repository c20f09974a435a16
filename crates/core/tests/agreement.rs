//! f32 and I16F16 run the same generic law; on random inputs they agree within a bound
//! derived from the fixed-point quantisation (u = 2⁻¹⁶) and f32 rounding.
#![cfg(feature = "fixed-point")]
// The two wheels are compared index by index across several parallel arrays.
#![allow(clippy::needless_range_loop)]

mod common;

use common::*;
use ndo_smc::{
    I16F16, InertiaMode, PiConfig, PiGains, PiState, Scalar, SmcState, VelocityInput, Wheels,
};
use proptest::prelude::*;

const U: f64 = 1.0 / 65536.0;

/// Quantises to I16F16; the same value is exact in f32 (|x| < 256: ≤ 24 significant bits).
fn q(x: f64) -> (I16F16, f32) {
    let fx = I16F16::from_f64(x);
    (fx, fx.to_f32())
}

fn pair(a: f64, b: f64) -> (Wheels<I16F16>, Wheels<f32>) {
    let (a, af) = q(a);
    let (b, bf) = q(b);
    (Wheels::new(a, b), Wheels::new(af, bf))
}

proptest! {
    #[test]
    fn smc_ndo_step_agrees(
        w in (-30.0f64..30.0, -30.0f64..30.0),
        w_ref in (-30.0f64..30.0, -30.0f64..30.0),
        w_ref_dot in (-200.0f64..200.0, -200.0f64..200.0),
        d0 in (-60.0f64..60.0, -60.0f64..60.0),
    ) {
        let (wx, wf) = pair(w.0, w.1);
        let (rx, rf) = pair(w_ref.0, w_ref.1);
        let (ax, af) = pair(w_ref_dot.0, w_ref_dot.1);
        let (dx, df) = pair(d0.0, d0.1);
        let (cx, cf) = (smc_ndo::<I16F16>(), smc_ndo::<f32>());
        let mut sx = SmcState::with_estimate(&cx, wx, dx);
        let mut sf = SmcState::with_estimate(&cf, wf, df);
        let fx = cx.step(&mut sx, &VelocityInput { w: wx, w_ref: rx, w_ref_dot: ax });
        let ff = cf.step(&mut sf, &VelocityInput { w: wf, w_ref: rf, w_ref_dot: af });

        // s = w − w_d is exact in both.
        prop_assert_eq!(wheels_f64(fx.s), wheels_f64(ff.s));
        // d̂: the fixed seed/estimate pair cancels exactly; f32 rounds z ≈ −c·w (|z| < 1600,
        // ulp 1.2e-4) once or twice: ≤ 5e-4.
        for (a, b) in wheels_f64(fx.d_hat).into_iter().zip(wheels_f64(ff.d_hat)) {
            prop_assert!((a - b).abs() <= 5e-4, "d̂ {a} vs {b}");
        }
        // τ_unsat = M_n·a + b_w·w with a_j ≤ |ẇ_d| + λ|s| + K + |d̂|: each M_n, b_w entry is
        // quantised to within u/2 → (u/2)(|a_0| + |a_1| + |w_i|); about ten fixed products
        // round by < u each and f32 adds ≈ 0.55·5e-4 through d̂: 1e-3 covers both.
        let s = wheels_f64(ff.s);
        let a: Vec<f64> = (0..2).map(|j| [w_ref_dot.0, w_ref_dot.1][j].abs() + 25.0 * s[j].abs() + 12.0 + [d0.0, d0.1][j].abs()).collect();
        let wv = wheels_f64(wf);
        let tau_bound = |i: usize| U / 2.0 * (a[0] + a[1] + wv[i].abs()) + 1e-3;
        for i in 0..2 {
            let bound = tau_bound(i);
            let (t_x, t_f) = (wheels_f64(fx.torque_unsat)[i], wheels_f64(ff.torque_unsat)[i]);
            prop_assert!((t_x - t_f).abs() <= bound, "τ_unsat[{i}] {t_x} vs {t_f}, bound {bound}");
            // The clamp is 1-Lipschitz and ±3 is exact in both.
            let (c_x, c_f) = (wheels_f64(fx.torque)[i], wheels_f64(ff.torque)[i]);
            prop_assert!((c_x - c_f).abs() <= bound);
        }
        // Next estimate at the same w: d̂' = β d̂ − (1−β)(f + g) in both (the c·w terms cancel
        // algebraically), so β's quantisation (≤ u/2 + 3e-8) costs ≤ 7.7e-6·60 = 4.6e-4, 1 − β's
        // ≤ 7.7e-6·|f + g| ≤ 7.7e-6·120 = 9.2e-4, fixed rounding ≈ 12u = 1.8e-4, f32 rounding on
        // |z| ≈ 1600 ≈ 6·1.1e-4: < 3e-3; plus the applied-torque difference fed through
        // (1 − β)·M⁻¹ (entries ≤ 20, 1 − β ≈ 0.0488).
        let (nx, nf) = (sx.estimate(&cx, wx), sf.estimate(&cf, wf));
        let bound = 3e-3 + 0.0488 * 20.0 * (tau_bound(0) + tau_bound(1));
        for (a, b) in wheels_f64(nx).into_iter().zip(wheels_f64(nf)) {
            prop_assert!((a - b).abs() <= bound, "d̂' {a} vs {b}, bound {bound}");
        }
    }

    #[test]
    fn pi_step_agrees(
        w in (-30.0f64..30.0, -30.0f64..30.0),
        w_ref in (-30.0f64..30.0, -30.0f64..30.0),
        integral in (-3.0f64..3.0, -3.0f64..3.0),
    ) {
        let gains = PiGains::tuned_on_mode(&model(), InertiaMode::Yaw, 25.0);
        let cx = PiConfig::<I16F16>::new(&model(), &gains, TS).unwrap();
        let cf = PiConfig::<f32>::new(&model(), &gains, TS).unwrap();
        let (wx, wf) = pair(w.0, w.1);
        let (rx, rf) = pair(w_ref.0, w_ref.1);
        let (ix, i_f) = pair(integral.0, integral.1);
        let mut sx = PiState::with_integral(ix);
        let mut sf = PiState::with_integral(i_f);
        let zero = Wheels::splat(I16F16::ZERO);
        let fx = cx.step(&mut sx, &VelocityInput { w: wx, w_ref: rx, w_ref_dot: zero });
        let ff = cf.step(&mut sf, &VelocityInput { w: wf, w_ref: rf, w_ref_dot: Wheels::splat(0.0) });
        // τ = k_p e + u_I: k_p quantised to u/2 (× |e| ≤ 60), k_i·T_s to u/2 (× 60), three
        // fixed roundings < u each, f32 negligible: bound u/2·120 + 4u ≈ 1e-3. The
        // anti-windup decision can differ only when v lies within that bound of a limit, so
        // the comparison is made where both took the same decision (almost every case).
        let bound = U / 2.0 * 120.0 + 4.0 * U;
        let start = wheels_f64(i_f);
        for i in 0..2 {
            let (ax, af) = (wheels_f64(sx.integral())[i], wheels_f64(sf.integral())[i]);
            let moved_x = ax != wheels_f64(ix)[i];
            let moved_f = af != start[i];
            if moved_x == moved_f {
                let (t_x, t_f) = (wheels_f64(fx.torque_unsat)[i], wheels_f64(ff.torque_unsat)[i]);
                prop_assert!((t_x - t_f).abs() <= bound, "τ[{i}] {t_x} vs {t_f}");
                prop_assert!((ax - af).abs() <= bound, "u_I[{i}] {ax} vs {af}");
            }
        }
    }
}

#[test]
fn closed_loop_trajectories_agree() {
    // 0.5 s of SMC-NDO against d = (8, 4) rad/s² with a ramping reference. The closed loop
    // contracts errors at rate λ = 25 /s, so per-step torque differences of ~1e-4 N m
    // (≈ 4e-6 rad/s of speed per step through M⁻¹·T_s) settle to ≲ 4e-6/(λ·T_s) ≈ 2e-4 rad/s.
    let (cx, cf) = (smc_ndo::<I16F16>(), smc_ndo::<f32>());
    let d = [8.0, 4.0];
    let (mut wx, mut wf) = ([0.0f64; 2], [0.0f64; 2]);
    let mut sx = SmcState::new(&cx, Wheels::splat(I16F16::ZERO));
    let mut sf = SmcState::new(&cf, Wheels::splat(0.0));
    let mut worst = 0.0f64;
    for k in 0..500 {
        let r = [0.02 * k as f64, 0.01 * k as f64];
        let rd = [20.0, 10.0];
        let rec_x = cx.step(
            &mut sx,
            &VelocityInput {
                w: wheels_from(wx),
                w_ref: wheels_from(r),
                w_ref_dot: wheels_from(rd),
            },
        );
        let rec_f = cf.step(
            &mut sf,
            &VelocityInput {
                w: wheels_from(wf),
                w_ref: wheels_from(r),
                w_ref_dot: wheels_from(rd),
            },
        );
        wx = plant_step(wx, wheels_f64(rec_x.torque), d, f64::from(TS));
        wf = plant_step(wf, wheels_f64(rec_f.torque), d, f64::from(TS));
        worst = worst.max((wx[0] - wf[0]).abs()).max((wx[1] - wf[1]).abs());
    }
    assert!(worst < 1e-3, "max |Δw| = {worst}");
    // Both actually track (a diverged pair could also "agree").
    assert!(
        (wf[0] - 9.98).abs() < 0.05 && (wf[1] - 4.99).abs() < 0.05,
        "{wf:?}"
    );
}
