//! The RK4 integrator: measured convergence order and agreement with a fine solution.

use ndo_smc_plant::{
    Plant, PlantConfig, RegionMap, RobotConfig, RobotState, TerrainConfig, TerrainRegion,
    UniformMap,
};

/// A smooth case: one region without noise, CoM offset (Coriolis), viscous friction,
/// wheels well away from zero speed so the tanh term is smooth too.
fn smooth() -> PlantConfig {
    PlantConfig {
        robot: RobotConfig {
            com_offset: 0.02,
            ..RobotConfig::default()
        },
        terrain: TerrainConfig {
            regions: vec![TerrainRegion {
                name: "carpet".into(),
                mu_rr: 0.04,
                c_v: 0.5,
                sigma_f: 0.0,
            }],
            map: RegionMap::Uniform(UniformMap { region: 0 }),
        },
        ..PlantConfig::default()
    }
}

const INITIAL: RobotState = RobotState {
    x: 0.5,
    y: -0.2,
    theta: 0.3,
    w: [5.0, 2.0],
};

/// State after `horizon` seconds of constant torque, with period h and `substeps`.
fn run(h: f64, horizon: f64, substeps: u32) -> [f64; 5] {
    let steps = (horizon / h).round() as usize;
    let mut plant = Plant::new(&smooth(), h, steps, INITIAL)
        .unwrap()
        .with_substeps(substeps);
    for _ in 0..steps {
        plant.step([0.4, 0.1]);
    }
    let s = plant.state();
    [s.x, s.y, s.theta, s.w[0], s.w[1]]
}

fn max_error(a: [f64; 5], b: [f64; 5]) -> f64 {
    a.iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn rk4_error_drops_sixteenfold_when_the_step_halves() {
    let horizon = 0.64;
    let reference = run(0.005, horizon, 64);
    let errors: Vec<f64> = [0.04, 0.02, 0.01]
        .iter()
        .map(|&h| max_error(run(h, horizon, 1), reference))
        .collect();
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!(
            (13.0..19.0).contains(&ratio),
            "errors {errors:?}: ratio {ratio} is not ≈ 16"
        );
    }
}

#[test]
fn reference_plant_at_1khz_agrees_with_a_100x_finer_solution() {
    // Same zero-order-hold problem (torque, terrain region and noise held per period),
    // integrated with 1 and with 100 RK4 steps per period over 3 s of mixed torques.
    let config = PlantConfig::default();
    let initial = RobotState {
        x: 4.0,
        y: 2.0,
        theta: std::f64::consts::FRAC_PI_2,
        w: [0.0, 0.0],
    };
    let steps = 3000;
    let mut coarse = Plant::new(&config, 1e-3, steps, initial).unwrap();
    let mut fine = Plant::new(&config, 1e-3, steps, initial)
        .unwrap()
        .with_substeps(100);
    let mut worst_w: f64 = 0.0;
    for k in 0..steps {
        let t = k as f64 * 1e-3;
        let torque = [1.2 + 0.8 * (3.0 * t).sin(), 1.0 + 0.8 * (2.0 * t).cos()];
        let a = coarse.step(torque);
        let b = fine.step(torque);
        assert_eq!(a.region, b.region, "k {k}");
        let (sa, sb) = (coarse.state(), fine.state());
        for i in 0..2 {
            worst_w = worst_w.max((sa.w[i] - sb.w[i]).abs());
        }
    }
    let (sa, sb) = (coarse.state(), fine.state());
    let position = ((sa.x - sb.x).powi(2) + (sa.y - sb.y).powi(2)).sqrt();
    assert!(worst_w < 1e-6, "wheel speed error {worst_w} rad/s");
    assert!(position < 1e-7, "position error {position} m");
    // The run did go somewhere and cross terrain, so the comparison means something.
    assert!(sa.w[0].abs() > 1.0);
}
