//! Fault injection: traction loss per wheel, torque limit change (brown-out) and payload
//! change, each checked against values derived by hand from the model of docs/plant.md.

use ndo_smc_plant::{
    Plant, PlantConfig, RegionMap, RobotConfig, RobotState, TerrainConfig, TerrainRegion,
    UniformMap,
};

const T_S: f64 = 1e-3;
const G: f64 = 9.81;

/// The reference robot on one region everywhere: μ_rr, c_v as given, no random force.
fn on_region(mu_rr: f64, c_v: f64, viscous_friction: f64) -> PlantConfig {
    PlantConfig {
        robot: RobotConfig {
            viscous_friction,
            ..RobotConfig::default()
        },
        terrain: TerrainConfig {
            regions: vec![TerrainRegion {
                name: "test".into(),
                mu_rr,
                c_v,
                sigma_f: 0.0,
            }],
            map: RegionMap::Uniform(UniformMap { region: 0 }),
        },
        ..PlantConfig::default()
    }
}

fn plant(config: &PlantConfig, w: [f64; 2]) -> Plant {
    let start = RobotState {
        x: 4.0,
        y: 2.0,
        theta: std::f64::consts::FRAC_PI_2,
        w,
    };
    Plant::new(config, T_S, 10, start).unwrap()
}

#[test]
fn traction_scale_scales_rolling_and_viscous_resistance_of_one_wheel() {
    let config = on_region(0.08, 1.0, 0.005);
    let mut p = plant(&config, [16.0, 16.0]);
    p.set_traction_scale([0.1, 1.0]).unwrap();
    assert_eq!(p.traction_scale(), [0.1, 1.0]);
    let info = p.step([0.0, 0.0]);
    // F = μ_rr·N·tanh(v/0.01) + c_v·v with N = 1.1·15·9.81/2, v = r·w = 0.8 m/s.
    let n = 1.1 * 15.0 * G / 2.0;
    let full = 0.08 * n * libm::tanh(0.8 / 0.01) + 1.0 * 0.8;
    assert!((info.contact_force[1] - full).abs() < 1e-12, "{info:?}");
    assert!(
        (info.contact_force[0] - 0.1 * full).abs() < 1e-12,
        "{info:?}"
    );
}

#[test]
fn unit_traction_scale_changes_no_bit_of_the_reference_plant() {
    let config = PlantConfig::default();
    let mut a = plant(&config, [1.0, 2.0]);
    let mut b = plant(&config, [1.0, 2.0]);
    b.set_traction_scale([0.5, 0.5]).unwrap();
    b.set_traction_scale([1.0, 1.0]).unwrap();
    for k in 0..200 {
        let tau = [0.5 * libm::sin(k as f64 * 0.01), 0.3];
        assert_eq!(a.step(tau), b.step(tau));
        assert_eq!(a.state(), b.state());
    }
}

#[test]
fn torque_limit_change_clamps_the_applied_torque_and_can_be_undone() {
    let config = PlantConfig::default();
    let mut p = plant(&config, [0.0, 0.0]);
    assert_eq!(p.torque_limit(), 3.0);
    p.set_torque_limit(1.5).unwrap();
    assert_eq!(p.step([3.0, -2.0]).applied_torque, [1.5, -1.5]);
    assert_eq!(p.step([1.0, -1.0]).applied_torque, [1.0, -1.0]);
    p.set_torque_limit(3.0).unwrap();
    assert_eq!(p.step([3.0, -2.0]).applied_torque, [3.0, -2.0]);
}

#[test]
fn bad_fault_values_are_rejected_naming_the_field_and_change_nothing() {
    let config = PlantConfig::default();
    let mut p = plant(&config, [0.0, 0.0]);
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = p.set_torque_limit(bad).unwrap_err();
        assert_eq!(e.path, "torque_limit", "{bad}");
    }
    assert_eq!(p.torque_limit(), 3.0);
    let e = p.set_traction_scale([1.0, -0.1]).unwrap_err();
    assert_eq!(e.path, "traction[1]");
    let e = p.set_traction_scale([f64::NAN, 1.0]).unwrap_err();
    assert_eq!(e.path, "traction[0]");
    assert_eq!(p.traction_scale(), [1.0, 1.0]);
    let e = p.set_mass_factors(0.0, 1.0).unwrap_err();
    assert_eq!(e.path, "robot.mass_factor");
    let e = p.set_mass_factors(1.0, f64::NAN).unwrap_err();
    assert_eq!(e.path, "robot.inertia_factor");
    assert_eq!(p.robot(), &config.robot);
}

#[test]
fn payload_change_slows_the_forward_acceleration_as_the_inertia_says() {
    // Frictionless floor, no b_w: equal torques τ accelerate only the forward mode,
    // ẇ = τ / J_fwd with J_fwd = 2·m_p·(r/2)² + I_w; one RK4 step of constant
    // acceleration from rest is exact: w = τ·T_s / J_fwd.
    let config = PlantConfig {
        terrain: TerrainConfig::none(),
        ..on_region(0.0, 0.0, 0.0)
    };
    let j_fwd = |m_p: f64| 2.0 * m_p * 0.025 * 0.025 + 0.0075;
    let mut p = plant(&config, [0.0, 0.0]);
    p.step([1.0, 1.0]);
    let w = p.state().w[0];
    assert!((w - T_S / j_fwd(16.5)).abs() < 1e-12, "{w}");

    let mut q = plant(&config, [0.0, 0.0]);
    q.set_mass_factors(1.65, 1.65).unwrap();
    q.step([1.0, 1.0]);
    let w = q.state().w[0];
    assert!((w - T_S / j_fwd(24.75)).abs() < 1e-12, "{w}");
    assert_eq!(q.robot().mass_factor, 1.65);
    assert_eq!(q.torque_limit(), 3.0);
}

#[test]
fn payload_change_raises_the_normal_load_and_keeps_a_changed_torque_limit() {
    let config = on_region(0.08, 0.0, 0.0);
    let mut p = plant(&config, [16.0, 16.0]);
    p.set_torque_limit(2.0).unwrap();
    p.set_mass_factors(1.65, 1.65).unwrap();
    let info = p.step([2.5, 2.5]);
    let n = 1.65 * 15.0 * G / 2.0;
    let f = 0.08 * n * libm::tanh(0.8 / 0.01);
    assert!((info.contact_force[0] - f).abs() < 1e-12, "{info:?}");
    assert_eq!(info.applied_torque, [2.0, 2.0]);
}
