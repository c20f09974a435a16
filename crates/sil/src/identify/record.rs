//! A SIL log of a profile: the scenario's robot in the existing closed loop, its
//! velocity law tracking the profile's wheel references (as on the board under
//! `ndo-smc-ctl play`), recorded as the usual trace.

use super::excite::Profile;
use crate::controller::Controller;
use crate::plan::Plan;
use crate::scenario::{Scenario, ScenarioError};
use crate::sim::closed_loop::{LoopError, simulate};
use crate::sim::trace::Trace;
use ndo_smc_plant::NoiseTable;
use std::sync::Arc;

/// Why a profile cannot be recorded.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The scenario, preset or controller is refused.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The closed loop could not start.
    #[error(transparent)]
    Loop(#[from] LoopError),
}

/// Runs `profile` on robot preset `preset` of `scenario` with `controller`'s velocity law
/// for the profile's duration (its plant: terrain, sensors and motor as the scenario
/// sets them); returns the trace.
///
/// # Errors
/// [`RecordError`]: a preset or controller the scenario does not have, a model the
/// core's builders refuse, or a plant that does not start.
pub fn record(
    scenario: &Scenario,
    preset: &str,
    controller: Controller,
    profile: &Profile,
) -> Result<Trace, RecordError> {
    let mut scenario = scenario.clone();
    if !scenario.controllers.contains(&controller) {
        scenario.controllers.push(controller);
    }
    let plan = Plan::new(&scenario, &[preset.to_string()], &[controller])?;
    let Some(p) = plan.presets.first() else {
        return Err(ScenarioError::new("presets", format!("unknown preset `{preset}`")).into());
    };
    let Some((c, factory)) = p.laws.first() else {
        return Err(ScenarioError::new("controllers", "no controller selected").into());
    };
    let mut setup = p.setup.clone();
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // a positive count
    let steps = (profile.duration_s() / setup.period_s).round() as usize;
    setup.steps = steps;
    setup.noise = NoiseTable::new(setup.plant.seed, setup.period_s, steps);
    #[allow(clippy::cast_precision_loss, clippy::cast_possible_truncation)] // f32 references
    let w_ref: Arc<[[f32; 2]]> = (0..steps)
        .map(|k| profile.at(k as f64 * setup.period_s).map(|w| w as f32))
        .collect();
    let mut law = factory.instantiate_wheel_tracking(w_ref);
    Ok(simulate(&setup, law.as_mut(), c.has_observer())?)
}
