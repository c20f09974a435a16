//! The disturbance observer: coefficients, one hand-computed update, convergence, reset.

mod common;

use common::*;
use ndo_smc::{
    ConfigError, Discretisation, Field, NdoConfig, ObserverGains, Scalar, SmcConfig, SmcGains,
    SmcState, VelocityInput, Wheels,
};
use proptest::prelude::*;

#[test]
fn exact_coefficients() {
    // β = exp(−50·0.001) = exp(−0.05) = 0.951229424500714; c = (1 − β)/T_s = 48.770575…
    let o: NdoConfig<f32> = NdoConfig::new(&model(), &ObserverGains::paper(), TS).unwrap();
    assert!((o.beta() - 0.951_229_4).abs() < 1e-7);
    assert_eq!(o.one_minus_beta(), 1.0 - o.beta());
    assert!((o.c() - 48.770_575).abs() < 1e-4);
}

#[test]
fn forward_euler_coefficients_and_stability_range() {
    let euler = |gain| ObserverGains {
        gain,
        discretisation: Discretisation::ForwardEuler,
    };
    // β = 1 − l·T_s = 0.95, c = l = 50.
    let o: NdoConfig<f32> = NdoConfig::new(&model(), &euler(50.0), TS).unwrap();
    assert!((o.beta() - 0.95).abs() < 1e-7);
    assert!((o.c() - 50.0).abs() < 1e-4);
    // l·T_s = 1.999 is still stable (β = −0.999); 2 and above are not.
    assert!(NdoConfig::<f32>::new(&model(), &euler(1999.0), TS).is_ok());
    assert_eq!(
        NdoConfig::<f32>::new(&model(), &euler(2000.0), TS),
        Err(ConfigError::Unstable(Field::ObserverGain))
    );
    // The exact discretisation is stable for any l·T_s > 0.
    let exact = ObserverGains {
        gain: 1.0e5,
        discretisation: Discretisation::Exact,
    };
    assert!(NdoConfig::<f32>::new(&model(), &exact, TS).is_ok());
}

#[test]
fn observer_errors_name_the_field() {
    let g = |gain| ObserverGains {
        gain,
        discretisation: Discretisation::Exact,
    };
    let new = |gain, ts| NdoConfig::<f32>::new(&model(), &g(gain), ts);
    assert_eq!(
        new(0.0, TS),
        Err(ConfigError::NonPositive(Field::ObserverGain))
    );
    assert_eq!(
        new(f32::NAN, TS),
        Err(ConfigError::NonFinite(Field::ObserverGain))
    );
    assert_eq!(new(50.0, 0.0), Err(ConfigError::NonPositive(Field::Period)));
    assert_eq!(
        new(50.0, f32::INFINITY),
        Err(ConfigError::NonFinite(Field::Period))
    );
}

#[cfg(feature = "fixed-point")]
#[test]
fn observer_gain_below_fixed_resolution_is_rejected() {
    // l·T_s = 1e-6: 1 − β ≈ 1e-6 < 2⁻¹⁷, so β rounds to 1 and the observer could never move.
    let g = ObserverGains {
        gain: 1.0e-3,
        discretisation: Discretisation::Exact,
    };
    assert!(matches!(
        NdoConfig::<ndo_smc::I16F16>::new(&model(), &g, TS),
        Err(ConfigError::Unrepresentable(u)) if u.field == Field::ObserverGain
    ));
    assert!(NdoConfig::<f32>::new(&model(), &g, TS).is_ok());
}

#[test]
fn one_update_matches_the_estimate_recursion() {
    // Substituting z = d̂ − c·w into z' = β z − (1−β)(c w + f + g) gives, at unchanged w,
    // d̂' = β d̂ − (1−β)(f + g) with f = −M⁻¹ b_w w and g = M⁻¹ τ (the c·w terms cancel).
    let o: NdoConfig<f32> = NdoConfig::new(&model(), &ObserverGains::paper(), TS).unwrap();
    let w = Wheels::new(10.0f32, -4.0);
    let d_hat = Wheels::new(2.0f32, -1.0);
    let tau = Wheels::new(1.5f32, -0.25);
    let z = o.seed(w, d_hat);
    let next = o.estimate(o.update(z, w, tau), w);

    let beta = (-0.05f64).exp();
    let minv = minv_closed_form();
    let f = mv(minv, [-B_W * 10.0, -B_W * -4.0]);
    let g = mv(minv, [1.5, -0.25]);
    let expect = [
        beta * 2.0 - (1.0 - beta) * (f[0] + g[0]),
        -beta - (1.0 - beta) * (f[1] + g[1]),
    ];
    // f32 rounding on z ≈ c·w ≈ 500: a few ulp(512) = 6e-5 each.
    assert!(
        (f64::from(next.right) - expect[0]).abs() < 5e-4,
        "{next:?} vs {expect:?}"
    );
    assert!(
        (f64::from(next.left) - expect[1]).abs() < 5e-4,
        "{next:?} vs {expect:?}"
    );
}

#[test]
fn observer_is_fed_the_applied_not_the_unsaturated_torque() {
    // Large error: the law asks for far more than 3 N m.
    let cfg = smc_ndo::<f32>();
    let w = Wheels::new(0.0f32, 0.0);
    let mut st = SmcState::new(&cfg, w);
    let input = VelocityInput {
        w,
        w_ref: Wheels::new(20.0, -20.0),
        w_ref_dot: Wheels::splat(0.0),
    };
    let rec = cfg.step(&mut st, &input);
    assert_eq!(rec.saturated, Wheels::new(true, true));
    assert_eq!(rec.torque, Wheels::new(3.0, -3.0));
    // At w = 0, f = 0 and d̂ was 0: d̂' = −(1−β) M⁻¹ τ_applied.
    let beta = (-0.05f64).exp();
    let g = mv(minv_closed_form(), [3.0, -3.0]);
    let next = st.estimate(&cfg, w);
    assert!(
        (f64::from(next.right) + (1.0 - beta) * g[0]).abs() < 1e-4,
        "{next:?}"
    );
    assert!(
        (f64::from(next.left) + (1.0 - beta) * g[1]).abs() < 1e-4,
        "{next:?}"
    );
}

#[test]
fn reset_reseeds_a_zero_estimate() {
    let cfg = smc_ndo::<f32>();
    let w = Wheels::new(12.0f32, 11.0);
    let mut st = SmcState::with_estimate(&cfg, w, Wheels::new(30.0, -20.0));
    assert!((st.estimate(&cfg, w).right - 30.0).abs() < 1e-3);
    st.reset(&cfg, w);
    // z = −c·w exactly, so d̂ = z + c·w is exactly zero at that w …
    assert_eq!(st.estimate(&cfg, w), Wheels::splat(0.0));
    assert_eq!(
        st.z(),
        Wheels::new(
            -cfg.observer().unwrap().c() * 12.0,
            -cfg.observer().unwrap().c() * 11.0
        )
    );
    // … and c·Δw elsewhere.
    let c = cfg.observer().unwrap().c();
    let other = st.estimate(&cfg, Wheels::new(13.0, 11.0));
    assert!(
        (other.right - c).abs() < 1e-3 && other.left == 0.0,
        "{other:?}"
    );
    // The first step after a reset reports d̂ = 0.
    let rec = cfg.step(
        &mut st,
        &VelocityInput {
            w,
            w_ref: w,
            w_ref_dot: Wheels::splat(0.0),
        },
    );
    assert_eq!(rec.d_hat, Wheels::splat(0.0));
}

/// Closed loop SMC-NDO on the f64 plant with a constant disturbance `d`; returns |d̂ − d|/|d|
/// (worst wheel) after 5/l = 0.1 s = 100 periods.
fn convergence_error<S: Scalar>(d: [f64; 2], w0: [f64; 2], w_ref: [f64; 2]) -> f64 {
    let cfg = smc_ndo::<S>();
    let mut w = w0;
    let mut st = SmcState::new(&cfg, wheels_from(w));
    let mut d_hat = [0.0; 2];
    for _ in 0..=100 {
        let input = VelocityInput {
            w: wheels_from(w),
            w_ref: wheels_from(w_ref),
            w_ref_dot: Wheels::splat(S::ZERO),
        };
        let rec = cfg.step(&mut st, &input);
        d_hat = wheels_f64(rec.d_hat);
        w = plant_step(w, wheels_f64(rec.torque), d, f64::from(TS));
    }
    ((d_hat[0] - d[0]) / d[0])
        .abs()
        .max(((d_hat[1] - d[1]) / d[1]).abs())
}

fn disturbance() -> impl Strategy<Value = f64> {
    prop_oneof![-50.0f64..-2.0, 2.0f64..50.0]
}

// Domain: the observer holds f(w_k) over the period while the plant's friction follows w(t),
// so it sees an extra M⁻¹·b_w·ẇ·T_s/2 ≈ 0.19·ẇ·5e-4 rad/s² (0.01 rad/s² at ẇ = 100 rad/s²
// during a saturated transient). The property is stated for the regulation regime it is
// about — reference within 2 rad/s of the initial speed, |d| ≥ 2 rad/s² — where that term
// stays below 0.1 % of |d|.

proptest! {
    // For a forward-Euler-exact plant the error decays as β^k: β^100 = e^−5 = 0.67 % < 1 %.
    #[test]
    fn estimate_converges_within_one_percent_after_five_time_constants_f32(
        d0 in disturbance(), d1 in disturbance(),
        w0 in -20.0f64..20.0, w1 in -20.0f64..20.0, r0 in -2.0f64..2.0, r1 in -2.0f64..2.0,
    ) {
        let e = convergence_error::<f32>([d0, d1], [w0, w1], [w0 + r0, w1 + r1]);
        prop_assert!(e < 0.01, "relative error {e}");
    }

    #[cfg(feature = "fixed-point")]
    #[test]
    fn estimate_converges_within_one_percent_after_five_time_constants_fixed(
        d0 in disturbance(), d1 in disturbance(),
        w0 in -20.0f64..20.0, w1 in -20.0f64..20.0, r0 in -2.0f64..2.0, r1 in -2.0f64..2.0,
    ) {
        let e = convergence_error::<ndo_smc::I16F16>([d0, d1], [w0, w1], [w0 + r0, w1 + r1]);
        prop_assert!(e < 0.01, "relative error {e}");
    }
}

#[test]
fn estimate_has_not_converged_after_one_time_constant() {
    // Guards the convergence property against a trivially "converged" estimate:
    // after 20 periods (1/l) the error is still ≈ e^−1 = 37 %.
    let cfg = smc_ndo::<f32>();
    let d = [20.0, -10.0];
    let mut w = [0.0; 2];
    let mut st = SmcState::new(&cfg, Wheels::splat(0.0));
    let mut rec = None;
    for _ in 0..=20 {
        let input = VelocityInput {
            w: wheels_from(w),
            w_ref: Wheels::splat(0.0),
            w_ref_dot: Wheels::splat(0.0),
        };
        let r = cfg.step(&mut st, &input);
        w = plant_step(w, wheels_f64(r.torque), d, f64::from(TS));
        rec = Some(r);
    }
    let rel = 1.0 - f64::from(rec.unwrap().d_hat.right) / 20.0;
    assert!((rel - (-1.0f64).exp()).abs() < 0.01, "{rel}");
}

#[test]
fn plain_smc_is_the_same_law_with_zero_estimate() {
    // Right after a reset SMC-NDO's d̂ is 0, so its torque equals plain SMC's.
    let input = VelocityInput {
        w: Wheels::new(10.0f32, 10.0),
        w_ref: Wheels::new(10.01, 10.0),
        w_ref_dot: Wheels::new(0.5, 0.2),
    };
    let ndo = smc_ndo::<f32>();
    let plain = smc::<f32>();
    let a = ndo.step(&mut SmcState::new(&ndo, input.w), &input);
    let b = plain.step(&mut SmcState::new(&plain, input.w), &input);
    assert_eq!(a, b);
    let _ = SmcGains::paper();
    let _ = SmcConfig::<f32>::new(&model(), &SmcGains::paper(), None, TS).unwrap();
}
