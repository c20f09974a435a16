//! Kanayama outer loop: hand-computed steps, angle wrapping, gain errors, finiteness.

mod common;

use common::*;
use ndo_smc::{
    ConfigError, Field, KanayamaGains, OuterLoop, Pose, ReferenceState, Wheels, wrap_angle,
};
use proptest::prelude::*;

use core::f32::consts::{FRAC_PI_2, PI, TAU};

/// micromath's trig is approximate (~1e-3); libm's is accurate to an ulp.
const TRIG_TOL: f32 = if cfg!(feature = "micromath") {
    0.05
} else {
    1e-4
};

fn outer() -> OuterLoop {
    OuterLoop::new(&model(), &KanayamaGains::paper()).unwrap()
}

fn close(a: Wheels<f32>, e: [f32; 2], tol: f32) -> bool {
    (a.right - e[0]).abs() < tol && (a.left - e[1]).abs() < tol
}

#[test]
fn on_the_path_at_rest() {
    // Spec §4 at t = 0: robot at (4, 2, π/2) on the reference, wheels at rest.
    // e = 0; v = ω = 0. v_d = v_r = 0.8, ω_d = ω_r = 0.4.
    // ė_x = ω e_y − v + v_r cos 0 = 0.8; ė_y = 0; ė_θ = ω_r − ω = 0.4.
    // v̇_d = −v_r·0·0.4 + k_x·0.8 = 2.4; ω̇_d = v_r(k_y·0 + k_θ·1·0.4) = 3.2.
    // T⁻¹ = [[20, 0.5], [20, −0.5]]: w_d = (16.2, 15.8), ẇ_d = (49.6, 46.4).
    let r = ReferenceState {
        pose: Pose {
            x: 4.0,
            y: 2.0,
            theta: FRAC_PI_2,
        },
        v: 0.8,
        omega: 0.4,
        v_dot: 0.0,
        omega_dot: 0.0,
    };
    let out = outer().step(
        &r,
        &Pose {
            x: 4.0,
            y: 2.0,
            theta: FRAC_PI_2,
        },
        Wheels::splat(0.0),
    );
    assert!(
        out.error.x.abs() < 1e-6 && out.error.y.abs() < 1e-6 && out.error.theta == 0.0,
        "{out:?}"
    );
    assert!(
        (out.v_d - 0.8).abs() < 1e-6 && (out.omega_d - 0.4).abs() < 1e-6,
        "{out:?}"
    );
    assert!(close(out.w_ref, [16.2, 15.8], 1e-4), "{out:?}");
    assert!(
        close(out.w_ref_dot, [49.6, 46.4], TRIG_TOL * 10.0),
        "{out:?}"
    );
}

#[test]
fn off_the_path_and_moving() {
    // Robot at (0, 0, 0), reference (1, 2, π/2), v_r = 1, ω_r = 0.5, w = (2, 1).
    // v = 0.025·3 = 0.075, ω = 1·(2 − 1) = 1. θ = 0: e_x = 1, e_y = 2; e_θ = π/2 (sin 1, cos 0).
    // v_d = 0 + 3·1 = 3; ω_d = 0.5 + 1·(25·2 + 10·1) = 60.5.
    // ė_x = 1·2 − 0.075 + 0 = 1.925; ė_y = −1·1 + 1·1 = 0; ė_θ = 0.5 − 1 = −0.5.
    // v̇_d = −1·1·(−0.5) + 3·1.925 = 6.275; ω̇_d = 1·(25·0 + 10·0·(−0.5)) = 0.
    // w_d = (20·3 + 0.5·60.5, 20·3 − 0.5·60.5) = (90.25, 29.75); ẇ_d = (125.5, 125.5).
    let r = ReferenceState {
        pose: Pose {
            x: 1.0,
            y: 2.0,
            theta: FRAC_PI_2,
        },
        v: 1.0,
        omega: 0.5,
        v_dot: 0.0,
        omega_dot: 0.0,
    };
    let out = outer().step(&r, &Pose::default(), Wheels::new(2.0, 1.0));
    assert!((out.error.x - 1.0).abs() < 1e-6 && (out.error.y - 2.0).abs() < 1e-6);
    assert!((out.error.theta - FRAC_PI_2).abs() < 1e-6);
    assert!(
        (out.v_d - 3.0).abs() < TRIG_TOL && (out.omega_d - 60.5).abs() < TRIG_TOL * 10.0,
        "{out:?}"
    );
    assert!(
        close(out.w_ref, [90.25, 29.75], TRIG_TOL * 100.0),
        "{out:?}"
    );
    assert!(
        close(out.w_ref_dot, [125.5, 125.5], TRIG_TOL * 100.0),
        "{out:?}"
    );
}

#[test]
fn heading_error_is_wrapped() {
    // θ_r − θ = 0.4·40 + π/2 − (π/2 + 0.1) = 15.9 at the end of a run:
    // 15.9 − 2·2π = 3.334 is still ≥ π, so 15.9 − 3·2π = −2.950.
    assert_eq!(wrap_angle(PI), -PI);
    assert_eq!(wrap_angle(-PI), -PI);
    assert!((wrap_angle(1.5 * PI) + 0.5 * PI).abs() < 1e-6);
    assert!((wrap_angle(7.0) - (7.0 - TAU)).abs() < 1e-6);
    assert!((wrap_angle(-7.0) - (TAU - 7.0)).abs() < 1e-6);
    assert!((wrap_angle(15.9) - (15.9 - 3.0 * TAU)).abs() < 1e-5);
    assert_eq!(wrap_angle(0.0), 0.0);
}

#[test]
fn gain_errors_name_the_field() {
    let new = |g| OuterLoop::new(&model(), &g).map(|_| ());
    let p = KanayamaGains::paper();
    assert_eq!(
        new(KanayamaGains { kx: 0.0, ..p }),
        Err(ConfigError::NonPositive(Field::Kx))
    );
    assert_eq!(
        new(KanayamaGains { ky: f32::NAN, ..p }),
        Err(ConfigError::NonFinite(Field::Ky))
    );
    assert_eq!(
        new(KanayamaGains { ktheta: -1.0, ..p }),
        Err(ConfigError::NonPositive(Field::Ktheta))
    );
    assert!(matches!(
        new(KanayamaGains { kx: 2.0e6, ..p }),
        Err(ConfigError::Unrepresentable(u)) if u.field == Field::Kx
    ));
}

proptest! {
    #[test]
    fn wrap_lands_in_the_half_open_interval(a in -1.0e4f32..1.0e4) {
        let w = wrap_angle(a);
        prop_assert!((-PI..PI).contains(&w), "{a} → {w}");
        // Same angle: differs from the input by a whole number of turns.
        let turns = (f64::from(a) - f64::from(w)) / std::f64::consts::TAU;
        prop_assert!((turns - turns.round()).abs() < 1e-3 * (1.0 + turns.abs()), "{a} → {w}");
    }

    #[test]
    fn outputs_are_finite_for_any_input(v in proptest::collection::vec(proptest::num::f32::ANY, 10)) {
        let r = ReferenceState { pose: Pose { x: v[0], y: v[1], theta: v[2] }, v: v[3], omega: v[4], v_dot: 0.0, omega_dot: 0.0 };
        let out = outer().step(&r, &Pose { x: v[5], y: v[6], theta: v[7] }, Wheels::new(v[8], v[9]));
        let all = [out.w_ref.right, out.w_ref.left, out.w_ref_dot.right, out.w_ref_dot.left,
            out.error.x, out.error.y, out.error.theta, out.v_d, out.omega_d];
        prop_assert!(all.iter().all(|x| x.is_finite()), "{out:?}");
    }
}

#[test]
fn on_the_path_the_reference_derivative_is_the_reference_acceleration() {
    // On the path with the reference's own speeds, e = ė = 0, so v̇_d = v̇_r and
    // ω̇_d = ω̇_r: the wheel-speed reference accelerates exactly as the path does.
    let model = model();
    let [[a, b], [c, d]] = model.wheel_map_inv();
    let (v, w) = (0.6f32, -0.3f32);
    let wheels = Wheels::new(a * v + b * w, c * v + d * w);
    let r = ReferenceState {
        pose: Pose {
            x: 1.0,
            y: 2.0,
            theta: 0.3,
        },
        v,
        omega: w,
        v_dot: 0.25,
        omega_dot: -0.5,
    };
    let out = outer().step(&r, &r.pose, wheels);
    let expect = [a * 0.25 + b * -0.5, c * 0.25 + d * -0.5];
    assert!(
        close(out.w_ref_dot, expect, 1e-4),
        "{:?} vs {expect:?}",
        out.w_ref_dot
    );
    // The constant-speed terms alone would miss it entirely.
    let steady = outer().step(
        &ReferenceState {
            v_dot: 0.0,
            omega_dot: 0.0,
            ..r
        },
        &r.pose,
        wheels,
    );
    assert!(
        close(steady.w_ref_dot, [0.0, 0.0], 1e-4),
        "{:?}",
        steady.w_ref_dot
    );
}

#[test]
fn an_implausible_reference_acceleration_is_rejected() {
    let r = ReferenceState {
        pose: Pose::default(),
        v: 0.5,
        omega: 0.0,
        v_dot: f32::NAN,
        omega_dot: 0.0,
    };
    let (out, fault) = outer().step_flagged(&r, &Pose::default(), Wheels::splat(0.0));
    assert!(!fault.is_empty());
    assert_eq!(out.w_ref_dot, Wheels::splat(0.0));
}
