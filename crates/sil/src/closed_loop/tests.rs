//! The loop's order of operations on a plant whose response is known by hand.

use super::*;
use crate::law::{ControlLaw, ControlOutput, Observation};
use crate::scenario::Scenario;
use ndo_smc_plant::TerrainConfig;

/// Applies (1, 1) N m in period 5 only and remembers what it saw.
struct Impulse {
    seen: Vec<Observation>,
}

impl ControlLaw for Impulse {
    fn step(&mut self, obs: &Observation) -> ControlOutput {
        self.seen.push(*obs);
        let mut out = ControlOutput::default();
        if obs.k == 5 {
            out.record.torque = Wheels::new(1.0, 1.0);
        }
        out
    }
}

fn frictionless_setup(steps: usize) -> LoopSetup {
    let s = Scenario::reference().unwrap();
    let mut plant = s.plant_config("paper-figures").unwrap();
    plant.terrain = TerrainConfig::none();
    plant.robot.viscous_friction = 0.0;
    LoopSetup {
        noise: NoiseTable::new(plant.seed, 1e-3, steps),
        plant,
        period_s: 1e-3,
        steps,
        reference: s.reference,
        initial: s.initial.robot_state(),
    }
}

#[test]
fn torque_computed_in_period_k_acts_in_period_k_without_delay() {
    let setup = frictionless_setup(10);
    let mut law = Impulse { seen: Vec::new() };
    let trace = simulate(&setup, &mut law, false).unwrap();
    assert_eq!(trace.len(), 10);
    // Plant inertia by hand (r = b = 0.05, m_p = 16.5, I_p = 0.297, I_w = 0.0075):
    // M_p = [[0.3148125, −0.2866875], …]; equal torques drive the forward mode,
    // ẇ = 1 / (0.3148125 − 0.2866875) = 1 / 0.028125 rad/s² on each wheel, constant
    // over the period (no friction), which RK4 integrates exactly.
    let w6 = 1e-3 / 0.028125;
    for k in 0..=5 {
        assert_eq!(
            trace.w[k],
            [0.0, 0.0],
            "k = {k}: nothing applied before period 5"
        );
    }
    for i in 0..2 {
        assert!((trace.w[6][i] - w6).abs() < 1e-12, "{:?}", trace.w[6]);
        assert_eq!(trace.w[9][i], trace.w[6][i], "no torque after period 5");
    }
    assert_eq!(trace.torque[5], [1.0, 1.0]);
    assert_eq!(trace.torque[4], [0.0, 0.0]);
    // The controller saw period k's start: k, t = k·T_s reference, the recorded pose.
    for (k, obs) in law.seen.iter().enumerate() {
        assert_eq!(obs.k, k);
        assert_eq!(obs.pose.x, trace.x[k] as f32);
        assert_eq!(obs.reference.pose.x, trace.x_r[k] as f32);
        assert_eq!(obs.w.right, trace.w[k][0] as f32);
    }
    assert_eq!(trace.x_r[0], 4.0);
    assert_eq!(trace.theta_r[1], 0.4e-3 + std::f64::consts::FRAC_PI_2);
    // No friction, so d = ẇ − M_n⁻¹τ is the 10 % mass error alone: the nominal
    // forward-mode inertia is 2·m·a² + I_w = 2·15·0.025² + 0.0075 = 0.02625.
    let d5 = 1.0 / 0.028125 - 1.0 / 0.02625;
    assert!((trace.d[5][0] - d5).abs() < 1e-9, "{:?}", trace.d[5]);
    assert_eq!(trace.d[4], [0.0, 0.0]);
}
