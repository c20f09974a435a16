//! `ndo-smc-sil` end to end: load the scenario, run every controller, check, study, write.

use crate::claims::Verdict;
use crate::cli::Cli;
use crate::metrics::MetricsConfig;
use crate::plan::Plan;
use crate::report::Report;
use crate::run::{Outcome, SilError, write_outputs};
use crate::scenario::Scenario;

/// See [`crate::run::run`].
pub(crate) fn run(cli: &Cli) -> Result<Outcome, SilError> {
    let scenario = match &cli.scenario {
        Some(file) => Scenario::from_file(file)?,
        None => Scenario::reference()?,
    };
    if cli.bless && cli.scenario.is_some() {
        return Err(SilError::BlessUserScenario);
    }
    let plan = Plan::new(&scenario, &cli.presets, &cli.controllers)?;
    let runs = plan.run_parallel()?;
    let cfg = MetricsConfig::default();
    let report = write_outputs(
        &cli.out,
        &runs,
        &scenario.plant.terrain,
        &cfg,
        &scenario.outputs,
        Report::default(),
    )?;
    let mut failures = Vec::new();
    for p in &report.presets {
        for c in &p.claims {
            if c.verdict == Verdict::Fails {
                failures.push(format!(
                    "{}: claim {} fails: {}",
                    p.preset, c.id, c.evidence
                ));
            }
        }
    }
    Ok(Outcome { report, failures })
}
