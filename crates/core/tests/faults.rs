//! The bad-input policy (docs/hardening.md): every rejected input gives the safe output,
//! the right flag and an untouched state; good inputs afterwards recover without a reset.

mod common;

use common::fixtures::{nominal, pose, reference};
use common::*;
use ndo_smc::{
    InertiaMode, InputFault, InputLimits, KanayamaGains, LimitError, LimitField, NominalModel,
    OuterLoop, PiConfig, PiGains, PiState, Pose, PoseLimits, ReferenceState, RobotParams, Scalar,
    SmcConfig, SmcState, StepRecord, VelocityController, VelocityInput, WheelReference, Wheels,
};

fn pid<S: Scalar>() -> PiConfig<S> {
    PiConfig::new(
        &model(),
        &PiGains::tuned_on_mode(&model(), InertiaMode::Yaw, 25.0),
        TS,
    )
    .unwrap()
}

/// Bad values for a slot, as f32 (quantised with `from_f32` for fixed point): non-finite,
/// just beyond the default limit, and absurd.
fn bad_values(limit: f32) -> [f32; 7] {
    [
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        limit + 1.0,
        -(limit + 1.0),
        1.0e30,
        -f32::MAX,
    ]
}

/// `input` with one value of slot `slot` (0 = w, 1 = w_d, 2 = ẇ_d) replaced on wheel `left`.
fn corrupt<S: Scalar>(
    mut input: VelocityInput<S>,
    slot: usize,
    left: bool,
    x: f32,
) -> VelocityInput<S> {
    let target = match slot {
        0 => &mut input.w,
        1 => &mut input.w_ref,
        _ => &mut input.w_ref_dot,
    };
    if left {
        target.left = S::from_f32(x);
    } else {
        target.right = S::from_f32(x);
    }
    input
}

const SLOT_FLAGS: [InputFault; 3] = [
    InputFault::MEASURED_SPEED,
    InputFault::SPEED_REFERENCE,
    InputFault::ACCEL_REFERENCE,
];
const DEFAULT_LIMITS: [f32; 3] = [500.0, 500.0, 20_000.0];

fn smc_rejects_every_bad_input<S: Scalar>() {
    for cfg in [smc_ndo::<S>(), smc::<S>()] {
        // A warmed-up state with a non-zero estimate, so "unchanged" is not trivially zero.
        let mut warm = SmcState::with_estimate(&cfg, nominal::<S>().w, wheels_from([7.0, -3.0]));
        let good = cfg.step(&mut warm, &nominal());
        assert!(warm.fault().is_empty());
        for slot in 0..3 {
            for left in [false, true] {
                for x in bad_values(DEFAULT_LIMITS[slot]) {
                    let mut st = warm;
                    let input = corrupt(nominal::<S>(), slot, left, x);
                    let rec = cfg.step(&mut st, &input);
                    assert_eq!(rec, safe(good.d_hat), "slot {slot} left {left} x {x}");
                    assert_eq!(st.fault(), SLOT_FLAGS[slot], "slot {slot} x {x}");
                    assert_eq!(VelocityController::fault(&cfg, &st), SLOT_FLAGS[slot]);
                    // The observer did not absorb the sample.
                    assert_eq!(st.z(), warm.z(), "slot {slot} x {x}");
                }
            }
        }
        // Several bad inputs at once: every flag is reported.
        let mut st = warm;
        let all = corrupt(
            corrupt(corrupt(nominal::<S>(), 0, false, f32::NAN), 1, true, 1e9),
            2,
            false,
            f32::INFINITY,
        );
        let _ = cfg.step(&mut st, &all);
        assert_eq!(
            st.fault(),
            InputFault::MEASURED_SPEED | InputFault::SPEED_REFERENCE | InputFault::ACCEL_REFERENCE
        );
    }
}

#[test]
fn smc_rejects_every_bad_input_f32() {
    smc_rejects_every_bad_input::<f32>();
}

#[cfg(feature = "fixed-point")]
#[test]
fn smc_rejects_every_bad_input_fixed() {
    smc_rejects_every_bad_input::<ndo_smc::I16F16>();
}

fn pi_rejects_bad_speeds_and_ignores_the_unused_accel<S: Scalar>() {
    let cfg = pid::<S>();
    let mut warm = PiState::with_integral(wheels_from([0.8, -0.4]));
    let _ = cfg.step(&mut warm, &nominal());
    for slot in 0..2 {
        for left in [false, true] {
            for x in bad_values(DEFAULT_LIMITS[slot]) {
                let mut st = warm;
                let rec = cfg.step(&mut st, &corrupt(nominal::<S>(), slot, left, x));
                assert_eq!(rec, safe(Wheels::splat(S::ZERO)), "slot {slot} x {x}");
                assert_eq!(st.fault(), SLOT_FLAGS[slot]);
                assert_eq!(VelocityController::fault(&cfg, &st), SLOT_FLAGS[slot]);
                assert_eq!(st.integral(), warm.integral(), "slot {slot} x {x}");
            }
        }
    }
    // PI never reads ẇ_d, so a bad one is not a reason to stop.
    let mut a = warm;
    let mut b = warm;
    let with_nan = cfg.step(&mut a, &corrupt(nominal::<S>(), 2, false, f32::NAN));
    let clean = cfg.step(&mut b, &nominal());
    assert_eq!(with_nan, clean);
    assert!(a.fault().is_empty());
}

#[test]
fn pi_rejects_bad_speeds_and_ignores_the_unused_accel_f32() {
    pi_rejects_bad_speeds_and_ignores_the_unused_accel::<f32>();
}

#[cfg(feature = "fixed-point")]
#[test]
fn pi_rejects_bad_speeds_and_ignores_the_unused_accel_fixed() {
    pi_rejects_bad_speeds_and_ignores_the_unused_accel::<ndo_smc::I16F16>();
}

#[test]
fn values_at_the_limit_are_accepted_and_just_beyond_are_not() {
    let limits = InputLimits {
        wheel_speed: 40.0,
        wheel_speed_ref: 30.0,
        wheel_accel_ref: 1000.0,
    };
    let cfg = smc_ndo::<f32>().with_input_limits(&limits).unwrap();
    assert_eq!(cfg.bounds().input_limits(), limits);
    let next_up = |x: f32| f32::from_bits(x.to_bits() + 1);
    for (slot, lim) in [(0, 40.0f32), (1, 30.0), (2, 1000.0)] {
        for sign in [1.0f32, -1.0] {
            let mut st = SmcState::new(&cfg, nominal::<f32>().w);
            let _ = cfg.step(&mut st, &corrupt(nominal(), slot, false, sign * lim));
            assert!(st.fault().is_empty(), "slot {slot} at {}", sign * lim);
            let _ = cfg.step(
                &mut st,
                &corrupt(nominal(), slot, false, sign * next_up(lim)),
            );
            assert_eq!(st.fault(), SLOT_FLAGS[slot], "slot {slot} beyond {lim}");
        }
    }
}

#[cfg(feature = "fixed-point")]
#[test]
fn fixed_point_limit_boundary_is_exact() {
    use ndo_smc::I16F16;
    let lsb = I16F16::from_bits(1);
    let limits = InputLimits {
        wheel_speed: 40.0,
        ..InputLimits::DEFAULT
    };
    let cfg = smc_ndo::<I16F16>().with_input_limits(&limits).unwrap();
    let at = I16F16::from_num(40);
    let mut input = nominal::<I16F16>();
    let mut st = SmcState::new(&cfg, input.w);
    for (x, flagged) in [
        (at, false),
        (at.add(lsb), true),
        (at.neg(), false),
        (at.neg().sub(lsb), true),
        (I16F16::MIN, true),
        (I16F16::MAX, true),
    ] {
        input.w.left = x;
        let _ = cfg.step(&mut st, &input);
        assert_eq!(!st.fault().is_empty(), flagged, "{x}");
    }
}

#[test]
fn the_safe_torque_respects_limits_that_exclude_zero() {
    let mut p = RobotParams::paper_figures();
    p.torque_min = Wheels::new(0.5, -3.0);
    p.torque_max = Wheels::new(3.0, -0.25);
    let m = NominalModel::new(&p).unwrap();
    let smc = SmcConfig::<f32>::new(&m, &ndo_smc::SmcGains::paper(), None, TS).unwrap();
    let pi = PiConfig::<f32>::new(&m, &PiGains { kp: 1.0, ki: 1.0 }, TS).unwrap();
    let bad = corrupt(nominal::<f32>(), 0, false, f32::NAN);
    let expect = Wheels::new(0.5, -0.25);
    assert_eq!(smc.bounds().safe_torque(), expect);
    assert_eq!(pi.bounds().safe_torque(), expect);
    let r = smc.step(&mut SmcState::new(&smc, nominal::<f32>().w), &bad);
    assert_eq!((r.torque, r.torque_unsat), (expect, expect));
    let r = pi.step(&mut PiState::new(), &bad);
    assert_eq!((r.torque, r.torque_unsat), (expect, expect));
}

#[test]
fn limit_errors_name_the_field() {
    let base = InputLimits::DEFAULT;
    let f32_cfg = |l: InputLimits| smc::<f32>().with_input_limits(&l).map(|_| ());
    assert_eq!(
        f32_cfg(InputLimits {
            wheel_speed: f32::NAN,
            ..base
        }),
        Err(LimitError::NonFinite(LimitField::WheelSpeed))
    );
    assert_eq!(
        f32_cfg(InputLimits {
            wheel_speed_ref: 0.0,
            ..base
        }),
        Err(LimitError::NonPositive(LimitField::WheelSpeedRef))
    );
    assert_eq!(
        f32_cfg(InputLimits {
            wheel_accel_ref: -1.0,
            ..base
        }),
        Err(LimitError::NonPositive(LimitField::WheelAccelRef))
    );
    // f32's signal range is ±10⁶: a limit must lie strictly inside it.
    assert_eq!(
        f32_cfg(InputLimits {
            wheel_speed: 1.0e6,
            ..base
        }),
        Err(LimitError::Unrepresentable(LimitField::WheelSpeed))
    );
    assert_eq!(
        pid::<f32>()
            .with_input_limits(&InputLimits {
                wheel_speed: f32::INFINITY,
                ..base
            })
            .map(|_| ()),
        Err(LimitError::NonFinite(LimitField::WheelSpeed))
    );
    let e = LimitError::NonPositive(LimitField::WheelSpeedRef);
    assert_eq!(
        e.to_string(),
        "input_limits.wheel_speed_ref: must be greater than zero"
    );
    assert_eq!(e.field(), LimitField::WheelSpeedRef);
}

#[cfg(feature = "fixed-point")]
#[test]
fn fixed_point_limits_must_leave_the_rails_outside() {
    use ndo_smc::I16F16;
    let base = InputLimits::DEFAULT;
    let fx = |l: InputLimits| smc::<I16F16>().with_input_limits(&l).map(|_| ());
    // 32767 fits below MAX = 32768 − 2⁻¹⁶; 32768 quantises to MAX itself, so a saturated
    // input (or a NaN, quantised to MIN) could pass it.
    assert_eq!(
        fx(InputLimits {
            wheel_speed: 32767.0,
            ..base
        }),
        Ok(())
    );
    for too_big in [32768.0, 40000.0] {
        assert_eq!(
            fx(InputLimits {
                wheel_speed: too_big,
                ..base
            }),
            Err(LimitError::Unrepresentable(LimitField::WheelSpeed))
        );
    }
    // Below the resolution 2⁻¹⁶: would round to a zero limit.
    assert_eq!(
        fx(InputLimits {
            wheel_accel_ref: 1.0e-6,
            ..base
        }),
        Err(LimitError::Unrepresentable(LimitField::WheelAccelRef))
    );
}

#[test]
fn fault_flags_print_and_combine() {
    assert_eq!(InputFault::NONE.to_string(), "none");
    let f = InputFault::MEASURED_SPEED | InputFault::POSE;
    assert_eq!(f.to_string(), "measured_speed|pose");
    assert!(f.contains(InputFault::POSE) && !f.contains(InputFault::REFERENCE_POSE));
    assert_eq!(InputFault::from_bits_truncate(f.bits()), f);
    assert_eq!(InputFault::from_bits_truncate(0xC0), InputFault::NONE);
    let mut g = InputFault::NONE;
    g |= InputFault::REFERENCE_SPEED;
    assert_eq!(g.bits(), 1 << 5);
}

/// Runs SMC-NDO on the plant against a constant disturbance for 1 s, then replaces the
/// measured speeds of samples `bad` (relative to the end of the settling) with NaN while
/// the plant receives whatever the controller outputs. Returns the records after settling.
fn glitch_run(
    cfg: &SmcConfig<f32>,
    bad: core::ops::Range<usize>,
    after: usize,
) -> Vec<(StepRecord<f32>, [f64; 2])> {
    let d = [-20.0, -12.0];
    let w_ref = [10.0, 9.0];
    let mut w = w_ref;
    let mut st = SmcState::new(cfg, wheels_from(w));
    let mut out = Vec::new();
    for k in 0..1000 + bad.end + after {
        let rel = k.wrapping_sub(1000);
        let measured = if k >= 1000 && bad.contains(&rel) {
            Wheels::splat(f32::NAN)
        } else {
            wheels_from(w)
        };
        let rec = cfg.step(
            &mut st,
            &VelocityInput {
                w: measured,
                w_ref: wheels_from(w_ref),
                w_ref_dot: Wheels::splat(0.0),
            },
        );
        if k >= 999 {
            out.push((rec, [w[0] - w_ref[0], w[1] - w_ref[1]]));
        }
        w = plant_step(w, wheels_f64(rec.torque), d, f64::from(TS));
    }
    out
}

#[test]
fn one_glitch_costs_at_most_one_period_of_torque() {
    // Settled, the torque is τ_ss ≈ −M_n·d (d = (−20, −12) rad/s²). One sample of zero
    // torque changes the speeds by T_s·M⁻¹·(0 − τ_ss) relative to holding τ_ss:
    // |Δw_i| ≤ T_s·Σ_j |M⁻¹_ij|·|τ_ss,j|. The controller then takes over from the held d̂
    // and the error decays; it must never exceed that one-period dip (plus the settled
    // error, < 1e-3) and must be back below 1e-3 rad/s within 0.2 s (5/λ).
    let cfg = smc_ndo::<f32>();
    let run = glitch_run(&cfg, 0..1, 300);
    let (before, _) = run[0];
    let tau = wheels_f64(before.torque);
    let minv = minv_closed_form();
    let dip = |i: usize| {
        f64::from(TS) * (minv[i][0].abs() * tau[0].abs() + minv[i][1].abs() * tau[1].abs())
    };
    assert!(dip(0) > 0.01, "the test needs a torque to lose: {tau:?}");
    let (glitch, _) = run[1];
    assert_eq!(glitch.torque, Wheels::splat(0.0));
    // Recovery: the first good step uses the held estimate exactly.
    let (recovery, _) = run[2];
    assert_eq!(recovery.d_hat, before.d_hat);
    for (k, (_, err)) in run.iter().enumerate().skip(2) {
        for i in 0..2 {
            assert!(
                err[i].abs() <= dip(i) + 1e-3,
                "k {k} wheel {i}: {err:?}, dip {}",
                dip(i)
            );
        }
    }
    let (_, last) = run[run.len() - 1];
    assert!(last[0].abs() < 1e-3 && last[1].abs() < 1e-3, "{last:?}");
}

#[test]
fn recovery_holds_the_estimate_instead_of_absorbing_the_gap() {
    // 30 samples lost. With z frozen and no hold, the first good step would see
    // d̂ = z + c·w_new, off by c·Δw (c ≈ 48.8 /s, Δw ≈ 30 ms · 20 rad/s² ≈ 0.6 rad/s:
    // ≈ 30 rad/s², a torque kick of several N m). With the hold, d̂ continues from the
    // last good value, which for a constant disturbance is still right.
    let cfg = smc_ndo::<f32>();
    let run = glitch_run(&cfg, 0..30, 400);
    let (before, _) = run[0];
    let (recovery, err_at_recovery) = run[31];
    assert_eq!(recovery.d_hat, before.d_hat);
    assert!(
        (f64::from(before.d_hat.right) + 20.0).abs() < 0.05,
        "{before:?}"
    );
    assert!(
        err_at_recovery[0].abs() > 0.3,
        "the gap must have moved the wheels: {err_at_recovery:?}"
    );
    // What the frozen-z estimate would have been at the recovery sample.
    let c = f64::from(cfg.observer().unwrap().c());
    let naive_error = c * err_at_recovery[0].abs();
    assert!(naive_error > 10.0, "{naive_error}");
    // The estimate stays near d all the way through the recovery (no absorbed gap).
    for (rec, _) in &run[31..] {
        assert!((f64::from(rec.d_hat.right) + 20.0).abs() < 2.0, "{rec:?}");
    }
    let (_, last) = run[run.len() - 1];
    assert!(last[0].abs() < 1e-3 && last[1].abs() < 1e-3, "{last:?}");
}

#[test]
fn retune_during_a_fault_keeps_the_held_estimate() {
    let a = smc_ndo::<f32>();
    let b = SmcConfig::<f32>::new(
        &model(),
        &ndo_smc::SmcGains::paper(),
        Some(&ndo_smc::ObserverGains {
            gain: 100.0,
            ..ndo_smc::ObserverGains::paper()
        }),
        TS,
    )
    .unwrap();
    let input = nominal::<f32>();
    let mut st = SmcState::with_estimate(&a, input.w, Wheels::new(5.0, -2.0));
    let good = a.step(&mut st, &input);
    let _ = a.step(&mut st, &corrupt(input, 0, false, f32::NAN));
    st.retune(&a, &b, Wheels::splat(f32::NAN));
    assert_eq!(st.fault(), InputFault::MEASURED_SPEED);
    let rec = b.step(&mut st, &input);
    assert_eq!(rec.d_hat, good.d_hat);
    assert!(st.fault().is_empty());
}

#[test]
fn outer_loop_commands_a_stop_on_any_bad_input() {
    let outer = OuterLoop::new(&model(), &KanayamaGains::paper()).unwrap();
    let w = Wheels::new(16.2f32, 15.8);
    let (good, f) = outer.step_flagged(&reference(), &pose(), w);
    assert!(f.is_empty() && good.w_ref.right > 10.0, "{good:?}");
    let l = PoseLimits::DEFAULT;
    type Case = (
        fn(&mut ReferenceState, &mut Pose, &mut Wheels<f32>, f32),
        f32,
        InputFault,
    );
    let cases: [Case; 9] = [
        (|_, p, _, x| p.x = x, l.position, InputFault::POSE),
        (|_, p, _, x| p.y = x, l.position, InputFault::POSE),
        (|_, p, _, x| p.theta = x, l.heading, InputFault::POSE),
        (
            |r, _, _, x| r.pose.x = x,
            l.position,
            InputFault::REFERENCE_POSE,
        ),
        (
            |r, _, _, x| r.pose.y = x,
            l.position,
            InputFault::REFERENCE_POSE,
        ),
        (
            |r, _, _, x| r.pose.theta = x,
            l.heading,
            InputFault::REFERENCE_POSE,
        ),
        (|r, _, _, x| r.v = x, l.speed, InputFault::REFERENCE_SPEED),
        (
            |r, _, _, x| r.omega = x,
            l.yaw_rate,
            InputFault::REFERENCE_SPEED,
        ),
        (
            |_, _, w, x| w.left = x,
            l.wheel_speed,
            InputFault::MEASURED_SPEED,
        ),
    ];
    for (set, limit, flag) in cases {
        // At the limit: accepted (the law runs; the output may be large but is finite).
        let (mut r, mut p, mut ww) = (reference(), pose(), w);
        set(&mut r, &mut p, &mut ww, limit);
        let (at, f) = outer.step_flagged(&r, &p, ww);
        assert!(f.is_empty(), "{flag} at the limit {limit}");
        assert!(at.w_ref.right.is_finite() && at.w_ref_dot.left.is_finite());
        for x in [
            f32::NAN,
            f32::INFINITY,
            -f32::INFINITY,
            limit * 1.001,
            -limit * 1.001,
        ] {
            let (mut r, mut p, mut ww) = (reference(), pose(), w);
            set(&mut r, &mut p, &mut ww, x);
            let (out, f) = outer.step_flagged(&r, &p, ww);
            assert_eq!(f, flag, "{x}");
            assert_eq!(outer.check(&r, &p, ww), flag);
            assert_eq!(out, WheelReference::default(), "{flag}: {x}");
            assert_eq!(outer.step(&r, &p, ww), out);
        }
    }
    // Recovery needs nothing: the outer loop is stateless, the next good call is exact.
    assert_eq!(outer.step(&reference(), &pose(), w), good);
}

#[test]
fn outer_loop_limits_are_configurable_and_validated() {
    let outer = OuterLoop::new(&model(), &KanayamaGains::paper()).unwrap();
    let tight = PoseLimits {
        position: 3.95,
        ..PoseLimits::DEFAULT
    };
    let t = outer.with_limits(&tight).unwrap();
    assert_eq!(t.limits(), tight);
    // Reference x = 3.9 passes, pose x = 3.91 passes, y = 2.6 passes; move x to 3.96.
    let (_, f) = t.step_flagged(
        &reference(),
        &Pose { x: 3.96, ..pose() },
        Wheels::splat(0.0),
    );
    assert_eq!(f, InputFault::POSE);
    let bad = |l: PoseLimits| outer.with_limits(&l).map(|_| ());
    let d = PoseLimits::DEFAULT;
    assert_eq!(
        bad(PoseLimits { heading: 0.0, ..d }),
        Err(LimitError::NonPositive(LimitField::Heading))
    );
    assert_eq!(
        bad(PoseLimits {
            speed: f32::NAN,
            ..d
        }),
        Err(LimitError::NonFinite(LimitField::Speed))
    );
    assert_eq!(
        bad(PoseLimits {
            yaw_rate: 2.0e6,
            ..d
        }),
        Err(LimitError::Unrepresentable(LimitField::YawRate))
    );
    assert_eq!(
        bad(PoseLimits {
            wheel_speed: -1.0,
            ..d
        }),
        Err(LimitError::NonPositive(LimitField::PoseWheelSpeed))
    );
    assert_eq!(
        bad(PoseLimits {
            position: f32::INFINITY,
            ..d
        }),
        Err(LimitError::NonFinite(LimitField::Position))
    );
}

#[cfg(feature = "fixed-point")]
mod same_rejections {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        // The same inputs are rejected in f32 and in I16F16 (inputs quantised with from_f32,
        // NaN → MIN, ±∞ → MAX/MIN), except within one quantisation step above the limit,
        // where rounding may land exactly on it.
        #[test]
        fn f32_and_fixed_reject_the_same_inputs(
            bits in proptest::collection::vec(any::<u32>(), 6),
            scale in prop_oneof![Just(1.0f32), Just(1.0e-28)],
        ) {
            use ndo_smc::I16F16;
            // Half the raw patterns scaled into the range where the limits bite.
            let v: Vec<f32> = bits.iter().map(|b| f32::from_bits(*b) * scale).collect();
            let near = |x: f32, lim: f32| (x.abs() - lim).abs() <= 1.0 / 65536.0;
            let limits = [500.0f32, 500.0, 20_000.0];
            if v.iter().enumerate().any(|(i, x)| near(*x, limits[i / 2])) {
                return Ok(());
            }
            let f = VelocityInput {
                w: Wheels::new(v[0], v[1]),
                w_ref: Wheels::new(v[2], v[3]),
                w_ref_dot: Wheels::new(v[4], v[5]),
            };
            let q = |w: Wheels<f32>| w.map(I16F16::from_f32);
            let x = VelocityInput { w: q(f.w), w_ref: q(f.w_ref), w_ref_dot: q(f.w_ref_dot) };
            let (cf, cx) = (smc_ndo::<f32>(), smc_ndo::<I16F16>());
            let mut sf = SmcState::new(&cf, Wheels::splat(0.0));
            let mut sx = SmcState::new(&cx, Wheels::splat(I16F16::ZERO));
            let _ = cf.step(&mut sf, &f);
            let _ = cx.step(&mut sx, &x);
            prop_assert_eq!(sf.fault(), sx.fault(), "{:?}", v);
        }
    }
}
