//! Where the duty limit cuts the torque, the law's torque is clamped to what the motor
//! delivers and the observer is fed that. Checked against the spec §4 observer written
//! out by hand.

// Tests index, unwrap and panic freely: a panic is a test failure.
#![allow(
    clippy::indexing_slicing,
    clippy::needless_range_loop,
    clippy::panic,
    clippy::unwrap_used
)]

mod common;

use common::{Bench, inertia, inverse, mul};
use ndo_smc::{SmcState, VelocityInput};
use ndo_smc_app::{AppConfig, AppParams, AppState, Command, MotorParams, Wheels};

/// A 2 V supply: at most g_v·V_s = 2 N m at standstill, below the law's 3 N m limit.
fn weak_supply() -> AppParams {
    AppParams {
        motor: MotorParams {
            supply_voltage: 2.0,
            ..MotorParams::default()
        },
        ..AppParams::default()
    }
}

/// Spec §4: z_{k+1} = β·z − (1 − β)·(c·w − M⁻¹·b_w·w + M⁻¹·τ), β = e^{−l·T_s},
/// c = (1 − β)/T_s, l = 50 s⁻¹, T_s = 1 ms, b_w = 0.005 (f64).
fn observer_update(z: [f64; 2], w: [f64; 2], tau: [f64; 2]) -> [f64; 2] {
    let p = ndo_smc::RobotParams::paper_figures();
    let m_inv = inverse(inertia(&p, 1.0));
    let beta = (-50.0f64 * 1.0e-3).exp();
    let c = (1.0 - beta) / 1.0e-3;
    let bw = f64::from(p.viscous_friction);
    let friction = mul(m_inv, [bw * w[0], bw * w[1]]);
    let drive = mul(m_inv, tau);
    [0, 1].map(|i| beta * z[i] - (1.0 - beta) * (c * w[i] - friction[i] + drive[i]))
}

fn f64s(w: Wheels<f32>) -> [f64; 2] {
    [f64::from(w.right), f64::from(w.left)]
}

#[test]
fn saturated_ticks_feed_the_delivered_torque_to_the_observer() {
    let config = AppConfig::<f32>::new(&weak_supply()).unwrap();
    let mut hw = Bench::new();
    let mut state = AppState::new(&config, hw.counts, hw.now);
    hw.advance(Wheels::new(0, 0), 1000);
    config.tick(&mut state, &mut hw, Some(Command::Arm));

    // 13 counts per period on each wheel (left mirrored), the same on both: the law
    // reads the estimate w of that, equal on both wheels.
    hw.advance(Wheels::new(13, -13), 1000);
    let z_before = f64s(state.controller().z());
    let r = config.tick(
        &mut state,
        &mut hw,
        Some(Command::Reference {
            w_ref: Wheels::splat(10.0),
            w_ref_dot: Wheels::splat(0.0),
        }),
    );
    let w = f64::from(r.w.right);
    assert!(w > 0.0 && r.w.left == r.w.right, "{:?}", r.w);
    // The law asks for its 3 N m limit; 3 N m at w needs (3 + w)/1 V > 2 V, so the most
    // the bridge delivers is g_v·V_s·1 − b_emf·w = 2 − w at duty 1, and the law's
    // torque is clamped to that.
    let delivered = 2.0 - w;
    for torque in [r.torque, r.torque_applied] {
        for t in [torque.right, torque.left] {
            assert!((f64::from(t) - delivered).abs() < 1e-5, "{r:?}");
        }
    }
    for d in [r.duty.right, r.duty.left] {
        assert!((d - 1.0).abs() < 1e-6, "{r:?}");
    }
    assert_eq!(r.duty_saturated, Wheels::splat(true));

    let expected = observer_update(z_before, [w, w], [delivered, delivered]);
    let law_fed = observer_update(z_before, [w, w], [3.0, 3.0]);
    let got = f64s(state.controller().z());
    for i in 0..2 {
        assert!(
            (got[i] - expected[i]).abs() < 1e-3 * (1.0 + expected[i].abs()),
            "wheel {i}: z = {} expected {} (law-fed would be {})",
            got[i],
            expected[i],
            law_fed[i]
        );
        // The two differ by (1 − β)·M⁻¹·(3 − delivered): the test can tell them apart.
        assert!((law_fed[i] - expected[i]).abs() > 100.0 * 1e-3 * (1.0 + expected[i].abs()));
    }
}

#[test]
fn unsaturated_ticks_leave_the_core_step_untouched() {
    let config = AppConfig::<f32>::new(&AppParams::default()).unwrap();
    let mut hw = Bench::new();
    let mut state = AppState::new(&config, hw.counts, hw.now);
    hw.advance(Wheels::new(0, 0), 1000);
    config.tick(&mut state, &mut hw, Some(Command::Arm));
    for k in 0..20 {
        hw.advance(Wheels::new(13, -13), 1000);
        let mut core_state: SmcState<f32> = *state.controller();
        let r = config.tick(
            &mut state,
            &mut hw,
            Some(Command::Reference {
                w_ref: Wheels::splat(0.5),
                w_ref_dot: Wheels::splat(0.0),
            }),
        );
        assert_eq!(r.duty_saturated, Wheels::splat(false), "tick {k}");
        let core = config.controller().step(
            &mut core_state,
            &VelocityInput {
                w: r.w,
                w_ref: r.w_ref,
                w_ref_dot: r.w_ref_dot,
            },
        );
        assert_eq!(core.torque, r.torque);
        assert_eq!(
            core_state,
            *state.controller(),
            "tick {k}: observer state differs"
        );
    }
}
