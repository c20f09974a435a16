use super::*;
use ndo_smc::Wheels;
use ndo_smc::{Field, KanayamaGains, ObserverGains, PiGains, RobotParams, SmcGains};

/// The scalars this build has laws for.
const SCALARS: &[ScalarKind] = if cfg!(feature = "fixed-point") {
    &[ScalarKind::F32, ScalarKind::I16F16]
} else {
    &[ScalarKind::F32]
};

fn header(velocity: VelocityKind, scalar: ScalarKind, probe: Probe) -> Header {
    Header {
        velocity,
        scalar,
        probe,
        robot: RobotParams::paper_figures(),
        outer: KanayamaGains::paper(),
        smc: SmcGains::paper(),
        observer: ObserverGains::paper(),
        pi: PiGains { kp: 0.5, ki: 2.0 },
        period_s: 1.0e-3,
        estimator: None,
    }
}

/// Runs `inputs` through the law of `h` on the host.
struct Collect<'a>(&'a [Input]);

impl Visit for Collect<'_> {
    type Out = ([u32; 2], std::vec::Vec<Output>);
    fn visit<S: WireScalar, C: VelocityController<S>>(self, mut law: Law<S, C>) -> Self::Out {
        let outs = self
            .0
            .iter()
            .map(|x| law.step(x, &mut Unmeasured))
            .collect();
        ([S::KIND as u32, 0], outs)
    }
}

extern crate std;

fn run(h: &Header, inputs: &[Input]) -> std::vec::Vec<Output> {
    build(h, Collect(inputs)).map(|r| r.1).unwrap_or_default()
}

fn close(a: f32, b: f32, tol: f32) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn smc_on_the_reference_needs_only_the_friction_torque() {
    let h = header(VelocityKind::Smc, ScalarKind::F32, Probe::Step);
    let out = run(&h, &[Input::on_reference()]);
    let o = out.first().copied().unwrap_or_default();
    let r = o.wheel_ref();
    // Zero pose error: w_d = T⁻¹·[v_r, ω_r] = (16.2, 15.8), ẇ_d ≈ 0.
    assert!(close(r.w_ref.right, 16.2, 1e-4), "{r:?}");
    assert!(close(r.w_ref.left, 15.8, 1e-4), "{r:?}");
    assert!(close(r.w_ref_dot.right, 0.0, 1e-3) && close(r.w_ref_dot.left, 0.0, 1e-3));
    assert!(close(r.v_d, 0.8, 1e-6) && close(r.omega_d, 0.4, 1e-5));
    // s ≈ 0, so τ = M_n·(ẇ_d − λ·s − K·sat(s/Φ)) + b_w·w ≈ b_w·w = 0.005·(16.2, 15.8)
    // = (0.081, 0.079) N m.
    let rec = o.record::<f32>();
    assert!(close(rec.torque.right, 0.081, 2e-3), "{rec:?}");
    assert!(close(rec.torque.left, 0.079, 2e-3), "{rec:?}");
    assert_eq!(rec.d_hat, Wheels::splat(0.0));
    assert_eq!(rec.saturated, Wheels::splat(false));
}

#[test]
fn the_observer_starts_with_a_zero_estimate() {
    for &scalar in SCALARS {
        let h = header(VelocityKind::SmcNdo, scalar, Probe::Step);
        let o = run(&h, &[Input::on_reference()]);
        let words = o.first().map(|o| o.0).unwrap_or_default();
        // d̂ words 15, 16: z₀ + c·w₀ = −c·w₀ + c·w₀ = 0 exactly, in both scalars.
        assert_eq!(words.get(15..17), Some(&[0, 0][..]), "{scalar:?}");
    }
}

#[test]
fn a_reference_one_metre_ahead_saturates_both_wheels_and_sets_both_flags() {
    let mut x = Input::on_reference();
    // 1 m straight ahead (the robot heads along +y): e_x = 1 m, e_y ≈ 0, so
    // v_d ≈ 0.8 + k_x·1 = 3.8 m/s, w_d ≈ 76 rad/s on both wheels, s ≈ −60 rad/s:
    // SMC asks M_n·(λ·60 + K) ≫ 3 N m, PI k_p·60 = 30 N m; both clamp at +3 N m.
    x.reference.pose.y += 1.0;
    for velocity in [VelocityKind::Pi, VelocityKind::Smc, VelocityKind::SmcNdo] {
        let h = header(velocity, ScalarKind::F32, Probe::Step);
        let o = run(&h, &[x]).first().copied().unwrap_or_default();
        assert!(close(o.wheel_ref().w_ref.right, 76.2, 1e-3), "{o:?}");
        assert_eq!(o.record::<f32>().torque, Wheels::splat(3.0), "{velocity:?}");
        assert_eq!(o.0.get(17), Some(&0b11), "{velocity:?}");
    }
}

#[test]
fn an_implausible_reference_gives_the_safe_torque_and_its_fault_bit() {
    let mut x = Input::on_reference();
    // 100 m ahead: w_d ≈ (0.8 + 300)/0.05 ≈ 6016 rad/s, beyond the core's default
    // 500 rad/s plausible reference: zero torque and the speed-reference fault.
    x.reference.pose.y += 100.0;
    for velocity in [VelocityKind::Pi, VelocityKind::Smc, VelocityKind::SmcNdo] {
        for &scalar in SCALARS {
            let h = header(velocity, scalar, Probe::Step);
            let o = run(&h, &[x]).first().copied().unwrap_or_default();
            assert_eq!(o.0.get(9..11), Some(&[0, 0][..]), "{velocity:?} {scalar:?}");
            assert_eq!(
                o.fault_bits(),
                ndo_smc::InputFault::SPEED_REFERENCE.bits(),
                "{velocity:?} {scalar:?}"
            );
        }
    }
}

#[test]
fn the_probe_placement_does_not_change_any_bit() {
    // A short, varied input sequence: the wheels spin up towards the reference.
    let inputs: std::vec::Vec<Input> = (0..50u8)
        .map(|k| {
            let mut x = Input::on_reference();
            let f = f32::from(k) / 50.0;
            x.w = Wheels::new(16.2 * f, 15.8 * f * f);
            x.pose.theta += 0.01 * f;
            x
        })
        .collect();
    for velocity in [VelocityKind::Pi, VelocityKind::Smc, VelocityKind::SmcNdo] {
        for &scalar in SCALARS {
            let step = run(&header(velocity, scalar, Probe::Step), &inputs);
            assert_eq!(step.len(), inputs.len());
            for probe in [Probe::Velocity, Probe::Outer] {
                let other = run(&header(velocity, scalar, probe), &inputs);
                assert_eq!(step, other, "{velocity:?} {scalar:?} {probe:?}");
            }
        }
    }
}

#[cfg(feature = "fixed-point")]
#[test]
fn fixed_point_differs_from_f32_only_by_quantisation() {
    let inputs = [Input::on_reference(); 3];
    let f = run(
        &header(VelocityKind::SmcNdo, ScalarKind::F32, Probe::Step),
        &inputs,
    );
    let q = run(
        &header(VelocityKind::SmcNdo, ScalarKind::I16F16, Probe::Step),
        &inputs,
    );
    for (a, b) in f.iter().zip(&q) {
        // Same outer loop, bit for bit; the torques agree to a few Q16.16 steps.
        assert_eq!(a.0.get(..9), b.0.get(..9));
        let (ta, tb) = (a.record::<f32>().torque, b.record::<I16F16>().torque);
        assert!(close(ta.right, tb.right.to_num(), 1e-3), "{ta:?} {tb:?}");
        assert!(close(ta.left, tb.left.to_num(), 1e-3), "{ta:?} {tb:?}");
    }
}

#[test]
fn bad_parameters_are_the_cores_named_errors() {
    let mut h = header(VelocityKind::SmcNdo, ScalarKind::F32, Probe::Step);
    h.robot.mass = -1.0;
    assert_eq!(
        build(&h, Collect(&[])).err(),
        Some(BuildError::Config(ConfigError::NonPositive(Field::Mass)))
    );
    let mut h = header(
        VelocityKind::SmcNdo,
        *SCALARS.last().unwrap_or(&ScalarKind::F32),
        Probe::Step,
    );
    h.observer.gain = f32::NAN;
    assert_eq!(
        build(&h, Collect(&[])).err(),
        Some(BuildError::Config(ConfigError::NonFinite(
            Field::ObserverGain
        )))
    );
    let mut h = header(VelocityKind::Pi, ScalarKind::F32, Probe::Step);
    h.pi.ki = -1.0;
    assert_eq!(
        build(&h, Collect(&[])).err(),
        Some(BuildError::Config(ConfigError::Negative(Field::Ki)))
    );
}

#[cfg(not(feature = "fixed-point"))]
#[test]
fn a_q16_16_header_is_refused_without_the_feature() {
    let h = header(VelocityKind::SmcNdo, ScalarKind::I16F16, Probe::Step);
    assert_eq!(
        build(&h, Collect(&[])).err(),
        Some(BuildError::NotBuilt(ScalarKind::I16F16))
    );
}

/// With an estimator the law reads the speed from the counts (the input's speeds are
/// ignored) and the record carries the estimate; without one the counts are ignored.
#[test]
fn a_law_with_an_estimator_reads_the_counts_and_reports_its_estimate() {
    use ndo_smc::{EstimatorKind, EstimatorParams, NominalModel, SpeedEstimator};
    let params = EstimatorParams {
        kind: EstimatorKind::Difference,
        bandwidth: 0.0,
        counts_per_rev: 4096,
        timer_hz: ndo_smc::DEFAULT_TIMER_HZ,
    };
    let mut h = header(VelocityKind::SmcNdo, ScalarKind::F32, Probe::Step);
    // 43 counts per period at 4096 counts/rev and 1 kHz: 65.96 rad/s, far from the
    // input's 16.2 rad/s.
    let inputs: std::vec::Vec<Input> = (0..3u32)
        .map(|k| Input {
            counts: Wheels::new((u32::MAX - 40).wrapping_add(43 * k), 43 * k),
            ..Input::on_reference()
        })
        .collect();
    let plain = run(&h, &inputs);
    h.estimator = Some(params);
    let read = run(&h, &inputs);
    // A failed build gives no outputs (and NaN here), which the asserts below catch.
    assert_eq!((plain.len(), read.len()), (3, 3));
    let count_speed = NominalModel::new(&RobotParams::paper_figures())
        .and_then(|m| SpeedEstimator::<f32>::new(&m, &params, 1.0e-3))
        .map_or(f32::NAN, |e| e.count_speed());
    assert!(close(count_speed * 43.0, 65.96, 0.01), "{count_speed}");
    for (k, (p, r)) in plain.iter().zip(&read).enumerate() {
        assert_eq!(
            p.w_hat::<f32>(),
            Wheels::splat(0.0),
            "no estimator: no estimate"
        );
        // The first reading seeds the estimator (no movement yet).
        let want = if k == 0 { 0.0 } else { count_speed * 43.0 };
        assert_eq!(r.w_hat::<f32>(), Wheels::splat(want), "step {k}");
        // The input's speeds give s ≈ 0 on the reference; the counts' 66 rad/s a large s.
        assert!(p.record::<f32>().s.right.abs() < 1.0, "step {k}: {p:?}");
        if k > 0 {
            assert!(
                r.record::<f32>().s.right > p.record::<f32>().s.right + 40.0,
                "step {k}: {r:?}"
            );
        }
    }
}
