//! Nominal model: hand-derived matrices, inverses, builder errors per field.

mod common;

use common::*;
use ndo_smc::{ConfigError, Field, NominalModel, RobotParams, Wheels};
use proptest::prelude::*;

#[test]
fn paper_figures_inertia_matches_closed_form() {
    let m = model();
    let expected = [[M_DIAG, M_OFF], [M_OFF, M_DIAG]];
    let got = m.inertia_f64();
    for i in 0..2 {
        for j in 0..2 {
            // Parameters are f32 (0.27f32 = 0.27000001…): input rounding ≈ 1e-8 here.
            assert!(
                (got[i][j] - expected[i][j]).abs() < 1e-7,
                "M[{i}][{j}] = {}",
                got[i][j]
            );
        }
    }
    // det = 0.286875² − 0.260625² = 0.5475·0.02625 = 0.014371875; M⁻¹ row sum = 1/(a+o) = 1/0.02625.
    let inv = m.inertia_inv_f64();
    // (1/0.02625 = 38.095…, and the f32 inputs perturb a+o by ~1e-8, i.e. 4e-7 relative.)
    assert!((inv[0][0] + inv[0][1] - 1.0 / 0.02625).abs() < 1e-4);
    assert!((inv[0][0] - 0.286875 / 0.014371875).abs() < 1e-4);
    // T = [[0.025, 0.025], [1, −1]], T⁻¹ = [[1/r, b/(2r)], [1/r, −b/(2r)]] = [[20, 0.5], [20, −0.5]].
    assert_eq!(m.wheel_map(), [[0.025, 0.025], [1.0, -1.0]]);
    let ti = m.wheel_map_inv();
    for (g, e) in ti.iter().flatten().zip([20.0, 0.5, 20.0, -0.5]) {
        assert!((g - e).abs() < 1e-5, "{g} vs {e}");
    }
}

#[test]
fn paper_table_inertia_matches_closed_form() {
    // r = 0.03: m(r/2)² = 15·0.000225 = 0.003375; I(r/b)² = 0.27·0.36 = 0.0972.
    let m = NominalModel::new(&RobotParams::paper_table())
        .unwrap()
        .inertia_f64();
    assert!((m[0][0] - (0.003375 + 0.0972 + 0.0075)).abs() < 1e-7);
    assert!((m[0][1] - (0.003375 - 0.0972)).abs() < 1e-7);
    assert!((m[1][0] - m[0][1]).abs() < 1e-15);
}

fn rejected(edit: impl FnOnce(&mut RobotParams)) -> ConfigError {
    let mut p = RobotParams::paper_figures();
    edit(&mut p);
    NominalModel::new(&p).unwrap_err()
}

#[test]
fn builder_errors_name_the_field() {
    use ConfigError::*;
    assert_eq!(rejected(|p| p.mass = f32::NAN), NonFinite(Field::Mass));
    assert_eq!(rejected(|p| p.mass = 0.0), NonPositive(Field::Mass));
    assert_eq!(rejected(|p| p.mass = -15.0), NonPositive(Field::Mass));
    assert_eq!(
        rejected(|p| p.yaw_inertia = 0.0),
        NonPositive(Field::YawInertia)
    );
    assert_eq!(
        rejected(|p| p.wheel_radius = -0.05),
        NonPositive(Field::WheelRadius)
    );
    assert_eq!(
        rejected(|p| p.track_width = f32::INFINITY),
        NonFinite(Field::TrackWidth)
    );
    assert_eq!(
        rejected(|p| p.wheel_inertia = -1e-3),
        Negative(Field::WheelInertia)
    );
    assert_eq!(
        rejected(|p| p.viscous_friction = -0.1),
        Negative(Field::ViscousFriction)
    );
    assert_eq!(
        rejected(|p| p.torque_min.right = 3.0),
        InvertedLimits(Field::TorqueMinRight)
    );
    assert_eq!(
        rejected(|p| p.torque_min.left = 4.0),
        InvertedLimits(Field::TorqueMinLeft)
    );
    assert_eq!(
        rejected(|p| p.torque_max.left = f32::NAN),
        NonFinite(Field::TorqueMaxLeft)
    );
    assert_eq!(
        rejected(|p| p.torque_min.right = f32::NEG_INFINITY),
        NonFinite(Field::TorqueMinRight)
    );
    // Zero is allowed where it is physical.
    let mut p = RobotParams::paper_figures();
    p.wheel_inertia = 0.0;
    p.viscous_friction = 0.0;
    p.torque_min = Wheels::new(-1.0, 0.0);
    p.torque_max = Wheels::new(2.5, 0.5);
    assert!(NominalModel::new(&p).is_ok());
}

#[test]
fn errors_display_the_field_name() {
    let e = rejected(|p| p.mass = 0.0);
    assert_eq!(e.to_string(), "mass: must be greater than zero");
    let e = rejected(|p| p.torque_min.left = 4.0);
    assert!(e.to_string().starts_with("torque_min.left:"), "{e}");
    let _: &dyn core::error::Error = &e;
}

fn params() -> impl Strategy<Value = RobotParams> {
    (
        1.0f32..100.0,
        0.01f32..5.0,
        0.01f32..0.3,
        0.02f32..1.0,
        0.0f32..0.05,
        0.0f32..0.1,
    )
        .prop_map(
            |(mass, yaw_inertia, wheel_radius, track_width, wheel_inertia, viscous_friction)| {
                RobotParams {
                    mass,
                    yaw_inertia,
                    wheel_radius,
                    track_width,
                    wheel_inertia,
                    viscous_friction,
                    ..RobotParams::paper_figures()
                }
            },
        )
}

fn product(a: [[f32; 2]; 2], b: [[f32; 2]; 2]) -> [[f64; 2]; 2] {
    let mut p = [[0.0f64; 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            p[i][j] = (0..2)
                .map(|k| f64::from(a[i][k]) * f64::from(b[k][j]))
                .sum();
        }
    }
    p
}

proptest! {
    #[test]
    fn wheel_map_times_inverse_is_identity(p in params()) {
        let m = NominalModel::new(&p).unwrap();
        for prod in [product(m.wheel_map(), m.wheel_map_inv()), product(m.inertia(), m.inertia_inv())] {
            for i in 0..2 {
                for j in 0..2 {
                    let id = if i == j { 1.0 } else { 0.0 };
                    // f32 entries: relative rounding 6e-8 each, amplified by the condition number
                    // (M_n can be ill-conditioned when b ≪ r; T is not).
                    prop_assert!((prod[i][j] - id).abs() < 1e-3, "{prod:?}");
                }
            }
        }
        let t = product(m.wheel_map(), m.wheel_map_inv());
        prop_assert!((t[0][0] - 1.0).abs() < 1e-6 && t[0][1].abs() < 1e-6, "{t:?}");
    }
}
