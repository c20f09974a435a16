//! A wheel blocked for 10 s: the observer and the PI integral stay bounded and settle,
//! and when the wheel frees the torque does not kick.
//!
//! Plant: the test model ẇ = M_n⁻¹(τ − b_w·w) + d while free; while blocked, w_R ≡ 0 and
//! the left wheel follows its own row, M_LL·ẇ_L = τ_L − b_w·w_L + (M_n·d)_L (the wall takes
//! whatever torque the right wheel applies). d = (−15, −10) rad/s², w_d = (10, 10) rad/s.

mod common;

use common::*;
use ndo_smc::{
    InertiaMode, PiConfig, PiGains, PiState, Scalar, SmcState, StepRecord, VelocityController,
    VelocityInput, Wheels,
};

const D: [f64; 2] = [-15.0, -10.0];
const W_REF: [f64; 2] = [10.0, 10.0];
/// Free 1 s, blocked 10 s, free 1.5 s (periods).
const STALL: core::ops::Range<usize> = 1000..11_000;
const END: usize = 12_500;

fn blocked_step(w: [f64; 2], tau: [f64; 2]) -> [f64; 2] {
    // Exact solution of the left row's linear ODE over one period, τ and d held.
    let md_l = M_OFF * D[0] + M_DIAG * D[1];
    let k = B_W / M_DIAG;
    let a = (tau[1] + md_l) / M_DIAG;
    let ts = f64::from(TS);
    [0.0, a / k + (w[1] - a / k) * (-k * ts).exp()]
}

/// One run; `reset_at_release` starts the controller afresh when the wheel frees (the
/// comparison: a stall must leave no trace worse than a reset). Returns every record and
/// the speeds it was computed from.
fn run<S: Scalar, C: VelocityController<S>>(
    c: &C,
    reset_at_release: bool,
    mut inspect: impl FnMut(usize, &C::State),
) -> Vec<(StepRecord<S>, [f64; 2])> {
    let mut w = W_REF;
    let mut st = c.new_state(wheels_from(w));
    let mut out = Vec::with_capacity(END);
    for k in 0..END {
        if k == STALL.end && reset_at_release {
            c.reset_state(&mut st, wheels_from(w));
        }
        let rec = c.step(
            &mut st,
            &VelocityInput {
                w: wheels_from(w),
                w_ref: wheels_from(W_REF),
                w_ref_dot: Wheels::splat(S::ZERO),
            },
        );
        inspect(k, &st);
        out.push((rec, w));
        let tau = wheels_f64(rec.torque);
        w = if STALL.contains(&k) {
            blocked_step(w, tau)
        } else {
            plant_step(w, tau, D, f64::from(TS))
        };
    }
    out
}

/// Largest per-period torque change over `range` [N m], worst wheel.
fn max_torque_step<S: Scalar>(
    run: &[(StepRecord<S>, [f64; 2])],
    range: core::ops::Range<usize>,
) -> f64 {
    range
        .map(|k| {
            let (a, b) = (wheels_f64(run[k - 1].0.torque), wheels_f64(run[k].0.torque));
            (a[0] - b[0]).abs().max((a[1] - b[1]).abs())
        })
        .fold(0.0, f64::max)
}

/// Overshoot of the right wheel above w_d after the release [rad/s], and the first period
/// (relative to the release) from which |w_R − w_d| stays below 0.1 rad/s.
fn release_response<S: Scalar>(run: &[(StepRecord<S>, [f64; 2])]) -> (f64, usize) {
    let after = &run[STALL.end..];
    let over = after
        .iter()
        .map(|(_, w)| w[0] - W_REF[0])
        .fold(0.0, f64::max);
    let settled = after
        .iter()
        .rposition(|(_, w)| (w[0] - W_REF[0]).abs() >= 0.1)
        .map_or(0, |k| k + 1);
    (over, settled)
}

fn observer_stays_bounded_and_the_release_does_not_kick<S: Scalar>(tol: f64) {
    let cfg = smc_ndo::<S>();
    let o = *cfg.observer().unwrap();
    let mut z_max = 0.0f64;
    let warm = run(&cfg, false, |_, st: &SmcState<S>| {
        let z = wheels_f64(st.z());
        z_max = z_max.max(z[0].abs()).max(z[1].abs());
    });
    let cold = run(&cfg, true, |_, _| {});

    // Bound: z' = β z − (1 − β) u with |u_i| ≤ c·W + ‖M⁻¹‖∞(b_w·W + τ_max), W the largest
    // |w| of the run, so |z| ≤ max(|z₀|, U) for ever (β ∈ (0, 1)); d̂ = z + c·w adds c·W.
    let big_w = warm
        .iter()
        .map(|(_, w)| w[0].abs().max(w[1].abs()))
        .fold(0.0, f64::max);
    let c = o.c().to_f64();
    let minv = minv_closed_form();
    let row = minv[0][0].abs() + minv[0][1].abs();
    let u = c * big_w + row * (B_W * big_w + 3.0);
    let z0 = c * W_REF[0];
    assert!(
        z_max <= z0.max(u),
        "|z| {z_max} above the bound {}",
        z0.max(u)
    );
    for (rec, _) in &warm {
        let d = wheels_f64(rec.d_hat);
        assert!(
            d[0].abs().max(d[1].abs()) <= z0.max(u) + c * big_w,
            "{rec:?}"
        );
    }

    // Settled, not drifting: with w and τ constant the estimate's fixed point is
    // d̂* = −(f + M⁻¹τ) = M⁻¹(b_w·w − τ), the torque the wall absorbs, in rad/s².
    let (end_rec, end_w) = warm[STALL.end - 1];
    let tau = wheels_f64(end_rec.torque);
    assert_eq!(tau[0], 3.0, "the blocked wheel saturates: {end_rec:?}");
    let expect = mv(minv, [B_W * end_w[0] - tau[0], B_W * end_w[1] - tau[1]]);
    let d_end = wheels_f64(end_rec.d_hat);
    for i in 0..2 {
        assert!(
            (d_end[i] - expect[i]).abs() < tol,
            "d̂ {d_end:?} vs {expect:?}"
        );
    }
    let d_mid = wheels_f64(warm[STALL.start + 5000].0.d_hat);
    assert!(
        (d_mid[0] - d_end[0]).abs() < tol && (d_mid[1] - d_end[1]).abs() < tol,
        "drift from {d_mid:?} to {d_end:?}"
    );

    // No kick. While the wheel accelerates back (the first 300 ms, 15 observer time
    // constants, still saturated) the torque moves by less than 10⁻³ N m per period; a
    // stale state would show here. The largest step of the whole recovery (≈ 0.5 N m,
    // when w_R enters the boundary layer and the law leaves saturation) is the law's,
    // not the stall's: a freshly reset controller's is at least as large. The response
    // is no worse than the reset one's (overshoot, settling).
    let early = max_torque_step(&warm, STALL.end..STALL.end + 300);
    assert!(early < 1e-3, "{early}");
    let release = STALL.end..STALL.end + 1500;
    let warm_step = max_torque_step(&warm, release.clone());
    let cold_step = max_torque_step(&cold, release);
    assert!(
        warm_step <= cold_step,
        "warm {warm_step} vs reset {cold_step}"
    );
    let (w_over, w_settle) = release_response(&warm);
    let (c_over, c_settle) = release_response(&cold);
    assert!(
        w_over <= c_over + 1e-3 && w_over < 0.01,
        "overshoot {w_over} vs reset {c_over}"
    );
    assert!(
        w_settle <= c_settle + 5,
        "settling {w_settle} vs reset {c_settle} periods"
    );
    assert!(w_settle < 500, "{w_settle}");
    // And the reset itself is what kicks: it drops d̂ and jumps the left torque.
    let jump = max_torque_step(&cold, STALL.end..STALL.end + 1);
    assert!(jump > 0.5, "{jump}");
}

#[test]
fn observer_stays_bounded_and_the_release_does_not_kick_f32() {
    observer_stays_bounded_and_the_release_does_not_kick::<f32>(1e-2);
}

#[cfg(feature = "fixed-point")]
#[test]
fn observer_stays_bounded_and_the_release_does_not_kick_fixed() {
    observer_stays_bounded_and_the_release_does_not_kick::<ndo_smc::I16F16>(2e-2);
}

fn pi_integral_is_frozen_while_saturated<S: Scalar>() {
    let cfg = PiConfig::<S>::new(
        &model(),
        &PiGains::tuned_on_mode(&model(), InertiaMode::Yaw, 25.0),
        TS,
    )
    .unwrap();
    let mut integral = Vec::with_capacity(END);
    let warm = run(&cfg, false, |_, st: &PiState<S>| {
        integral.push(wheels_f64(st.integral()))
    });
    let cold = run(&cfg, true, |_, _| {});
    // Conditional integration: u_I never leaves [min(u_I₀, τ_min), max(u_I₀, τ_max)] = [−3, 3].
    assert!(
        integral
            .iter()
            .all(|u| u[0].abs() <= 3.0 && u[1].abs() <= 3.0)
    );
    // While the blocked wheel pushes into the limit, its integral does not move at all
    // (without anti-windup it would grow by k_i·10 rad/s·10 s ≈ 8 500 N m).
    let frozen = integral[STALL.start + 100][0];
    assert!(
        integral[STALL.start + 100..STALL.end]
            .iter()
            .all(|u| u[0] == frozen),
        "integral moved during the stall"
    );
    // The release then behaves like a reset controller (u_I carries only what it carried
    // before the stall) — no windup overshoot.
    let (w_over, _) = release_response(&warm);
    let (c_over, _) = release_response(&cold);
    assert!(
        w_over <= c_over + 1e-3,
        "overshoot {w_over} vs reset {c_over}"
    );
    let release = STALL.end..STALL.end + 1500;
    assert!(max_torque_step(&warm, release.clone()) <= max_torque_step(&cold, release) + 1e-3);
}

#[test]
fn pi_integral_is_frozen_while_saturated_f32() {
    pi_integral_is_frozen_while_saturated::<f32>();
}

#[cfg(feature = "fixed-point")]
#[test]
fn pi_integral_is_frozen_while_saturated_fixed() {
    pi_integral_is_frozen_while_saturated::<ndo_smc::I16F16>();
}
