//! proptest over whole input sequences with faults injected at random periods: what the
//! controllers do on the good samples must not depend on the bad ones, beyond the
//! documented recovery (SMC-NDO continues from the last good estimate).

mod common;

use common::*;
use ndo_smc::{
    InertiaMode, InputFault, KanayamaGains, OuterLoop, PiConfig, PiGains, PiState, Pose,
    ReferenceState, Scalar, SmcConfig, SmcState, StepRecord, VelocityInput, WheelReference, Wheels,
};
use proptest::prelude::*;

/// One period: plausible values for (w_R, w_L, w_d,R, w_d,L, ẇ_d,R, ẇ_d,L), and maybe a
/// corruption (slot 0..6 in that order, bad value).
type Sample = ([f32; 6], Option<(usize, f32)>);

fn bad_value() -> impl Strategy<Value = f32> {
    prop_oneof![
        Just(f32::NAN),
        Just(f32::INFINITY),
        Just(f32::NEG_INFINITY),
        (20_001.0f32..1.0e30).prop_map(|x| x),
        (20_001.0f32..1.0e30).prop_map(|x| -x),
        any::<u32>().prop_map(|b| f32::from_bits(b | 0x7F80_0001)), // NaN payloads
    ]
}

fn sample() -> impl Strategy<Value = Sample> {
    let good = (
        -30.0f32..30.0,
        -30.0f32..30.0,
        -30.0f32..30.0,
        -30.0f32..30.0,
        -200.0f32..200.0,
        -200.0f32..200.0,
    )
        .prop_map(|(a, b, c, d, e, f)| [a, b, c, d, e, f]);
    let fault = prop_oneof![
        3 => Just(None),
        1 => (0usize..6, bad_value()).prop_map(Some),
    ];
    (good, fault)
}

fn sequence() -> impl Strategy<Value = Vec<Sample>> {
    proptest::collection::vec(sample(), 1..80)
}

fn to_input<S: Scalar>(v: [f32; 6]) -> VelocityInput<S> {
    let q = |a: f32, b: f32| Wheels::new(S::from_f32(a), S::from_f32(b));
    VelocityInput {
        w: q(v[0], v[1]),
        w_ref: q(v[2], v[3]),
        w_ref_dot: q(v[4], v[5]),
    }
}

/// The values the controller sees, and the flag it must raise (`reads_accel`: SMC reads
/// ẇ_d, PI does not).
fn applied(s: &Sample, reads_accel: bool) -> ([f32; 6], InputFault) {
    let mut v = s.0;
    let Some((slot, x)) = s.1 else {
        return (v, InputFault::NONE);
    };
    v[slot] = x;
    let flag = match slot {
        0 | 1 => InputFault::MEASURED_SPEED,
        2 | 3 => InputFault::SPEED_REFERENCE,
        _ if reads_accel => InputFault::ACCEL_REFERENCE,
        _ => InputFault::NONE,
    };
    (v, flag)
}

fn within_limits<S: Scalar>(r: &StepRecord<S>) -> bool {
    let t = wheels_f64(r.torque);
    t.iter().all(|x| x.is_finite() && x.abs() <= 3.0)
        && wheels_f64(r.d_hat).iter().all(|x| x.is_finite())
}

/// PI: the faulted run, restricted to its good samples, is exactly the clean run of those
/// samples; bad samples give the safe record and leave the integral alone.
fn pi_ignores_bad_samples<S: Scalar>(
    seq: &[Sample],
    mode: InertiaMode,
) -> Result<(), TestCaseError> {
    let cfg =
        PiConfig::<S>::new(&model(), &PiGains::tuned_on_mode(&model(), mode, 25.0), TS).unwrap();
    let (mut faulted, mut clean) = (PiState::<S>::new(), PiState::<S>::new());
    for s in seq {
        let (v, flag) = applied(s, false);
        let before = faulted.integral();
        let rec = cfg.step(&mut faulted, &to_input(v));
        prop_assert_eq!(faulted.fault(), flag);
        prop_assert!(within_limits(&rec), "{:?}", rec);
        if flag.is_empty() {
            // The clean run sees the uncorrupted values; a corrupted ẇ_d (unread) is
            // still a good sample, and the clean run gets the corrupted one too.
            let expect = cfg.step(&mut clean, &to_input(v));
            prop_assert_eq!(rec, expect);
            prop_assert_eq!(faulted.integral(), clean.integral());
        } else {
            prop_assert_eq!(rec, safe(Wheels::splat(S::ZERO)));
            prop_assert_eq!(faulted.integral(), before);
        }
    }
    Ok(())
}

/// SMC(-NDO): bad samples give the safe record (with the held d̂) and leave z alone; the
/// good samples behave exactly like a reference run that is re-seeded, at each recovery,
/// with `SmcState::with_estimate(w, last good d̂)` — the documented recovery. On the
/// recovery step itself the reference forms d̂ as (d̂ − c·w) + c·w, which f32 rounds
/// (ulp of |c·w| ≤ 1 500: 1.2·10⁻⁴ rad/s²); every other step is bit-exact.
fn smc_recovers_from_the_held_estimate<S: Scalar>(
    cfg: &SmcConfig<S>,
    seq: &[Sample],
    d0: Wheels<S>,
) -> Result<(), TestCaseError> {
    let w0 = to_input::<S>(seq[0].0).w;
    let mut st = SmcState::with_estimate(cfg, w0, d0);
    let mut reference = st;
    let mut held = d0;
    let mut recovering = false;
    for (k, s) in seq.iter().enumerate() {
        let (v, flag) = applied(s, true);
        let input = to_input::<S>(v);
        let z_before = st.z();
        let rec = cfg.step(&mut st, &input);
        prop_assert_eq!(st.fault(), flag, "k {}", k);
        prop_assert!(within_limits(&rec), "{:?}", rec);
        if !flag.is_empty() {
            prop_assert_eq!(
                rec,
                safe(if cfg.observer().is_some() {
                    held
                } else {
                    Wheels::splat(S::ZERO)
                })
            );
            prop_assert_eq!(st.z(), z_before);
            recovering = true;
            continue;
        }
        if recovering {
            reference = SmcState::with_estimate(cfg, input.w, held);
            recovering = false;
            let expect = cfg.step(&mut reference, &input);
            if cfg.observer().is_some() {
                prop_assert_eq!(rec.d_hat, held, "k {}: recovery must use the held d̂", k);
            }
            let (a, b) = (
                wheels_f64(rec.torque_unsat),
                wheels_f64(expect.torque_unsat),
            );
            for i in 0..2 {
                prop_assert!(
                    (a[i] - b[i]).abs() <= 1e-3,
                    "k {}: {:?} vs {:?}",
                    k,
                    rec,
                    expect
                );
            }
            let (za, zb) = (wheels_f64(st.z()), wheels_f64(reference.z()));
            for i in 0..2 {
                prop_assert!(
                    (za[i] - zb[i]).abs() <= 1e-3,
                    "k {}: z {:?} vs {:?}",
                    k,
                    za,
                    zb
                );
            }
            reference = st;
        } else {
            let expect = cfg.step(&mut reference, &input);
            prop_assert_eq!(rec, expect, "k {}", k);
            prop_assert_eq!(st.z(), reference.z());
        }
        held = rec.d_hat;
    }
    Ok(())
}

proptest! {
    #[test]
    fn pi_sequences_f32(seq in sequence(), fwd in any::<bool>()) {
        pi_ignores_bad_samples::<f32>(&seq, if fwd { InertiaMode::Forward } else { InertiaMode::Yaw })?;
    }

    #[test]
    fn smc_ndo_sequences_f32(seq in sequence(), d0 in (-60.0f32..60.0, -60.0f32..60.0)) {
        smc_recovers_from_the_held_estimate(&smc_ndo::<f32>(), &seq, Wheels::new(d0.0, d0.1))?;
    }

    #[test]
    fn smc_sequences_f32(seq in sequence()) {
        smc_recovers_from_the_held_estimate(&smc::<f32>(), &seq, Wheels::splat(0.0))?;
    }

    #[test]
    fn outer_loop_sequences(
        steps in proptest::collection::vec(
            (proptest::collection::vec(-5.0f32..5.0, 10), proptest::option::weighted(0.25, (0usize..10, bad_value()))),
            1..40,
        ),
    ) {
        // Stateless: every output equals a lone call of a fresh outer loop, a bad input
        // gives the stop command with its flag, and a good one after it is unaffected.
        let outer = OuterLoop::new(&model(), &KanayamaGains::paper()).unwrap();
        for (mut v, bad) in steps {
            if let Some((i, x)) = bad {
                v[i] = x;
            }
            let r = ReferenceState { pose: Pose { x: v[0], y: v[1], theta: v[2] }, v: v[3], omega: v[4], v_dot: 0.0, omega_dot: 0.0 };
            let p = Pose { x: v[5], y: v[6], theta: v[7] };
            let w = Wheels::new(v[8], v[9]);
            let (out, fault) = outer.step_flagged(&r, &p, w);
            let fresh = OuterLoop::new(&model(), &KanayamaGains::paper()).unwrap();
            prop_assert_eq!(fresh.step_flagged(&r, &p, w), (out, fault));
            prop_assert_eq!(fault.is_empty(), bad.is_none());
            if !fault.is_empty() {
                prop_assert_eq!(out, WheelReference::default());
            }
            let all = [out.w_ref.right, out.w_ref.left, out.w_ref_dot.right, out.w_ref_dot.left, out.v_d, out.omega_d];
            prop_assert!(all.iter().all(|x| x.is_finite()));
        }
    }
}

#[cfg(feature = "fixed-point")]
mod fixed {
    use super::*;
    use ndo_smc::I16F16;

    proptest! {
        #[test]
        fn pi_sequences_fixed(seq in sequence()) {
            pi_ignores_bad_samples::<I16F16>(&seq, InertiaMode::Yaw)?;
        }

        #[test]
        fn smc_ndo_sequences_fixed(seq in sequence(), d0 in (-60.0f32..60.0, -60.0f32..60.0)) {
            let d0 = Wheels::new(I16F16::from_f32(d0.0), I16F16::from_f32(d0.1));
            smc_recovers_from_the_held_estimate(&smc_ndo::<I16F16>(), &seq, d0)?;
        }
    }
}
