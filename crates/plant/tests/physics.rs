//! Physics sanity: conservation, straight driving, spinning in place, and the spec's forces.

use ndo_smc_plant::{Plant, PlantConfig, RobotConfig, RobotState, TerrainConfig};
use std::f64::consts::FRAC_PI_2;

const T_S: f64 = 1e-3;

/// The reference robot on a floor without terrain forces.
fn bare(viscous_friction: f64) -> PlantConfig {
    PlantConfig {
        robot: RobotConfig {
            viscous_friction,
            ..RobotConfig::default()
        },
        terrain: TerrainConfig::none(),
        ..PlantConfig::default()
    }
}

fn start(w: [f64; 2]) -> RobotState {
    RobotState {
        x: 4.0,
        y: 2.0,
        theta: FRAC_PI_2,
        w,
    }
}

#[test]
fn nominal_and_plant_inertia_match_hand_values() {
    // paper-figures: r = b = 0.05, so T = [[0.025, 0.025], [1, −1]].
    // M_n: m r²/4 = 15·0.000625 = 0.009375, I r²/b² = 0.27, I_w = 0.0075.
    let robot = RobotConfig::default();
    let mn = robot.nominal_inertia();
    assert!((mn[0][0] - 0.286875).abs() < 1e-15);
    assert!((mn[0][1] - (-0.260625)).abs() < 1e-15);
    assert_eq!(mn[0][0], mn[1][1]);
    assert_eq!(mn[0][1], mn[1][0]);
    // M_p: 16.5·0.000625 = 0.0103125, 0.297.
    let mp = robot.plant_inertia();
    assert!((mp[0][0] - (0.0103125 + 0.297 + 0.0075)).abs() < 1e-15);
    assert!((mp[0][1] - (0.0103125 - 0.297)).abs() < 1e-15);
}

#[test]
fn no_terrain_no_torque_no_friction_keeps_wheel_speeds_constant() {
    let mut plant = Plant::new(&bare(0.0), T_S, 1000, start([7.0, 7.0])).unwrap();
    for _ in 0..1000 {
        plant.step([0.0, 0.0]);
    }
    assert_eq!(plant.state().w, [7.0, 7.0]);
    // Straight along +y at v = r·w = 0.35 m/s for 1 s.
    assert!(
        (plant.state().y - 2.35).abs() < 1e-12,
        "{}",
        plant.state().y
    );
}

#[test]
fn viscous_friction_alone_decays_forward_speed_exponentially() {
    // Forward mode w_R = w_L: (m_p r²/2 + I_w)·ẇ = −b_w·w.
    let b_w = 0.005;
    let inertia = 1.1 * 15.0 * 0.05 * 0.05 / 2.0 + 0.0075;
    let mut plant = Plant::new(&bare(b_w), T_S, 2000, start([10.0, 10.0])).unwrap();
    for _ in 0..2000 {
        plant.step([0.0, 0.0]);
    }
    let expected = 10.0 * (-b_w * 2.0 / inertia).exp();
    for w in plant.state().w {
        assert!((w - expected).abs() < 1e-9, "{w} vs {expected}");
    }
}

#[test]
fn pure_forward_torque_drives_straight_with_the_forward_inertia() {
    let tau = 0.2;
    let inertia = 1.1 * 15.0 * 0.05 * 0.05 / 2.0 + 0.0075;
    let mut plant = Plant::new(&bare(0.0), T_S, 500, start([0.0, 0.0])).unwrap();
    for _ in 0..500 {
        plant.step([tau, tau]);
    }
    let s = plant.state();
    let t = 0.5;
    let w = tau * t / inertia;
    assert!((s.w[0] - w).abs() < 1e-9 && (s.w[1] - w).abs() < 1e-9);
    assert_eq!(s.theta, FRAC_PI_2);
    assert!((s.x - 4.0).abs() < 1e-12, "drifted sideways: {}", s.x);
    let distance = 0.05 * tau * t * t / (2.0 * inertia);
    assert!(
        (s.y - 2.0 - distance).abs() < 1e-9,
        "{} vs {distance}",
        s.y - 2.0
    );
}

#[test]
fn equal_and_opposite_torques_spin_in_place() {
    let tau = 0.3;
    // Yaw mode w_R = −w_L: (2 I_p r²/b² + I_w)·ẇ_R = τ, ω = 2 r w_R / b.
    let inertia = 2.0 * 1.1 * 0.27 + 0.0075;
    let mut plant = Plant::new(&bare(0.0), T_S, 400, start([0.0, 0.0])).unwrap();
    for _ in 0..400 {
        plant.step([tau, -tau]);
    }
    let s = plant.state();
    assert!((s.x - 4.0).abs() < 1e-12 && (s.y - 2.0).abs() < 1e-12);
    assert_eq!(s.w[0], -s.w[1]);
    let t = 0.4;
    let turned = 2.0 * tau * t * t / (2.0 * inertia);
    assert!((s.theta - FRAC_PI_2 - turned).abs() < 1e-9);
}

#[test]
fn constant_unequal_wheel_speeds_follow_a_circle() {
    let w = [10.0, 6.0];
    let mut plant = Plant::new(&bare(0.0), T_S, 2000, start(w)).unwrap();
    for _ in 0..2000 {
        plant.step([0.0, 0.0]);
    }
    let (v, omega) = (0.05 * 8.0, 0.05 * 4.0 / 0.05);
    let (theta0, t) = (FRAC_PI_2, 2.0);
    let theta = theta0 + omega * t;
    let x = 4.0 + v / omega * (theta.sin() - theta0.sin());
    let y = 2.0 - v / omega * (theta.cos() - theta0.cos());
    let s = plant.state();
    assert!((s.x - x).abs() < 1e-9 && (s.y - y).abs() < 1e-9, "{s:?}");
    assert!((s.theta - theta).abs() < 1e-12);
}

fn kinetic_energy(robot: &RobotConfig, w: [f64; 2]) -> f64 {
    let (r, b) = (robot.wheel_radius, robot.track_width);
    let v = r * (w[0] + w[1]) / 2.0;
    let omega = r * (w[0] - w[1]) / b;
    0.5 * robot.plant_mass() * v * v
        + 0.5 * robot.plant_yaw_inertia() * omega * omega
        + 0.5 * robot.wheel_inertia * (w[0] * w[0] + w[1] * w[1])
}

#[test]
fn com_offset_exchanges_energy_between_modes_but_conserves_it() {
    let mut config = bare(0.0);
    config.robot.com_offset = 0.02;
    let w0 = [10.0, 4.0];
    let before = kinetic_energy(&config.robot, w0);
    let mut plant = Plant::new(&config, T_S, 1000, start(w0)).unwrap();
    for _ in 0..1000 {
        plant.step([0.0, 0.0]);
    }
    let w = plant.state().w;
    let after = kinetic_energy(&config.robot, w);
    assert!((after - before).abs() < 1e-9 * before, "{before} → {after}");
    // The Coriolis terms did act: the speeds moved away from their start.
    assert!((w[0] - w0[0]).abs() > 0.1, "{w:?}");
}

#[test]
fn contact_force_and_region_follow_the_spec_at_the_start_point() {
    // Reference plant at X₀ = (4, 2) (angle 0 → very rough), both wheels at 16 rad/s.
    let mut plant = Plant::new(&PlantConfig::default(), T_S, 10, start([16.0, 16.0])).unwrap();
    let info = plant.step([0.0, 0.0]);
    assert_eq!(info.region, 0);
    assert_eq!(info.k, 0);
    let normal = 1.1 * 15.0 * 9.81 / 2.0;
    let v = 0.05 * 16.0;
    let n0 = [4.733257378815389e-05, -1.7053019966844853e-04];
    for (force, n) in info.contact_force.iter().zip(n0) {
        let f = 0.08 * normal * (v / 0.01_f64).tanh() + 1.0 * v + 12.0 * n;
        assert!((force - f).abs() < 1e-11, "{info:?}");
    }
}

#[test]
fn disturbance_is_zero_for_an_exact_model_without_terrain() {
    let mut config = bare(0.005);
    config.robot.mass_factor = 1.0;
    config.robot.inertia_factor = 1.0;
    let mut plant = Plant::new(&config, T_S, 10, start([3.0, 1.0])).unwrap();
    let d = plant.step([1.0, -0.5]).disturbance;
    assert!(d[0].abs() < 1e-12 && d[1].abs() < 1e-12, "{d:?}");
}

#[test]
fn disturbance_matches_a_finite_difference_of_wheel_speed() {
    // d = ẇ − M_n⁻¹(τ − b_w w); ẇ at the period start ≈ Δw/T_s to O(T_s).
    let config = PlantConfig::default();
    let mn = config.robot.nominal_inertia();
    let det = mn[0][0] * mn[1][1] - mn[0][1] * mn[1][0];
    let mut plant = Plant::new(&config, 1e-5, 200, start([16.0, 14.0])).unwrap();
    for _ in 0..100 {
        let w = plant.state().w;
        let tau = [1.5, 1.0];
        let info = plant.step(tau);
        let dw = [0, 1].map(|i| (plant.state().w[i] - w[i]) / 1e-5);
        let u = [0, 1].map(|i| tau[i] - 0.005 * w[i]);
        let model = [
            (mn[1][1] * u[0] - mn[0][1] * u[1]) / det,
            (-mn[1][0] * u[0] + mn[0][0] * u[1]) / det,
        ];
        for i in 0..2 {
            let fd = dw[i] - model[i];
            assert!(
                (fd - info.disturbance[i]).abs() < 0.01 * info.disturbance[i].abs() + 1e-3,
                "k {}: {fd} vs {}",
                info.k,
                info.disturbance[i]
            );
        }
    }
}

#[test]
fn torque_is_clamped_and_nan_is_treated_as_zero() {
    let mut plant = Plant::new(&bare(0.0), T_S, 10, start([0.0, 0.0])).unwrap();
    let info = plant.step([10.0, f64::NAN]);
    assert_eq!(info.applied_torque, [3.0, 0.0]);
    let info = plant.step([-1e9, f64::NEG_INFINITY]);
    assert_eq!(info.applied_torque, [-3.0, -3.0]);
    assert!(plant.state().w.iter().all(|w| w.is_finite()));
}

#[test]
fn terrain_is_chosen_at_the_period_start_and_held() {
    // Grid: x < 0 frictionless, x ≥ 0 heavy drag. Start 0.1 mm before the border at
    // 1 m/s: the first period is simulated frictionless although it ends past x = 0.
    let toml = r#"
        [[terrain.regions]]
        name = "ice"
        mu_rr = 0.0
        c_v = 0.0
        sigma_f = 0.0
        [[terrain.regions]]
        name = "mud"
        mu_rr = 0.0
        c_v = 50.0
        sigma_f = 0.0
        [terrain.map.grid]
        origin = [-10.0, -10.0]
        cell_size = [10.0, 20.0]
        cells = [[0, 1]]
        outside = 0
        [robot]
        viscous_friction = 0.0
    "#;
    let config = PlantConfig::from_toml_str(toml).unwrap();
    let initial = RobotState {
        x: -1e-4,
        y: 0.0,
        theta: 0.0,
        w: [20.0, 20.0],
    };
    let mut plant = Plant::new(&config, T_S, 10, initial).unwrap();
    let first = plant.step([0.0, 0.0]);
    assert_eq!(first.region, 0);
    assert!(plant.state().x > 0.0);
    assert_eq!(plant.state().w, [20.0, 20.0]);
    let second = plant.step([0.0, 0.0]);
    assert_eq!(second.region, 1);
    assert!(plant.state().w[0] < 20.0);
}
