//! A 1 000 s run does not lose precision as the heading grows: SMC-NDO's torque variation
//! in the last 100 s window is within a few percent of the first's. (With the headings
//! converted to f32 unreduced, θ reaches 400 rad, its f32 rounding 3·10⁻⁵ rad, and the
//! last window's variation was 1.74× the first's: this test fails that way.)

use ndo_smc_sil::controller::Controller;
use ndo_smc_sil::plan::Plan;
use ndo_smc_sil::scenario::Scenario;
use ndo_smc_sil::sim::closed_loop::{LoopStepper, NoHook};

/// Allowed ratio of the last window's torque variation to the first's.
const MAX_GROWTH: f64 = 1.05;

#[test]
fn torque_variation_does_not_grow_over_1000_s() {
    let scenario = Scenario::reference().unwrap();
    let plan = Plan::new(&scenario, &["paper-figures".into()], &[Controller::SmcNdo]).unwrap();
    let p = &plan.presets[0];
    let mut setup = p.setup.clone();
    // Ten windows of 100 s; the laps (15.7 s) do not divide them, so each window sees a
    // slightly different terrain mix: the bound is a few percent, not zero.
    setup.steps = 1_000_000;
    let mut stepper = LoopStepper::new(&setup).unwrap();
    let mut law = p.laws[0].1.instantiate();
    let per_window = 100_000;
    let mut tv = vec![0.0f64; 10];
    let mut last = [0.0f64; 2];
    for k in 0..setup.steps {
        let period = stepper.step(law.as_mut(), &mut NoHook);
        let tau = period.row.torque;
        if k >= 5_000 && k % per_window != 0 {
            tv[k / per_window] += (tau[0] - last[0]).abs() + (tau[1] - last[1]).abs();
        }
        last = tau;
    }
    // The first window starts after the 5 s transient: compare per period.
    let first = tv[0] / (per_window - 5_000) as f64;
    let final_ = tv[9] / per_window as f64;
    let ratio = final_ / first;
    assert!(
        (1.0 / MAX_GROWTH..=MAX_GROWTH).contains(&ratio),
        "torque variation per period: first window {first:.4e}, last {final_:.4e} N m, ratio {ratio:.3}; {tv:?}"
    );
}
