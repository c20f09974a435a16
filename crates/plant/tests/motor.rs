//! DC motor + gearbox: torque commands through the H-bridge, voltage commands, back-EMF.

use ndo_smc_plant::{MotorConfig, Plant, PlantConfig, RobotConfig, RobotState, TerrainConfig};

const T_S: f64 = 1e-3;

fn with_motor(motor: Option<MotorConfig>) -> PlantConfig {
    PlantConfig {
        robot: RobotConfig::default(),
        terrain: TerrainConfig::none(),
        motor,
        ..PlantConfig::default()
    }
}

fn moving(w: [f64; 2]) -> RobotState {
    RobotState {
        w,
        ..RobotState::default()
    }
}

#[test]
fn default_motor_coefficients() {
    // g_v = η N k_t / R = 1·20·0.05/1 = 1 N m/V; b_emf = g_v·N·k_e = 1·20·0.05 = 1 N m s/rad.
    let m = MotorConfig::default();
    assert!((m.torque_per_volt() - 1.0).abs() < 1e-15);
    assert!((m.back_emf_damping() - 1.0).abs() < 1e-15);
}

#[test]
fn torque_command_through_the_motor_is_met_when_voltage_allows() {
    let mut direct = Plant::new(&with_motor(None), T_S, 10, moving([5.0, -2.0])).unwrap();
    let config = with_motor(Some(MotorConfig::default()));
    let mut driven = Plant::new(&config, T_S, 10, moving([5.0, -2.0])).unwrap();
    let a = direct.step([1.0, -0.7]);
    let b = driven.step([1.0, -0.7]);
    for i in 0..2 {
        assert!(
            (b.applied_torque[i] - a.applied_torque[i]).abs() < 1e-12,
            "{b:?}"
        );
    }
    // Within the period back-EMF acts on the speed change: close, not identical.
    let (sa, sb) = (direct.state().w, driven.state().w);
    assert!(
        (sa[0] - sb[0]).abs() < 1e-2 && sa[0] != sb[0],
        "{sa:?} {sb:?}"
    );
}

#[test]
fn supply_voltage_caps_torque_at_speed() {
    // At 22 rad/s the 24 V bridge leaves 24 − 1·22 = 2 N m, below the 3 N m asked for.
    let config = with_motor(Some(MotorConfig::default()));
    let mut plant = Plant::new(&config, T_S, 10, moving([22.0, 0.0])).unwrap();
    let info = plant.step([3.0, 3.0]);
    assert!((info.applied_torque[0] - 2.0).abs() < 1e-12, "{info:?}");
    assert!((info.applied_torque[1] - 3.0).abs() < 1e-12, "{info:?}");
}

#[test]
fn voltage_drive_reaches_the_back_emf_limited_speed() {
    // No load: steady state g_v V = (b_emf + b_w) w, w = 6/(1 + 0.005) rad/s.
    let mut plant = Plant::new(&with_motor(None), T_S, 2000, moving([0.0, 0.0])).unwrap();
    let first = plant.step_voltage([6.0, 6.0]);
    assert!(
        (first.applied_torque[0] - 3.0).abs() < 1e-12,
        "stall torque is clamped"
    );
    for _ in 0..1999 {
        plant.step_voltage([6.0, 6.0]);
    }
    let expected = 6.0 / 1.005;
    for w in plant.state().w {
        assert!((w - expected).abs() < 1e-6, "{w} vs {expected}");
    }
    // The bridge clamps to the supply (24 − 5.97 N m, then the 3 N m limit) and treats
    // NaN as 0 V (back-EMF braking of −5.97 N m, clamped to −3 N m).
    let info = plant.step_voltage([1e6, f64::NAN]);
    assert_eq!(info.applied_torque, [3.0, -3.0]);
    let w = plant.state().w;
    let info = plant.step_voltage([-1e6, 5.0]);
    assert!(
        (info.applied_torque[1] - (5.0 - 1.0 * w[1])).abs() < 1e-12,
        "{info:?}"
    );
    assert_eq!(info.applied_torque[0], -3.0);
}
