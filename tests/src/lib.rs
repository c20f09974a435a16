//! Integration tests of the whole stack (core + plant + SIL harness) on the reference
//! scenario of the spec; the tests are in `tests/tests/`. This library only shares the
//! one reference run between the tests of a binary.

use ndo_smc_sil::plan::Plan;
use ndo_smc_sil::plan::PresetRun;
use ndo_smc_sil::scenario::Scenario;
use ndo_smc_sil::verdict::metrics::ControllerMetrics;
use ndo_smc_sil::verdict::metrics::{Metrics, MetricsConfig};
use std::collections::BTreeMap;
use std::sync::OnceLock;

/// The reference scenario's plan, all presets and controllers.
pub fn reference_plan() -> &'static Plan {
    static PLAN: OnceLock<Plan> = OnceLock::new();
    PLAN.get_or_init(|| {
        let scenario = Scenario::reference().expect("the shipped reference scenario is valid");
        Plan::new(&scenario, &[], &[]).expect("empty selection is valid")
    })
}

/// The reference runs (on the rayon pool), computed once per test binary.
pub fn reference_runs() -> &'static [PresetRun] {
    static RUNS: OnceLock<Vec<PresetRun>> = OnceLock::new();
    RUNS.get_or_init(|| {
        reference_plan()
            .run_parallel()
            .expect("reference setup is valid")
    })
}

/// Metrics of the reference runs per preset name.
pub fn reference_metrics() -> &'static BTreeMap<String, ControllerMetrics> {
    static METRICS: OnceLock<BTreeMap<String, ControllerMetrics>> = OnceLock::new();
    METRICS.get_or_init(|| {
        reference_runs()
            .iter()
            .map(|run| {
                let m = run
                    .traces
                    .iter()
                    .map(|(c, t)| {
                        let m = Metrics::compute(t, &MetricsConfig::default())
                            .expect("40 s runs cover the window");
                        (*c, m)
                    })
                    .collect();
                (run.preset.clone(), m)
            })
            .collect()
    })
}
