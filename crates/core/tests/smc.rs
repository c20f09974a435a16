//! Sliding-mode law: hand-computed steps, limits, finiteness, errors, bumpless retune.

mod common;

use common::*;
use ndo_smc::{
    ConfigError, Field, NominalModel, ObserverGains, RobotParams, SmcConfig, SmcGains, SmcState,
    StepRecord, SwitchingLaw, VelocityController, VelocityInput, Wheels,
};
use proptest::prelude::*;

fn close(a: Wheels<f32>, e: [f64; 2], tol: f64) -> bool {
    (f64::from(a.right) - e[0]).abs() < tol && (f64::from(a.left) - e[1]).abs() < tol
}

#[test]
fn unsaturated_step_by_hand() {
    // w = (10, 10), w_d = (10.01, 10), ẇ_d = (0.5, 0.2), no observer.
    // s = (−0.01, 0); sat(s/Φ) = (−0.1, 0); λs = (−0.25, 0); K·sat = (−1.2, 0);
    // a = ẇ_d − λs − K sat = (1.95, 0.2);
    // M a = (0.286875·1.95 − 0.260625·0.2, −0.260625·1.95 + 0.286875·0.2) = (0.50728125, −0.45084375);
    // τ = M a + b_w w = (0.55728125, −0.40084375), inside ±3.
    let cfg = smc::<f32>();
    let input = VelocityInput {
        w: Wheels::new(10.0, 10.0),
        w_ref: Wheels::new(10.01, 10.0),
        w_ref_dot: Wheels::new(0.5, 0.2),
    };
    let rec = cfg.step(&mut SmcState::new(&cfg, input.w), &input);
    assert!(close(rec.s, [-0.01, 0.0], 1e-6), "{rec:?}");
    assert!(
        close(rec.torque, [0.557_281_25, -0.400_843_75], 2e-5),
        "{rec:?}"
    );
    assert_eq!(rec.torque, rec.torque_unsat);
    assert_eq!(rec.saturated, Wheels::new(false, false));
    assert_eq!(rec.d_hat, Wheels::splat(0.0));
}

#[test]
fn observer_estimate_enters_the_law() {
    // Same input, SMC-NDO warm-started with d̂ = (2, −1):
    // a = (1.95 − 2, 0.2 + 1) = (−0.05, 1.2);
    // M a = (−0.01434375 − 0.31275, 0.01303125 + 0.34425) = (−0.32709375, 0.35728125);
    // τ = (−0.27709375, 0.40728125).
    let cfg = smc_ndo::<f32>();
    let input = VelocityInput {
        w: Wheels::new(10.0, 10.0),
        w_ref: Wheels::new(10.01, 10.0),
        w_ref_dot: Wheels::new(0.5, 0.2),
    };
    let mut st = SmcState::with_estimate(&cfg, input.w, Wheels::new(2.0, -1.0));
    let rec = cfg.step(&mut st, &input);
    assert!(close(rec.d_hat, [2.0, -1.0], 1e-4), "{rec:?}");
    assert!(
        close(rec.torque, [-0.277_093_75, 0.407_281_25], 1e-4),
        "{rec:?}"
    );
}

#[test]
fn saturated_step_by_hand() {
    // w = (10, 10), w_d = (10.05, 9.9), ẇ_d = (1, −1): s = (−0.05, 0.1), sat = (−0.5, 1);
    // a = (1 + 1.25 + 6, −1 − 2.5 − 12) = (8.25, −15.5);
    // M a = (2.36671875 + 4.0396875, −2.15015625 − 4.4465625) = (6.40640625, −6.59671875);
    // τ_unsat = (6.45640625, −6.54671875) → τ = (3, −3), both saturated.
    let cfg = smc::<f32>();
    let input = VelocityInput {
        w: Wheels::new(10.0, 10.0),
        w_ref: Wheels::new(10.05, 9.9),
        w_ref_dot: Wheels::new(1.0, -1.0),
    };
    let rec = cfg.step(&mut SmcState::new(&cfg, input.w), &input);
    assert!(
        close(rec.torque_unsat, [6.456_406_25, -6.546_718_75], 1e-4),
        "{rec:?}"
    );
    assert_eq!(rec.torque, Wheels::new(3.0, -3.0));
    assert_eq!(rec.saturated, Wheels::new(true, true));
}

#[test]
fn sign_law_uses_the_full_switching_gain() {
    // s = (−0.01, 0): sgn = (−1, 0), so K·sgn = (−12, 0) instead of (−1.2, 0):
    // a = (0.5 + 0.25 + 12, 0.2) = (12.75, 0.2);
    // τ = (0.286875·12.75 − 0.260625·0.2 + 0.05, −0.260625·12.75 + 0.286875·0.2 + 0.05)
    //   = (3.6576563 − 0.052125 + 0.05, −3.3229688 + 0.057375 + 0.05) = (3.6555313, −3.2155938).
    let gains = SmcGains {
        law: SwitchingLaw::Sign,
        ..SmcGains::paper()
    };
    let cfg = SmcConfig::<f32>::new(&model(), &gains, None, TS).unwrap();
    let input = VelocityInput {
        w: Wheels::new(10.0, 10.0),
        w_ref: Wheels::new(10.01, 10.0),
        w_ref_dot: Wheels::new(0.5, 0.2),
    };
    let rec = cfg.step(&mut SmcState::new(&cfg, input.w), &input);
    assert!(
        close(rec.torque_unsat, [3.655_531_25, -3.215_593_75], 1e-4),
        "{rec:?}"
    );
}

#[test]
fn smc_errors_name_the_field() {
    let new = |g: SmcGains, o: Option<ObserverGains>, ts| {
        SmcConfig::<f32>::new(&model(), &g, o.as_ref(), ts).map(|_| ())
    };
    let p = SmcGains::paper();
    use ConfigError::*;
    assert_eq!(
        new(
            SmcGains {
                lambda: f32::NAN,
                ..p
            },
            None,
            TS
        ),
        Err(NonFinite(Field::Lambda))
    );
    assert_eq!(
        new(SmcGains { lambda: -1.0, ..p }, None, TS),
        Err(Negative(Field::Lambda))
    );
    assert_eq!(
        new(
            SmcGains {
                switching_gain: -1.0,
                ..p
            },
            None,
            TS
        ),
        Err(Negative(Field::SwitchingGain))
    );
    assert_eq!(
        new(
            SmcGains {
                boundary_layer: 0.0,
                ..p
            },
            None,
            TS
        ),
        Err(NonPositive(Field::BoundaryLayer))
    );
    assert_eq!(
        new(
            SmcGains {
                boundary_layer: -0.1,
                ..p
            },
            None,
            TS
        ),
        Err(NonPositive(Field::BoundaryLayer))
    );
    assert_eq!(new(p, None, 0.0), Err(NonPositive(Field::Period)));
    assert_eq!(new(p, None, f32::NAN), Err(NonFinite(Field::Period)));
    let bad_obs = ObserverGains {
        gain: -5.0,
        ..ObserverGains::paper()
    };
    assert_eq!(
        new(p, Some(bad_obs), TS),
        Err(NonPositive(Field::ObserverGain))
    );
    // Zero gains are valid (λ = 0: pure switching; K = 0: linear only).
    assert_eq!(
        new(
            SmcGains {
                lambda: 0.0,
                switching_gain: 0.0,
                ..p
            },
            None,
            TS
        ),
        Ok(())
    );
}

#[cfg(feature = "fixed-point")]
#[test]
fn fixed_point_range_limits_are_reported() {
    use ndo_smc::I16F16;
    let new = |g: SmcGains| SmcConfig::<I16F16>::new(&model(), &g, None, TS).map(|_| ());
    let p = SmcGains::paper();
    // 1/Φ = 10⁵ exceeds I16F16's 32768; f32 takes it.
    let narrow = SmcGains {
        boundary_layer: 1.0e-5,
        ..p
    };
    assert!(matches!(
        new(narrow),
        Err(ConfigError::Unrepresentable(u)) if u.field == Field::BoundaryLayer
    ));
    assert!(SmcConfig::<f32>::new(&model(), &narrow, None, TS).is_ok());
    // λ at the range end: 32767 fits, 32768 does not (MAX = 32768 − 2⁻¹⁶).
    assert_eq!(
        new(SmcGains {
            lambda: 32767.0,
            ..p
        }),
        Ok(())
    );
    assert!(matches!(
        new(SmcGains {
            lambda: 32768.0,
            ..p
        }),
        Err(ConfigError::Unrepresentable(u)) if u.field == Field::Lambda
    ));
    // b_w = 10⁻⁶ is below the resolution 2⁻¹⁶ ≈ 1.5·10⁻⁵: rejected rather than silently zeroed.
    let mut rp = RobotParams::paper_figures();
    rp.viscous_friction = 1.0e-6;
    let m = NominalModel::new(&rp).unwrap();
    assert!(matches!(
        SmcConfig::<I16F16>::new(&m, &p, None, TS).map(|_| ()),
        Err(ConfigError::Unrepresentable(u)) if u.field == Field::ViscousFriction
    ));
}

fn asymmetric_model() -> NominalModel {
    let mut p = RobotParams::paper_figures();
    p.torque_min = Wheels::new(-1.0, -3.0);
    p.torque_max = Wheels::new(2.5, 0.5);
    NominalModel::new(&p).unwrap()
}

fn within_limits(rec: &StepRecord<f32>, lo: Wheels<f32>, hi: Wheels<f32>) -> bool {
    rec.torque.right >= lo.right
        && rec.torque.right <= hi.right
        && rec.torque.left >= lo.left
        && rec.torque.left <= hi.left
}

fn all_finite(rec: &StepRecord<f32>) -> bool {
    [rec.torque, rec.torque_unsat, rec.s, rec.d_hat]
        .iter()
        .all(|w| w.right.is_finite() && w.left.is_finite())
}

fn any_f32() -> impl Strategy<Value = f32> + Clone {
    prop_oneof![
        4 => -100.0f32..100.0,
        1 => proptest::num::f32::ANY,
    ]
}

fn wheels(s: impl Strategy<Value = f32> + Clone) -> impl Strategy<Value = Wheels<f32>> + Clone {
    (s.clone(), s).prop_map(|(r, l)| Wheels::new(r, l))
}

proptest! {
    #[test]
    fn torque_never_exceeds_its_limits_and_outputs_stay_finite(
        steps in proptest::collection::vec((wheels(any_f32()), wheels(any_f32()), wheels(any_f32())), 1..50),
        observer in any::<bool>(),
        sign in any::<bool>(),
    ) {
        let model = asymmetric_model();
        let gains = SmcGains {
            law: if sign { SwitchingLaw::Sign } else { SwitchingLaw::BoundaryLayer },
            ..SmcGains::paper()
        };
        let obs = ObserverGains::paper();
        let cfg = SmcConfig::<f32>::new(&model, &gains, observer.then_some(&obs), TS).unwrap();
        let (lo, hi) = (model.params().torque_min, model.params().torque_max);
        let mut st = cfg.new_state(steps[0].0);
        for (w, w_ref, w_ref_dot) in steps {
            let rec = cfg.step(&mut st, &VelocityInput { w, w_ref, w_ref_dot });
            prop_assert!(within_limits(&rec, lo, hi), "{rec:?}");
            prop_assert!(all_finite(&rec), "{rec:?}");
            prop_assert!(st.z().right.is_finite() && st.z().left.is_finite());
        }
    }
}

/// Runs SMC-NDO on the plant with a constant disturbance until the estimate has settled.
fn settled(
    cfg: &SmcConfig<f32>,
    d: [f64; 2],
    w_ref: [f64; 2],
) -> (SmcState<f32>, [f64; 2], StepRecord<f32>) {
    let mut w = w_ref;
    let mut st = SmcState::new(cfg, wheels_from(w));
    let mut last = StepRecord::default();
    for _ in 0..1000 {
        let input = VelocityInput {
            w: wheels_from(w),
            w_ref: wheels_from(w_ref),
            w_ref_dot: Wheels::splat(0.0),
        };
        last = cfg.step(&mut st, &input);
        w = plant_step(w, wheels_f64(last.torque), d, f64::from(TS));
    }
    (st, w, last)
}

#[test]
fn retuning_the_law_keeps_the_estimate_bumpless() {
    let d = [20.0, 15.0];
    let w_ref = [15.0, 14.0];
    let a = smc_ndo::<f32>();
    let (mut st, w, last) = settled(&a, d, w_ref);
    assert!(
        (f64::from(last.d_hat.right) - d[0]).abs() < 0.05,
        "{last:?}"
    );
    let b_gains = SmcGains {
        lambda: 40.0,
        switching_gain: 6.0,
        boundary_layer: 0.2,
        law: SwitchingLaw::BoundaryLayer,
    };
    let b = SmcConfig::<f32>::new(&model(), &b_gains, Some(&ObserverGains::paper()), TS).unwrap();
    let input = VelocityInput {
        w: wheels_from(w),
        w_ref: wheels_from(w_ref),
        w_ref_dot: Wheels::splat(0.0),
    };
    let fresh = b.step(&mut SmcState::new(&b, input.w), &input);
    let swapped = b.step(&mut st, &input);
    // The kept state carries d̂ across the swap; a fresh state would drop it to 0 and
    // the torque would jump by ≈ M_n·d (M_n·d = (1.83, −0.91) N m here; the compensation stays within ±3 N m).
    assert!(
        (f64::from(swapped.d_hat.right) - d[0]).abs() < 0.05,
        "{swapped:?}"
    );
    assert!(
        (swapped.torque.right - last.torque.right).abs() < 0.01,
        "{swapped:?} vs {last:?}"
    );
    assert!(
        (swapped.torque.left - last.torque.left).abs() < 0.01,
        "{swapped:?} vs {last:?}"
    );
    assert!(
        (fresh.torque.right - last.torque.right).abs() > 1.0,
        "{fresh:?}"
    );
}

#[test]
fn retuning_the_observer_gain_needs_the_retune_helper() {
    let d = [20.0, 15.0];
    let w_ref = [15.0, 14.0];
    let a = smc_ndo::<f32>();
    let (st, w, last) = settled(&a, d, w_ref);
    let b = SmcConfig::<f32>::new(
        &model(),
        &SmcGains::paper(),
        Some(&ObserverGains {
            gain: 100.0,
            ..ObserverGains::paper()
        }),
        TS,
    )
    .unwrap();
    let input = VelocityInput {
        w: wheels_from(w),
        w_ref: wheels_from(w_ref),
        w_ref_dot: Wheels::splat(0.0),
    };
    // Swapping alone shifts d̂ by (c_b − c_a)·w ≈ (95.2 − 48.8)·15 ≈ 700 rad/s².
    let mut plain = st;
    let jumped = b.step(&mut plain, &input);
    assert!(
        (f64::from(jumped.d_hat.right) - d[0]).abs() > 100.0,
        "{jumped:?}"
    );
    // `retune` re-bases z so that d̂ is continuous.
    let mut rebased = st;
    rebased.retune(&a, &b, input.w);
    let smooth = b.step(&mut rebased, &input);
    assert!(
        (f64::from(smooth.d_hat.right) - d[0]).abs() < 0.05,
        "{smooth:?}"
    );
    assert!((smooth.torque.right - last.torque.right).abs() < 0.01);
}
