//! Runs scored: the metrics of recorded runs, once per trace, and of one fresh run.

use super::error::VerdictError;
use super::metrics::{ControllerMetrics, Metrics, MetricsConfig};
use crate::controller::Controller;
use crate::plan::PresetRun;
use crate::scenario::Scenario;
use crate::sim::closed_loop::{LoopSetup, simulate};
use crate::sim::law::LawFactory;
use std::collections::BTreeMap;

/// The metrics of every run of `scenario`, once per trace, per preset name (`t_conv`
/// against each controller's own Φ).
///
/// # Errors
/// [`VerdictError::Metrics`] naming the preset and controller of a trace too short for
/// the windows of `cfg`.
pub fn score_runs(
    runs: &[PresetRun],
    scenario: &Scenario,
    cfg: &MetricsConfig,
) -> Result<BTreeMap<String, ControllerMetrics>, VerdictError> {
    let mut out = BTreeMap::new();
    for run in runs {
        let mut m = ControllerMetrics::new();
        for (c, t) in &run.traces {
            let x = Metrics::compute(t, &cfg.for_controller(scenario, *c)).map_err(|source| {
                VerdictError::Metrics {
                    preset: run.preset.clone(),
                    controller: *c,
                    source,
                }
            })?;
            m.insert(*c, x);
        }
        out.insert(run.preset.clone(), m);
    }
    Ok(out)
}

/// Runs one controller on one setup and scores it.
pub fn score(
    setup: &LoopSetup,
    factory: &LawFactory,
    controller: Controller,
    preset: &str,
    cfg: &MetricsConfig,
) -> Result<Metrics, VerdictError> {
    let trace = simulate(
        setup,
        factory.instantiate().as_mut(),
        controller.has_observer(),
    )?;
    Metrics::compute(&trace, cfg).map_err(|source| VerdictError::Metrics {
        preset: preset.to_string(),
        controller,
        source,
    })
}
