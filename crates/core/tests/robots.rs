//! Every plausible robot builds in f32, and in Q16.16 exactly when its coefficients fit;
//! when they do not, the error says which coefficient, its value, the range and what to do.

use ndo_smc::{
    ConfigError, Field, NominalModel, ObserverGains, PiConfig, PiGains, RobotParams, SmcConfig,
    SmcGains, Wheels,
};
use proptest::prelude::*;

const TS: f32 = 1.0e-3;

/// The paper's wheel inertia and friction, its torque limits.
fn robot(mass: f32, yaw_inertia: f32, wheel_radius: f32, track_width: f32) -> RobotParams {
    RobotParams {
        mass,
        yaw_inertia,
        wheel_radius,
        track_width,
        ..RobotParams::paper_figures()
    }
}

fn builds<S: ndo_smc::Scalar>(p: &RobotParams, observer: bool) -> Result<(), ConfigError> {
    let model = NominalModel::new(p)?;
    let o = ObserverGains::paper();
    SmcConfig::<S>::new(&model, &SmcGains::paper(), observer.then_some(&o), TS).map(|_| ())
}

#[test]
fn a_forty_kilogram_robot_with_m_b_squared_equal_to_four_i_builds_in_q16() {
    // m·(r/2)² = I·(r/b)² on paper (0.064 kg m²): M_n's off-diagonal is a residue of the
    // f32 rounding of the parameters, not a coefficient.
    let p = robot(40.0, 1.6, 0.08, 0.4);
    let model = NominalModel::new(&p).unwrap();
    let [[d, off], _] = model.inertia_inv_f64();
    assert!(
        off != 0.0 && off.abs() < 1.0e-6 * d,
        "residue {off:e} of {d:e}"
    );
    for observer in [false, true] {
        assert_eq!(builds::<f32>(&p, observer), Ok(()));
        assert_eq!(builds::<ndo_smc::I16F16>(&p, observer), Ok(()));
    }
}

#[test]
fn a_real_off_diagonal_below_the_resolution_is_refused_with_its_value() {
    // I a little above m·b²/4: M_n's off-diagonal is ≈ −4·10⁻⁷ kg m², far above the
    // parameters' rounding (≈ 10⁻⁹) and below Q16.16's 2⁻¹⁷. Rounding it to zero is not
    // the builder's call.
    let p = robot(40.0, 1.600_01, 0.08, 0.4);
    let model = NominalModel::new(&p).unwrap();
    let [[_, off], _] = model.inertia_f64();
    let err = builds::<ndo_smc::I16F16>(&p, true).unwrap_err();
    let ConfigError::Unrepresentable(u) = err else {
        panic!("{err:?}")
    };
    assert_eq!(u.field, Field::Inertia);
    assert_eq!(u.value, off);
    assert!(!u.out_of_range());
    assert_eq!(u.resolution, 1.0 / 65_536.0);
    let text = err.detailed().to_string();
    for part in [
        "inertia (derived M_n)",
        "below the resolution",
        "1.52587890625e-5",
        "use the f32 controller",
    ] {
        assert!(text.contains(part), "{text:?} lacks {part:?}");
    }
    assert_eq!(builds::<f32>(&p, true), Ok(()));
}

#[test]
fn a_coefficient_beyond_the_range_is_refused_with_the_range() {
    // A 0.2 kg toy on 1 cm wheels with no wheel inertia: M_n⁻¹ ≈ 3·10⁵ > 32 768.
    let p = RobotParams {
        wheel_inertia: 0.0,
        ..robot(0.2, 1.0e-4, 0.01, 0.1)
    };
    let err = builds::<ndo_smc::I16F16>(&p, true).unwrap_err();
    let ConfigError::Unrepresentable(u) = err else {
        panic!("{err:?}")
    };
    assert_eq!(u.field, Field::InertiaInverse);
    assert!(u.out_of_range() && u.value > 32_768.0);
    assert_eq!((u.min, u.max), (-32_768.0, 32_768.0 - 1.0 / 65_536.0));
    // The plain text (what a target links) says what to do without the numbers.
    assert!(err.to_string().contains("use the f32 controller"), "{err}");
    assert!(!err.to_string().contains("e4"), "{err}");
    let text = err.detailed().to_string();
    assert!(
        text.contains("outside the range") && text.contains("[-3.2768e4, 3.276799998474121e4]"),
        "{text}"
    );
    assert_eq!(builds::<f32>(&p, true), Ok(()));
}

/// Whether a Q16.16 coefficient of exact value `x` is accepted: zero, or rounding to a
/// non-zero value within the range.
fn q16_holds(x: f64) -> bool {
    x == 0.0 || (x.abs() > 1.0 / 131_072.0 && (-32_768.0..=32_768.0 - 1.0 / 65_536.0).contains(&x))
}

/// A 2×2 symmetric [[d, o], [o, d]] with o set to zero when it is within 4 ε_f32 of d
/// (the rounding of the f32 parameters, the builder's rule).
fn snapped(d: f64, o: f64) -> (f64, f64) {
    let o = if o.abs() <= 4.0 * f64::from(f32::EPSILON) * d.abs().max(o.abs()) {
        0.0
    } else {
        o
    };
    (d, o)
}

/// Independently of the crate (closed forms in f64): (does the SMC fit Q16.16, does the
/// observer as well).
fn fits_q16(p: &RobotParams) -> (bool, bool) {
    let (m, i, r, b) = (
        f64::from(p.mass),
        f64::from(p.yaw_inertia),
        f64::from(p.wheel_radius),
        f64::from(p.track_width),
    );
    let (forward, turning) = (m * r * r / 4.0, i * r * r / (b * b));
    let (d, o) = snapped(
        forward + turning + f64::from(p.wheel_inertia),
        forward - turning,
    );
    let det = d * d - o * o;
    let (di, oi) = snapped(d / det, -o / det);
    let common = q16_holds(f64::from(p.viscous_friction))
        && [p.torque_min, p.torque_max]
            .iter()
            .all(|t: &Wheels<f32>| q16_holds(t.right.into()) && q16_holds(t.left.into()));
    let smc = common && q16_holds(d) && q16_holds(o);
    (smc, smc && q16_holds(di) && q16_holds(oi))
}

/// Realistic robots: mass 2–200 kg, wheels 0.03–0.3 m, track 0.1–1 m, yaw inertia
/// between a uniform rod (m·b²/12) and all mass at the wheels (m·b²/2); one in four
/// exactly at m·b² = 4·I as written in decimal, and one in four within 10⁻⁷–10⁻³
/// (relative) of it, where M_n's off-diagonal straddles Q16.16's resolution. Wheel
/// inertia and friction are the paper's scaled with m·r² (resp. m), times 0.1–3.
fn realistic() -> impl Strategy<Value = RobotParams> {
    (
        2.0f64..200.0,
        0.03f64..0.3,
        0.1f64..1.0,
        1.0f64 / 12.0..0.5,
        0u8..4,
        -7.0f64..-3.0,
        0.1f64..3.0,
        0.1f64..3.0,
    )
        .prop_map(|(m, r, b, shape, mode, offset, wi, fr)| {
            // Three significant digits, as a data sheet would give them.
            let round3 = |x: f64| {
                let scale = libm::pow(10.0, libm::floor(libm::log10(x)) - 2.0);
                libm::round(x / scale) * scale
            };
            let (m, r, b) = (round3(m), round3(r), round3(b));
            let yaw = match mode {
                0 => m * b * b / 4.0,
                1 => m * b * b / 4.0 * (1.0 + libm::pow(10.0, offset)),
                _ => round3(m * b * b * shape),
            };
            let scale_inertia = (m / 15.0) * (r / 0.05) * (r / 0.05);
            #[allow(clippy::cast_possible_truncation)]
            RobotParams {
                mass: m as f32,
                yaw_inertia: yaw as f32,
                wheel_radius: r as f32,
                track_width: b as f32,
                wheel_inertia: (0.0075 * scale_inertia * wi) as f32,
                viscous_friction: (0.005 * (m / 15.0) * fr) as f32,
                torque_min: Wheels::new(-3.0, -3.0),
                torque_max: Wheels::new(3.0, 3.0),
            }
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4_000))]
    #[test]
    fn every_realistic_robot_builds_in_f32_and_in_q16_exactly_when_it_fits(p in realistic()) {
        let model = NominalModel::new(&p);
        prop_assert!(model.is_ok(), "{p:?}: {model:?}");
        let model = model.unwrap();
        prop_assert_eq!(builds::<f32>(&p, false), Ok(()));
        prop_assert_eq!(builds::<f32>(&p, true), Ok(()));
        let pi = PiGains { kp: 0.5, ki: 5.0 };
        prop_assert!(PiConfig::<f32>::new(&model, &pi, TS).is_ok());
        prop_assert!(PiConfig::<ndo_smc::I16F16>::new(&model, &pi, TS).is_ok());

        let (smc, ndo) = fits_q16(&p);
        for (observer, expected) in [(false, smc), (true, ndo)] {
            let got = builds::<ndo_smc::I16F16>(&p, observer);
            prop_assert_eq!(got.is_ok(), expected, "{:?} observer {}: {:?}", p, observer, got);
            if let Err(e) = got {
                prop_assert!(matches!(e, ConfigError::Unrepresentable(_)), "{e}");
            }
        }
    }
}
