//! The loop's order of operations on a plant whose response is known by hand.

use super::*;
use crate::scenario::Scenario;
use crate::sim::law::{ControlLaw, ControlOutput, Observation};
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
        reference: crate::sim::path::Trajectory::new(&s.reference, None).unwrap(),
        initial: s.initial.unwrap().robot_state(),
        speed_noise: None,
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

/// Counts its calls and commands a torque equal to the call count (N m, both wheels).
struct Counter {
    calls: usize,
}

impl ControlLaw for Counter {
    fn step(&mut self, _: &Observation) -> ControlOutput {
        self.calls += 1;
        let mut out = ControlOutput::default();
        out.record.torque = Wheels::splat(self.calls as f32 * 0.01);
        out
    }
}

/// Skips the controller in periods 3 and 4, and reads 7 rad/s on the right wheel in 6.
struct SkipAndLie;

impl LoopHook for SkipAndLie {
    fn measurement(&mut self, k: usize, w: [f64; 2]) -> [f64; 2] {
        if k == 6 { [7.0, w[1]] } else { w }
    }
    fn controller_runs(&mut self, k: usize) -> bool {
        !(k == 3 || k == 4)
    }
}

#[test]
fn an_overrun_holds_the_previous_torque_and_skips_the_law() {
    let setup = frictionless_setup(8);
    let mut stepper = LoopStepper::new(&setup).unwrap();
    let mut law = Counter { calls: 0 };
    let periods: Vec<Period> = (0..8)
        .map(|_| stepper.step(&mut law, &mut SkipAndLie))
        .collect();
    assert_eq!(law.calls, 6);
    let torque: Vec<f64> = periods.iter().map(|p| p.row.torque[0]).collect();
    // Calls 1, 2, 3 in periods 0–2; 3 held in 3 and 4; then calls 4, 5, 6.
    let want = [0.01, 0.02, 0.03, 0.03, 0.03, 0.04, 0.05, 0.06];
    for (t, w) in torque.iter().zip(want) {
        assert!((t - w).abs() < 1e-7, "{torque:?}");
    }
    let ran: Vec<bool> = periods.iter().map(|p| p.ran).collect();
    assert_eq!(ran, [true, true, true, false, false, true, true, true]);
    // The controller and the trace see the rewritten reading.
    assert_eq!(periods[6].obs.w.right, 7.0);
    assert_eq!(periods[6].row.w[0], 7.0);
    assert_ne!(periods[5].row.w[0], 7.0);
}

#[test]
fn the_stepper_without_a_hook_is_the_plain_loop_bit_for_bit() {
    let s = Scenario::reference().unwrap();
    let plan = crate::plan::Plan::new(
        &s,
        &["paper-figures".into()],
        &[crate::controller::Controller::SmcNdo],
    )
    .unwrap();
    let p = &plan.presets[0];
    let mut setup = p.setup.clone();
    setup.steps = 3000;
    let trace = simulate(&setup, p.laws[0].1.instantiate().as_mut(), true).unwrap();
    let mut stepper = LoopStepper::new(&setup).unwrap();
    let mut law = p.laws[0].1.instantiate();
    for k in 0..setup.steps {
        let row = stepper.step(law.as_mut(), &mut NoHook).row;
        assert_eq!(row.torque, trace.torque[k], "k = {k}");
        assert_eq!(row.x.to_bits(), trace.x[k].to_bits(), "k = {k}");
        assert_eq!(row.d_hat, trace.d_hat[k], "k = {k}");
    }
}
