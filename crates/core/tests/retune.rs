//! Live retuning: the configuration is swapped every N periods in closed loop, and at each
//! swap the torque differs from what the old configuration would have given at the same
//! instant (same state, same input) by no more than a stated bound.
//!
//! Bounds (clamp and sat are 1-Lipschitz; M = M_n, rows summed in absolute value):
//! - SMC λ, K, Φ (state kept): |Δτ_i| ≤ Σ_j |M_ij|·(|Δλ|·|s_j| + |ΔK|·min(1, |s_j|/Φ_b)
//!   + K_a·|s_j|·|1/Φ_b − 1/Φ_a|) — proportional to |s|, zero on the sliding surface.
//! - Observer gain l (with `SmcState::retune`): d̂ is carried over, so
//!   |Δτ_i| ≤ Σ_j |M_ij|·ε, ε the rounding of the re-based z (f32: a few ulp of |z|).
//! - PI k_p, k_i (state u_I = k_i∫e kept): |Δτ_i| ≤ (|Δk_p| + max(k_i)·T_s)·|e_i|.

mod common;

use common::*;
use ndo_smc::{
    InertiaMode, ObserverGains, PiConfig, PiGains, PiState, Scalar, SmcConfig, SmcGains, SmcState,
    StepRecord, SwitchingLaw, VelocityInput, Wheels,
};

const N: usize = 50;
const STEPS: usize = 3000;
const D: [f64; 2] = [-5.0, -3.0];

/// A moving reference (rad/s) and its derivative (rad/s²) at period k; with D it needs
/// at most ≈ 2 N m, so the loop tracks without saturating (the regime retuning is for).
fn reference(k: usize) -> ([f64; 2], [f64; 2]) {
    let t = k as f64 * f64::from(TS);
    (
        [10.0 + (2.0 * t).sin(), 9.0 + (2.0 * t).cos()],
        [2.0 * (2.0 * t).cos(), -2.0 * (2.0 * t).sin()],
    )
}

fn input<S: Scalar>(w: [f64; 2], k: usize) -> VelocityInput<S> {
    let (r, rd) = reference(k);
    VelocityInput {
        w: wheels_from(w),
        w_ref: wheels_from(r),
        w_ref_dot: wheels_from(rd),
    }
}

fn m_row_abs() -> [[f64; 2]; 2] {
    [[M_DIAG.abs(), M_OFF.abs()], [M_OFF.abs(), M_DIAG.abs()]]
}

/// Runs the loop, swapping between `configs` every N periods (through `swap`, which may
/// re-base the state). At each swap, `check(old, new, s, e)` gets the counterfactual
/// record of the old config and the record of the new one. Returns the last record.
fn run_swapping<C: Copy, St: Copy, S: Scalar>(
    configs: &[C],
    mut state: St,
    step: impl Fn(&C, &mut St, &VelocityInput<S>) -> StepRecord<S>,
    swap: impl Fn(&mut St, &C, &C, Wheels<S>),
    mut check: impl FnMut(usize, &StepRecord<S>, &StepRecord<S>),
) -> StepRecord<S> {
    let mut w = reference(0).0;
    let mut last = StepRecord::default();
    let mut swaps = 0;
    for k in 0..STEPS {
        let cur = k / N % configs.len();
        let inp = input::<S>(w, k);
        if k > 0 && k % N == 0 {
            let prev = (k / N - 1) % configs.len();
            let old = step(&configs[prev], &mut state.clone(), &inp);
            swap(&mut state, &configs[prev], &configs[cur], inp.w);
            last = step(&configs[cur], &mut state, &inp);
            if k >= 500 {
                // After the initial transient: the regime retuning is meant for.
                check(k, &old, &last);
                swaps += 1;
            }
        } else {
            last = step(&configs[cur], &mut state, &inp);
        }
        w = plant_step(w, wheels_f64(last.torque), D, f64::from(TS));
    }
    assert!(swaps >= 40, "{swaps}");
    last
}

fn smc_gains_swap_is_bumpless<S: Scalar>(eps: f64) {
    let a = SmcGains::paper();
    let b = SmcGains {
        lambda: 40.0,
        switching_gain: 6.0,
        boundary_layer: 0.2,
        law: SwitchingLaw::BoundaryLayer,
    };
    let obs = ObserverGains::paper();
    let ca = SmcConfig::<S>::new(&model(), &a, Some(&obs), TS).unwrap();
    let cb = SmcConfig::<S>::new(&model(), &b, Some(&obs), TS).unwrap();
    let gains = [a, b];
    let m = m_row_abs();
    let mut worst = 0.0f64;
    let mut s_max = 0.0f64;
    let mut k_index = 0;
    let last = run_swapping(
        &[ca, cb],
        SmcState::new(&ca, input::<S>(reference(0).0, 0).w),
        |c, st, i| c.step(st, i),
        |_, _, _, _| {},
        |k, old, new| {
            let (ga, gb) = if (k / N) % 2 == 1 {
                (gains[0], gains[1])
            } else {
                (gains[1], gains[0])
            };
            k_index += 1;
            let s = wheels_f64(old.s);
            s_max = s_max.max(s[0].abs()).max(s[1].abs());
            let term = |j: usize| {
                let sj = s[j].abs();
                f64::from((gb.lambda - ga.lambda).abs()) * sj
                    + f64::from((gb.switching_gain - ga.switching_gain).abs())
                        * (sj / f64::from(gb.boundary_layer)).min(1.0)
                    + f64::from(ga.switching_gain)
                        * sj
                        * (1.0 / f64::from(gb.boundary_layer) - 1.0 / f64::from(ga.boundary_layer))
                            .abs()
            };
            let (to, tn) = (wheels_f64(old.torque), wheels_f64(new.torque));
            for i in 0..2 {
                let bound = m[i][0] * term(0) + m[i][1] * term(1) + eps;
                let jump = (tn[i] - to[i]).abs();
                assert!(
                    jump <= bound,
                    "k {k} wheel {i}: jump {jump} > bound {bound}"
                );
                worst = worst.max(jump);
            }
        },
    );
    assert!(k_index > 0);
    eprintln!("worst SMC swap jump {worst} N m, largest |s| at a swap {s_max} rad/s");
    // Swaps happen on the sliding surface's boundary layer (|s| < Φ), where the bound
    // is a fraction of the torque range.
    assert!(s_max < 0.1, "{s_max}");
    let s = wheels_f64(last.s);
    assert!(s[0].abs() < 0.05 && s[1].abs() < 0.05, "{last:?}");
}

#[test]
fn smc_gains_swap_is_bumpless_f32() {
    smc_gains_swap_is_bumpless::<f32>(1e-5);
}

#[cfg(feature = "fixed-point")]
#[test]
fn smc_gains_swap_is_bumpless_fixed() {
    // Each config rounds its own products: ≈ 10 roundings of 2⁻¹⁶ through M.
    smc_gains_swap_is_bumpless::<ndo_smc::I16F16>(5e-4);
}

fn observer_gain_swap_with_retune_is_bumpless<S: Scalar>(eps_d: f64) {
    let g = SmcGains::paper();
    let obs = |gain| ObserverGains {
        gain,
        ..ObserverGains::paper()
    };
    let ca = SmcConfig::<S>::new(&model(), &g, Some(&obs(50.0)), TS).unwrap();
    let cb = SmcConfig::<S>::new(&model(), &g, Some(&obs(100.0)), TS).unwrap();
    let m = m_row_abs();
    let mut worst = 0.0f64;
    run_swapping(
        &[ca, cb],
        SmcState::new(&ca, input::<S>(reference(0).0, 0).w),
        |c, st, i| c.step(st, i),
        |st, from, to, w| st.retune(from, to, w),
        |k, old, new| {
            let (dn, dd) = (wheels_f64(new.d_hat), wheels_f64(old.d_hat));
            let (to, tn) = (wheels_f64(old.torque), wheels_f64(new.torque));
            for i in 0..2 {
                assert!((dn[i] - dd[i]).abs() <= eps_d, "k {k}: d̂ {dn:?} vs {dd:?}");
                let bound = (m[i][0] + m[i][1]) * eps_d;
                let jump = (tn[i] - to[i]).abs();
                assert!(jump <= bound, "k {k} wheel {i}: jump {jump} > {bound}");
                worst = worst.max(jump);
            }
        },
    );
    eprintln!("worst observer-gain swap jump {worst} N m");
}

#[test]
fn observer_gain_swap_with_retune_is_bumpless_f32() {
    // |z| ≈ c·w ≲ 95·12 ≈ 1 100 rad/s²: ulp 1.2·10⁻⁴, a few roundings.
    observer_gain_swap_with_retune_is_bumpless::<f32>(1e-3);
}

#[cfg(feature = "fixed-point")]
#[test]
fn observer_gain_swap_with_retune_is_bumpless_fixed() {
    // Re-basing is exact in fixed point: z_b = d̂ − c_b·w, then z_b + c_b·w = d̂.
    observer_gain_swap_with_retune_is_bumpless::<ndo_smc::I16F16>(0.0);
}

#[test]
fn observer_gain_swap_without_retune_is_not_bumpless() {
    // The counter-check: swapping l alone moves d̂ by (c_b − c_a)·w ≈ 46·10 rad/s².
    let g = SmcGains::paper();
    let ca = SmcConfig::<f32>::new(&model(), &g, Some(&ObserverGains::paper()), TS).unwrap();
    let cb = SmcConfig::<f32>::new(
        &model(),
        &g,
        Some(&ObserverGains {
            gain: 100.0,
            ..ObserverGains::paper()
        }),
        TS,
    )
    .unwrap();
    let mut worst = 0.0f64;
    run_swapping(
        &[ca, cb],
        SmcState::new(&ca, input::<f32>(reference(0).0, 0).w),
        |c, st, i| c.step(st, i),
        |_, _, _, _| {},
        |_, old, new| {
            let (a, b) = (wheels_f64(old.torque), wheels_f64(new.torque));
            worst = worst.max((a[0] - b[0]).abs()).max((a[1] - b[1]).abs());
        },
    );
    assert!(worst > 1.0, "{worst}");
}

fn pi_gains_swap_is_bumpless<S: Scalar>(eps: f64) {
    let a = PiGains::tuned_on_mode(&model(), InertiaMode::Yaw, 25.0);
    let b = PiGains {
        kp: 2.0 * a.kp,
        ki: 3.0 * a.ki,
    };
    let ca = PiConfig::<S>::new(&model(), &a, TS).unwrap();
    let cb = PiConfig::<S>::new(&model(), &b, TS).unwrap();
    let dkp = f64::from((b.kp - a.kp).abs());
    let ki_ts = f64::from(a.ki.max(b.ki)) * f64::from(TS);
    let mut worst = 0.0f64;
    run_swapping(
        &[ca, cb],
        PiState::<S>::new(),
        |c, st, i| c.step(st, i),
        |_, _, _, _| {},
        |k, old, new| {
            let e = wheels_f64(old.s).map(f64::abs);
            let (to, tn) = (wheels_f64(old.torque), wheels_f64(new.torque));
            for i in 0..2 {
                let bound = (dkp + ki_ts) * e[i] + eps;
                let jump = (tn[i] - to[i]).abs();
                assert!(jump <= bound, "k {k} wheel {i}: jump {jump} > {bound}");
                worst = worst.max(jump);
            }
        },
    );
    eprintln!("worst PI swap jump {worst} N m");
}

#[test]
fn pi_gains_swap_is_bumpless_f32() {
    pi_gains_swap_is_bumpless::<f32>(1e-5);
}

#[cfg(feature = "fixed-point")]
#[test]
fn pi_gains_swap_is_bumpless_fixed() {
    pi_gains_swap_is_bumpless::<ndo_smc::I16F16>(1e-3);
}
