//! PI baseline: spec tunings, hand-computed steps, conditional integration, bumpless k_i.

mod common;

use common::*;
use ndo_smc::{
    ConfigError, Field, InertiaMode, PiConfig, PiGains, PiState, StepRecord, VelocityInput, Wheels,
};
use proptest::prelude::*;

#[test]
fn spec_tunings() {
    // J_yaw = M00 − M01 = 0.286875 + 0.260625 = 0.5475 → k_p = 25·0.5475 = 13.6875,
    // k_i = 13.6875·25/4 = 85.546875. J_fwd = 0.286875 − 0.260625 = 0.02625 →
    // k_p = 0.65625, k_i = 4.1015625.
    let pid = PiGains::tuned_on_mode(&model(), InertiaMode::Yaw, 25.0);
    let fwd = PiGains::tuned_on_mode(&model(), InertiaMode::Forward, 25.0);
    assert!(
        (pid.kp - 13.6875).abs() < 1e-5 && (pid.ki - 85.546_875).abs() < 1e-4,
        "{pid:?}"
    );
    assert!(
        (fwd.kp - 0.65625).abs() < 1e-5 && (fwd.ki - 4.101_562_5).abs() < 1e-5,
        "{fwd:?}"
    );
}

fn pid() -> PiConfig<f32> {
    PiConfig::new(
        &model(),
        &PiGains::tuned_on_mode(&model(), InertiaMode::Yaw, 25.0),
        TS,
    )
    .unwrap()
}

fn input(w: [f32; 2], w_ref: [f32; 2]) -> VelocityInput<f32> {
    VelocityInput {
        w: w.into(),
        w_ref: w_ref.into(),
        w_ref_dot: Wheels::splat(0.0),
    }
}

fn close(a: Wheels<f32>, e: [f64; 2], tol: f64) -> bool {
    (f64::from(a.right) - e[0]).abs() < tol && (f64::from(a.left) - e[1]).abs() < tol
}

#[test]
fn unsaturated_step_integrates() {
    // e = (0.1, −0.2); k_i·T_s = 0.085546875; u_I = (0.0085546875, −0.017109375);
    // τ = k_p e + u_I = (1.36875 + 0.0085546875, −2.7375 − 0.017109375) = (1.3773046875, −2.754609375).
    let cfg = pid();
    let mut st = PiState::new();
    let rec = cfg.step(&mut st, &input([0.0, 0.0], [0.1, -0.2]));
    assert!(
        close(st.integral(), [0.008_554_687_5, -0.017_109_375], 1e-7),
        "{st:?}"
    );
    assert!(
        close(rec.torque, [1.377_304_687_5, -2.754_609_375], 1e-6),
        "{rec:?}"
    );
    assert_eq!(rec.saturated, Wheels::new(false, false));
    assert!(close(rec.s, [-0.1, 0.2], 1e-7));
    assert_eq!(rec.d_hat, Wheels::splat(0.0));
}

#[test]
fn integration_stops_while_pushing_into_saturation() {
    // e = (1, −1): k_p e = ±13.6875 is beyond ±3 in the direction of e: integral kept at 0.
    let cfg = pid();
    let mut st = PiState::new();
    let rec = cfg.step(&mut st, &input([0.0, 0.0], [1.0, -1.0]));
    assert_eq!(st.integral(), Wheels::splat(0.0));
    assert!(close(rec.torque_unsat, [13.6875, -13.6875], 1e-5));
    assert_eq!(rec.torque, Wheels::new(3.0, -3.0));
    assert_eq!(rec.saturated, Wheels::new(true, true));
}

#[test]
fn integration_resumes_when_the_error_drives_out_of_saturation() {
    // u_I = 5 (wound up), e = −0.1: v = −1.36875 + 4.9914453125 = 3.6226953125 > 3 but e < 0
    // pulls back, so the candidate 4.9914453125 is accepted and τ_unsat uses it.
    let cfg = pid();
    let mut st = PiState::with_integral(Wheels::new(5.0, -5.0));
    let rec = cfg.step(&mut st, &input([0.1, -0.1], [0.0, 0.0]));
    assert!(
        close(st.integral(), [4.991_445_312_5, -4.991_445_312_5], 1e-6),
        "{st:?}"
    );
    assert!(
        close(rec.torque_unsat, [3.622_695_312_5, -3.622_695_312_5], 1e-6),
        "{rec:?}"
    );
    assert_eq!(rec.torque, Wheels::new(3.0, -3.0));
    assert_eq!(rec.saturated, Wheels::new(true, true));
}

#[test]
fn reset_clears_the_integral() {
    let mut st = PiState::with_integral(Wheels::new(1.0f32, 2.0));
    st.reset();
    assert_eq!(st, PiState::new());
    assert_eq!(st.integral(), Wheels::splat(0.0));
}

#[test]
fn pi_errors_name_the_field() {
    let new = |kp, ki, ts| PiConfig::<f32>::new(&model(), &PiGains { kp, ki }, ts).map(|_| ());
    assert_eq!(new(-1.0, 1.0, TS), Err(ConfigError::Negative(Field::Kp)));
    assert_eq!(
        new(1.0, f32::NAN, TS),
        Err(ConfigError::NonFinite(Field::Ki))
    );
    assert_eq!(
        new(1.0, 1.0, 0.0),
        Err(ConfigError::NonPositive(Field::Period))
    );
    let nan_bw = PiGains::tuned_on_mode(&model(), InertiaMode::Yaw, f32::NAN);
    assert_eq!(
        PiConfig::<f32>::new(&model(), &nan_bw, TS).map(|_| ()),
        Err(ConfigError::NonFinite(Field::Kp))
    );
}

#[test]
fn retuning_ki_is_bumpless() {
    // Hold w_d = 10 against d = (8, 4) rad/s² (compensation −M_n·d = (−1.25, 0.94) N m) on the plant until e ≈ 0; the integral then
    // carries the compensating torque. Swapping in a config with 3× k_i (and 2× k_p) leaves
    // the torque unchanged, because the state stores k_i·∫e [N m], not ∫e.
    let cfg = pid();
    let d = [8.0, 4.0];
    let mut w = [10.0f64, 10.0];
    let mut st = PiState::new();
    let mut last = StepRecord::default();
    for _ in 0..5000 {
        last = cfg.step(&mut st, &input([w[0] as f32, w[1] as f32], [10.0, 10.0]));
        w = plant_step(w, wheels_f64(last.torque), d, f64::from(TS));
    }
    assert!(
        last.s.right.abs() < 1e-4 && last.s.left.abs() < 1e-4,
        "{last:?}"
    );
    let g = PiGains::tuned_on_mode(&model(), InertiaMode::Yaw, 25.0);
    let retuned = PiConfig::new(
        &model(),
        &PiGains {
            kp: 2.0 * g.kp,
            ki: 3.0 * g.ki,
        },
        TS,
    )
    .unwrap();
    let next = retuned.step(&mut st, &input([w[0] as f32, w[1] as f32], [10.0, 10.0]));
    assert!(
        (next.torque.right - last.torque.right).abs() < 2e-3,
        "{next:?} vs {last:?}"
    );
    assert!(
        (next.torque.left - last.torque.left).abs() < 2e-3,
        "{next:?} vs {last:?}"
    );
    // The torque is far from zero, so a state holding ∫e would have jumped by 2·τ.
    assert!(last.torque.right.abs() > 0.5, "{last:?}");
}

proptest! {
    #[test]
    fn torque_never_exceeds_its_limits(
        steps in proptest::collection::vec((-50.0f32..50.0, -50.0f32..50.0, -50.0f32..50.0, -50.0f32..50.0), 1..100),
        fwd in any::<bool>(),
    ) {
        let mode = if fwd { InertiaMode::Forward } else { InertiaMode::Yaw };
        let cfg = PiConfig::<f32>::new(&model(), &PiGains::tuned_on_mode(&model(), mode, 25.0), TS).unwrap();
        let mut st = PiState::new();
        for (a, b, c, d) in steps {
            let rec = cfg.step(&mut st, &input([a, b], [c, d]));
            prop_assert!(rec.torque.right.abs() <= 3.0 && rec.torque.left.abs() <= 3.0, "{rec:?}");
            prop_assert!(rec.torque_unsat.right.is_finite() && rec.torque_unsat.left.is_finite());
            // Conditional integration keeps the integral inside the limits once it starts there.
            prop_assert!(st.integral().right.abs() <= 3.0 + 1e-6 && st.integral().left.abs() <= 3.0 + 1e-6, "{st:?}");
        }
    }
}
