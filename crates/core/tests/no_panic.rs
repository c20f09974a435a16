//! Panic-path check for the step functions. Tests build with debug assertions, so any
//! non-saturating fixed-point operation (`+`, `*`, `-` on I16F16 panic on overflow in
//! debug) or any panicking float helper reached from a step would abort these runs.
//! The lib's `deny(clippy::panic, unwrap_used, indexing_slicing, arithmetic_side_effects)`
//! is the static half of the same check.

mod common;

use common::*;
use ndo_smc::{
    InertiaMode, KanayamaGains, OuterLoop, PiConfig, PiGains, Pose, ReferenceState,
    VelocityController, VelocityInput, Wheels,
};
use proptest::prelude::*;

fn f32_wheels() -> impl Strategy<Value = Wheels<f32>> {
    (proptest::num::f32::ANY, proptest::num::f32::ANY).prop_map(|(r, l)| Wheels::new(r, l))
}

fn drive<C: VelocityController<f32>>(
    c: &C,
    inputs: &[(Wheels<f32>, Wheels<f32>, Wheels<f32>)],
) -> Result<(), TestCaseError> {
    let mut st = c.new_state(inputs[0].0);
    for &(w, w_ref, w_ref_dot) in inputs {
        let rec = c.step(
            &mut st,
            &VelocityInput {
                w,
                w_ref,
                w_ref_dot,
            },
        );
        prop_assert!(rec.torque.right.abs() <= 3.0 && rec.torque.left.abs() <= 3.0);
        c.reset_state(&mut st, w);
    }
    Ok(())
}

proptest! {
    #[test]
    fn f32_steps_survive_any_bit_pattern(
        inputs in proptest::collection::vec((f32_wheels(), f32_wheels(), f32_wheels()), 1..20),
    ) {
        drive(&smc_ndo::<f32>(), &inputs)?;
        drive(&smc::<f32>(), &inputs)?;
        let pi = PiConfig::new(&model(), &PiGains::tuned_on_mode(&model(), InertiaMode::Yaw, 25.0), TS).unwrap();
        drive(&pi, &inputs)?;
        let outer = OuterLoop::new(&model(), &KanayamaGains::paper()).unwrap();
        for (a, b, c) in inputs {
            let r = ReferenceState { pose: Pose { x: a.right, y: a.left, theta: b.right }, v: b.left, omega: c.right, v_dot: 0.0, omega_dot: 0.0 };
            let _ = outer.step(&r, &Pose { x: c.left, y: a.right, theta: b.left }, a);
        }
    }
}

#[cfg(feature = "fixed-point")]
mod fixed {
    use super::*;
    use ndo_smc::{
        I16F16, ObserverGains, PiState, Scalar, SmcConfig, SmcGains, SmcState, SwitchingLaw,
    };

    fn fx() -> impl Strategy<Value = I16F16> {
        prop_oneof![
            any::<i32>().prop_map(I16F16::from_bits),
            Just(I16F16::MIN),
            Just(I16F16::MAX),
            Just(I16F16::ZERO),
        ]
    }

    fn fx_wheels() -> impl Strategy<Value = Wheels<I16F16>> {
        (fx(), fx()).prop_map(|(r, l)| Wheels::new(r, l))
    }

    proptest! {
        #[test]
        fn fixed_steps_survive_the_full_range(
            inputs in proptest::collection::vec((fx_wheels(), fx_wheels(), fx_wheels()), 1..30),
            seed in fx_wheels(),
            sign in any::<bool>(),
        ) {
            // Large gains too, so the products overflow and must saturate.
            let gains = SmcGains {
                lambda: 30000.0,
                switching_gain: 30000.0,
                boundary_layer: 1.0e-4,
                law: if sign { SwitchingLaw::Sign } else { SwitchingLaw::BoundaryLayer },
            };
            for g in [SmcGains::paper(), gains] {
                let cfg = SmcConfig::<I16F16>::new(&model(), &g, Some(&ObserverGains::paper()), TS).unwrap();
                let mut st = SmcState::with_estimate(&cfg, inputs[0].0, seed);
                for &(w, w_ref, w_ref_dot) in &inputs {
                    let rec = cfg.step(&mut st, &VelocityInput { w, w_ref, w_ref_dot });
                    prop_assert!(rec.torque.right.abs() <= I16F16::from_f32(3.0));
                    prop_assert!(rec.torque.left.abs() <= I16F16::from_f32(3.0));
                }
            }
            let pi = PiConfig::<I16F16>::new(&model(), &PiGains { kp: 30000.0, ki: 30000.0 }, TS).unwrap();
            let mut st = PiState::with_integral(seed);
            for &(w, w_ref, w_ref_dot) in &inputs {
                let rec = pi.step(&mut st, &VelocityInput { w, w_ref, w_ref_dot });
                prop_assert!(rec.torque.right.abs() <= I16F16::from_f32(3.0));
            }
        }
    }
}
