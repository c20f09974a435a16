//! `step_within`: the law clamped to what the drive can deliver this period, and the
//! observer fed exactly that torque.

mod common;

use common::*;
use ndo_smc::{
    I16F16, Scalar, SmcConfig, SmcState, StepRecord, TorqueRange, VelocityInput, Wheels,
};
use proptest::prelude::*;

/// A turn that asks for far more than the ±3 N m limits: s = ∓2 rad/s and
/// ẇ_d = ±50 rad/s² give a = ±112 rad/s², τ_unsat = ±(0.286875 + 0.260625)·112
/// ≈ ±61 N m (+ b_w·w), so the law clamps to (+3, −3).
fn demanding<S: Scalar>() -> VelocityInput<S> {
    let f = S::from_f32;
    VelocityInput {
        w: Wheels::new(f(4.0), f(-4.0)),
        w_ref: Wheels::new(f(6.0), f(-6.0)),
        w_ref_dot: Wheels::new(f(50.0), f(-50.0)),
    }
}

/// [`demanding`] turning the other way: the law clamps to (−3, +3).
fn demanding_reverse<S: Scalar>() -> VelocityInput<S> {
    let d = demanding::<S>();
    let flip = |w: Wheels<S>| Wheels::new(w.left, w.right);
    VelocityInput {
        w: flip(d.w),
        w_ref: flip(d.w_ref),
        w_ref_dot: flip(d.w_ref_dot),
    }
}

fn range<S: Scalar>(min: [f32; 2], max: [f32; 2]) -> TorqueRange<S> {
    TorqueRange {
        min: Wheels::new(S::from_f32(min[0]), S::from_f32(min[1])),
        max: Wheels::new(S::from_f32(max[0]), S::from_f32(max[1])),
    }
}

/// A step's record and the state after it.
type Outcome<S> = (StepRecord<S>, SmcState<S>);

/// One step of each from the same state: `(step, step_within)`.
fn both<S: Scalar>(
    cfg: &SmcConfig<S>,
    input: &VelocityInput<S>,
    available: &TorqueRange<S>,
) -> (Outcome<S>, Outcome<S>) {
    let start = SmcState::new(cfg, input.w);
    let (mut a, mut b) = (start, start);
    let plain = cfg.step(&mut a, input);
    let within = cfg.step_within(&mut b, input, available);
    ((plain, a), (within, b))
}

fn narrower_range_feeds_the_observer_the_delivered_torque<S: Scalar>() {
    let cfg = smc_ndo::<S>();
    let input = demanding::<S>();
    let available = range::<S>([-3.0, -2.0], [1.25, 3.0]);
    let ((plain, plain_state), (within, state)) = both(&cfg, &input, &available);
    let f = S::from_f32;
    assert_eq!(plain.torque, Wheels::new(f(3.0), f(-3.0)), "{plain:?}");
    assert_eq!(within.torque, Wheels::new(f(1.25), f(-2.0)));
    assert_eq!(within.torque_unsat, plain.torque_unsat);
    assert_eq!(within.saturated, Wheels::splat(true));
    // The observer's update with the delivered torque, through its own public API.
    let observer = cfg.observer().unwrap();
    let z0 = SmcState::new(&cfg, input.w).z();
    assert_eq!(state.z(), observer.update(z0, input.w, within.torque));
    assert_ne!(
        state.z(),
        plain_state.z(),
        "the range must change what the observer sees"
    );
}

#[test]
fn narrower_range_feeds_the_observer_the_delivered_torque_f32() {
    narrower_range_feeds_the_observer_the_delivered_torque::<f32>();
}

#[test]
fn narrower_range_feeds_the_observer_the_delivered_torque_fixed() {
    narrower_range_feeds_the_observer_the_delivered_torque::<I16F16>();
}

#[test]
fn a_range_never_widens_the_configured_limits() {
    let cfg = smc_ndo::<f32>();
    let input = demanding::<f32>();
    // Above +3 on the right (collapses onto 3), wider than ±3 on the left.
    let available = range::<f32>([10.0, -50.0], [20.0, 50.0]);
    let ((plain, _), (within, _)) = both(&cfg, &input, &available);
    assert_eq!(within.torque, Wheels::new(3.0, -3.0));
    assert_eq!(within, plain);
    // The right wheel asks for −3 against a range entirely above the limits: +3, the
    // nearer limit, is what it gets (never more than configured).
    let reverse = demanding_reverse::<f32>();
    let (_, (within, _)) = both(&cfg, &reverse, &range::<f32>([10.0, -3.0], [20.0, 3.0]));
    assert_eq!(within.torque, Wheels::new(3.0, 3.0));
}

#[test]
fn an_inverted_or_nan_range_is_ignored_per_wheel() {
    let cfg = smc_ndo::<f32>();
    let input = demanding::<f32>();
    // Right inverted (ignored: +3), left narrowed to [−1, 1] (−1).
    let available = range::<f32>([2.0, -1.0], [1.0, 1.0]);
    let (_, (within, _)) = both(&cfg, &input, &available);
    assert_eq!(within.torque, Wheels::new(3.0, -1.0));
    let nan = range::<f32>([f32::NAN, -3.0], [1.0, f32::NAN]);
    let ((plain, plain_state), (within, state)) = both(&cfg, &input, &nan);
    assert_eq!((within, state), (plain, plain_state));
}

#[test]
fn a_rejected_input_gives_zero_clamped_into_the_range() {
    let cfg = smc_ndo::<f32>();
    let bad = VelocityInput {
        w: Wheels::new(f32::NAN, 1.0),
        ..demanding::<f32>()
    };
    // Zero is not deliverable on the right (the range starts at 0.5 N m).
    let (_, (within, state)) = both(&cfg, &bad, &range::<f32>([0.5, -1.0], [2.0, 1.0]));
    assert_eq!(within.torque, Wheels::new(0.5, 0.0));
    assert!(!state.fault().is_empty());
}

proptest! {
    /// A range at least as wide as the limits changes nothing, bit for bit, over a
    /// whole sequence (f32 and Q16.16).
    #[test]
    fn a_wide_range_is_exactly_step(
        seq in prop::collection::vec((-40.0f32..40.0, -40.0f32..40.0, -400.0f32..400.0), 1..200),
        extra in 0.0f32..100.0,
    ) {
        fn run<S: Scalar>(seq: &[(f32, f32, f32)], extra: f32) -> Result<(), TestCaseError> {
            let cfg = smc_ndo::<S>();
            let wide = range::<S>([-3.0 - extra; 2], [3.0 + extra; 2]);
            let w0 = Wheels::splat(S::ZERO);
            let (mut a, mut b) = (SmcState::new(&cfg, w0), SmcState::new(&cfg, w0));
            for &(w, w_ref, w_ref_dot) in seq {
                let input = VelocityInput {
                    w: Wheels::new(S::from_f32(w), S::from_f32(-w)),
                    w_ref: Wheels::splat(S::from_f32(w_ref)),
                    w_ref_dot: Wheels::new(S::from_f32(w_ref_dot), S::from_f32(-w_ref_dot)),
                };
                prop_assert_eq!(cfg.step(&mut a, &input), cfg.step_within(&mut b, &input, &wide));
                prop_assert_eq!(a, b);
            }
            Ok(())
        }
        run::<f32>(&seq, extra)?;
        run::<I16F16>(&seq, extra)?;
    }
}
