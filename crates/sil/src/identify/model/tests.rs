//! The geometry and name checks, and a friction estimate not told apart from zero.

use super::*;

#[test]
fn geometry_and_names_are_checked() {
    assert_eq!(
        Geometry::parse("0.05, 0.3").unwrap(),
        Geometry {
            wheel_radius: 0.05,
            track_width: 0.3
        }
    );
    for bad in ["0.05", "0.05,0,", "-1,2", "a,b", "0.05,inf", ""] {
        let e = Geometry::parse(bad).unwrap_err().to_string();
        assert!(e.contains("--geometry"), "{bad}: {e}");
    }
    assert!(check_name("my_bot-2").is_ok());
    assert!(
        check_name("my bot")
            .unwrap_err()
            .to_string()
            .contains("--name")
    );
    assert!(check_name("").is_err());
}

fn estimate_with_viscous(value: f64, std_error: f64) -> Estimate {
    let e = |value: f64| Estimated {
        value,
        std_error: 1e-3,
    };
    Estimate {
        inertia_diagonal: e(0.03),
        inertia_coupling: e(0.005),
        viscous_friction: Estimated { value, std_error },
        coulomb_torque: [e(0.1), e(0.1)],
        body: Some(BodyEstimate {
            geometry: Geometry {
                wheel_radius: 0.05,
                track_width: 0.3,
            },
            wheel_inertia_assumed: 0.0,
            mass: e(16.0),
            yaw_inertia: e(0.3),
            coulomb_force: [2.0, 2.0],
        }),
        residual_rms: 0.01,
        r_squared: 0.99,
        rows: 1000,
        cutoff_hz: 5.0,
        torque_max_abs: 3.0,
        saturated_fraction: 0.0,
        residual_ar1: 0.0,
        not_pinned: Vec::new(),
    }
}

#[test]
fn a_viscous_friction_not_told_apart_from_zero_is_written_as_zero() {
    let snippet = |v, se| estimate_with_viscous(v, se).robot_snippet("bot", "a test");
    let positive = snippet(0.004, 0.001).unwrap().unwrap();
    assert!(
        positive.contains("viscous_friction = 0.004000"),
        "{positive}"
    );
    // −0.0035 ± 0.0072: within two standard errors of 0.
    let hidden = snippet(-0.0035, 0.0072).unwrap().unwrap();
    assert!(hidden.contains("viscous_friction = 0.0 "), "{hidden}");
    assert!(hidden.contains("not told apart from 0"), "{hidden}");
    let table: toml::Table = toml::from_str(&hidden).unwrap();
    assert_eq!(
        table["robots"]["bot"]["viscous_friction"].as_float(),
        Some(0.0)
    );
    // −0.02 ± 0.0072: the log contradicts the model.
    let e = snippet(-0.02, 0.0072).unwrap_err().to_string();
    assert!(e.contains("viscous_friction"), "{e}");
    assert!(snippet(f64::NAN, 0.001).is_err());
}
