//! Encoder count differences (16-bit wrap), speed scaling, motor map and bridge inputs.
//! Expected values are worked out by hand in the comments.

// Tests index, unwrap and panic freely: a panic is a test failure.
#![allow(
    clippy::indexing_slicing,
    clippy::needless_range_loop,
    clippy::panic,
    clippy::unwrap_used
)]

mod common;

use common::Bench;
use ndo_smc::EstimatorKind;
use ndo_smc_app::{
    AppConfig, AppParams, AppState, BridgeInputs, DriveOutput, MotorMap, MotorParams, Wheels,
    compare_value,
};

/// Default encoder: 163 840 counts per wheel revolution, T_s = 1 ms:
/// 2π/(163 840·0.001) = 0.038349519697141 rad/s per count.
const PER_COUNT: f32 = 0.038_349_52;

/// The plain difference kind: speed = counts moved · PER_COUNT, across the 16-bit wrap
/// in both directions, the mirrored left encoder counting down when forwards.
#[test]
fn difference_speeds_follow_the_counts_across_the_wrap_with_mirrored_left_encoder() {
    let mut params = AppParams::default();
    params.encoder.estimator = EstimatorKind::Difference;
    let config = AppConfig::<f32>::new(&params).unwrap();
    assert!((config.encoder().count_speed() - PER_COUNT).abs() < 1e-7);
    let mut hw = Bench::new();
    hw.counts = Wheels::new(65_530, 3);
    let mut state = AppState::new(&config, hw.counts, hw.now);
    // Right +10 counts across the wrap; left −10 across it (mirrored: forwards).
    hw.advance(Wheels::new(10, -10), 1000);
    let r = config.tick(&mut state, &mut hw, None);
    assert!((r.w.right - 10.0 * PER_COUNT).abs() < 1e-6, "{:?}", r.w);
    assert!((r.w.left - 10.0 * PER_COUNT).abs() < 1e-6, "{:?}", r.w);
    assert_eq!(state.counts_moved(), Wheels::new(10, 10));
    // And back.
    hw.advance(Wheels::new(-300, 300), 1000);
    let r = config.tick(&mut state, &mut hw, None);
    assert!((r.w.right + 300.0 * PER_COUNT).abs() < 1e-5);
    assert!((r.w.left + 300.0 * PER_COUNT).abs() < 1e-5);
    assert_eq!(r.period_us, 1000);
    // Half the counter either way is still read as such.
    hw.advance(Wheels::new(32_767, -32_767), 1000);
    config.tick(&mut state, &mut hw, None);
    assert_eq!(state.counts_moved(), Wheels::new(32_767, 32_767));
}

#[test]
fn motor_map_matches_the_dc_motor_equations() {
    // Default motor: g_v = η·N·k_t/R = 20·0.05/1 = 1 N m/V, b_emf = g_v·N·k_e = 1 N m s/rad,
    // V_s = 24 V.
    let m = MotorMap::new(&MotorParams::default()).unwrap();
    // τ = 2 N m at w = 10 rad/s: V = (2 + 10)/1 = 12 V → duty 0.5.
    let a = m.actuate(2.0, 10.0);
    assert!((a.duty - 0.5).abs() < 1e-6 && a.torque == 2.0 && !a.saturated);
    // τ = −3 at w = 5: V = 2 V → 1/12.
    let a = m.actuate(-3.0, 5.0);
    assert!((a.duty - 1.0 / 12.0).abs() < 1e-6 && !a.saturated);
    // τ = 3 at w = 22: V = 25 V > 24 → duty 1, delivering 24 − 22 = 2 N m.
    let a = m.actuate(3.0, 22.0);
    assert_eq!(a.duty, 1.0);
    assert!(a.saturated && (a.torque - 2.0).abs() < 1e-5, "{a:?}");
    // Mirror image: τ = −3 at w = −22 → duty −1, delivering −2 N m.
    let a = m.actuate(-3.0, -22.0);
    assert_eq!(a.duty, -1.0);
    assert!(a.saturated && (a.torque + 2.0).abs() < 1e-5);

    // Other constants: k_t = 0.02, k_e = 0.03, R = 2, N = 10, η = 0.8, V_s = 12, limit 0.9.
    // g_v = 0.8·10·0.02/2 = 0.08 N m/V, b_emf = 0.08·10·0.03 = 0.024 N m s/rad.
    let p = MotorParams {
        torque_constant: 0.02,
        back_emf_constant: 0.03,
        resistance: 2.0,
        gear_ratio: 10.0,
        gear_efficiency: 0.8,
        supply_voltage: 12.0,
        max_duty: 0.9,
        invert: [false, false],
    };
    let m = MotorMap::new(&p).unwrap();
    // τ = 0.5, w = 3: V = (0.5 + 0.072)/0.08 = 7.15 V → duty 0.595833.
    let a = m.actuate(0.5, 3.0);
    assert!((a.duty - 7.15 / 12.0).abs() < 1e-6, "{a:?}");
    // τ = 1, w = 3: V = 13.4 V → duty 1.1167 > 0.9 → 0.9, delivering 0.08·10.8 − 0.072 = 0.792.
    let a = m.actuate(1.0, 3.0);
    assert_eq!(a.duty, 0.9);
    assert!(a.saturated && (a.torque - 0.792).abs() < 1e-6, "{a:?}");
    // Deliverable at w = 3: ±0.08·12·0.9 − 0.072 = (−0.936, 0.792) N m, and its upper
    // end needs exactly the duty limit.
    let (lo, hi) = m.deliverable(3.0);
    assert!(
        (lo + 0.936).abs() < 1e-6 && (hi - 0.792).abs() < 1e-6,
        "{lo} {hi}"
    );
    assert!((m.actuate(hi, 3.0).duty - 0.9).abs() < 1e-6);
}

#[test]
fn motor_polarity_flips_the_bridge_duty_not_the_wheel_duty() {
    let config = AppConfig::<f32>::new(&AppParams::default()).unwrap();
    let mut hw = Bench::new();
    let mut state = AppState::new(&config, hw.counts, hw.now);
    hw.advance(Wheels::new(0, 0), 1000);
    config.tick(&mut state, &mut hw, Some(ndo_smc_app::Command::Arm));
    hw.advance(Wheels::new(0, 0), 1000);
    let r = config.tick(
        &mut state,
        &mut hw,
        Some(ndo_smc_app::Command::Reference {
            w_ref: Wheels::new(5.0, 5.0),
            w_ref_dot: Wheels::new(0.0, 0.0),
        }),
    );
    // Both wheels forwards: positive wheel duty; the left motor is mirrored.
    assert!(r.duty.right > 0.0 && r.duty.left > 0.0, "{r:?}");
    match hw.output {
        Some(DriveOutput::Run(d)) => {
            assert_eq!(d.right, r.duty.right);
            assert_eq!(d.left, -r.duty.left);
        }
        other => panic!("expected Run, got {other:?}"),
    }
}

#[test]
fn slow_decay_bridge_inputs() {
    let b = BridgeInputs::slow_decay(0.25);
    assert_eq!((b.in1, b.in2), (1.0, 0.75));
    let b = BridgeInputs::slow_decay(-0.25);
    assert_eq!((b.in1, b.in2), (0.75, 1.0));
    assert_eq!(BridgeInputs::slow_decay(0.0), BridgeInputs::BRAKE);
    assert_eq!(BridgeInputs::slow_decay(f32::NAN), BridgeInputs::BRAKE);
    assert_eq!(BridgeInputs::slow_decay(1.5).in2, 0.0);
    assert_eq!(BridgeInputs::slow_decay(-1.5).in1, 0.0);
    let both = BridgeInputs::for_output(DriveOutput::Run(Wheels::new(1.0, -1.0)));
    assert_eq!((both.right.in1, both.right.in2), (1.0, 0.0));
    assert_eq!((both.left.in1, both.left.in2), (0.0, 1.0));
    assert_eq!(
        BridgeInputs::for_output(DriveOutput::Coast),
        Wheels::splat(BridgeInputs::COAST)
    );
}

#[test]
fn compare_values_round_and_saturate() {
    // 20 kHz from 168 MHz: ARR = 8399.
    assert_eq!(compare_value(0.5, 8399), 4200); // 4199.5 rounds up
    assert_eq!(compare_value(0.25, 8399), 2100); // 2099.75
    assert_eq!(compare_value(1.0, 8399), 8399);
    assert_eq!(compare_value(0.0, 8399), 0);
    assert_eq!(compare_value(1.2, 8399), 8399);
    assert_eq!(compare_value(-0.1, 8399), 0);
    assert_eq!(compare_value(f32::NAN, 8399), 0);
    assert_eq!(compare_value(0.5, u16::MAX), 32768);
}
