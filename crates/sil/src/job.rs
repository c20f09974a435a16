//! `ndo-smc-sil` end to end: load the scenario, run every controller, check, study, write.

use crate::agreement::{self, Check};
use crate::budget;
use crate::claims::{self, ControllerMetrics};
use crate::cli::Cli;
use crate::controller::Controller;
use crate::fault_run;
use crate::firmware_faults;
use crate::golden::{self, GoldenError};
use crate::metrics::{Metrics, MetricsConfig};
use crate::output::write_atomic;
use crate::plan::Plan;
use crate::replay;
use crate::report::Report;
use crate::run::{Outcome, PresetRun, SilError, write_outputs};
use crate::scenario::Scenario;
use crate::soak;
use crate::studies;
use std::collections::BTreeMap;
use std::fmt::Write;
use std::time::Instant;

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
    if cli.soak {
        return soak_only(cli, &plan);
    }
    let cfg = MetricsConfig::default();
    let mut clock = Phases::default();

    let runs = plan.run_parallel()?;
    let parallel_s = clock.lap(format!(
        "{} closed-loop runs on the rayon pool",
        plan.jobs().len()
    ));
    let metrics = metrics_of(&runs, &cfg)?;
    clock.lap("metrics of those runs".to_string());

    let mut checks = fixed_point_checks(&runs, &metrics);
    checks.extend(golden_checks(&runs, cli.bless, cli.scenario.is_none())?);
    clock.lap("f32 vs fixed point and golden checks".to_string());
    let sequential = plan.run_sequential()?;
    let sequential_s = clock.lap("the same runs in sequence (scheduling check)".to_string());
    checks.extend(scheduling_checks(&runs, &sequential));

    let mut agreement = agreement::markdown(&checks);
    let golden_note = if cli.scenario.is_some() {
        "not checked: they belong to the reference scenario, and this run used --scenario"
    } else {
        "every 10th period of the first 5 s, per-signal absolute tolerances (`docs/sil.md`); \
         `cargo xtask sil --bless` rewrites them"
    };
    let _ = writeln!(
        agreement,
        "\nGolden traces: {golden_note}. Simulation time of the {} runs: {:.3} s on the rayon \
         pool, {:.3} s in sequence.",
        plan.jobs().len(),
        parallel_s,
        sequential_s
    );

    let studies = if cli.no_studies {
        "_Skipped (`--no-studies`)._".to_string()
    } else {
        run_studies(&plan, &metrics, cli.runs as usize, &cfg, &mut clock)?
    };

    let fault_controllers = &scenario.fault_controllers;
    let faults = fault_run::run_faults(&plan, fault_controllers)?;
    let fault_runs = faults.len()
        + plan
            .presets
            .iter()
            .map(|p| {
                p.laws
                    .iter()
                    .filter(|(c, _)| fault_controllers.contains(c))
                    .count()
            })
            .sum::<usize>();
    clock.lap(format!("fault cases ({fault_runs} runs)"));
    let soak = soak::run_soak(&plan, &scenario.soak)?;
    clock.lap("soak".to_string());

    let cycle_budget = cycle_budget(&plan)?;
    clock.lap("host timing of every control step (budget)".to_string());
    if scenario.outputs.replay {
        write_replay(cli, &plan)?;
        clock.lap("replay files (runs again, recording)".to_string());
    }

    let report = write_outputs(
        &cli.out,
        &runs,
        &scenario.plant.terrain,
        &cfg,
        &scenario.outputs,
        Report {
            agreement: Some(agreement),
            studies: Some(studies),
            faults: Some(format!(
                "{}\n{}",
                fault_run::faults_markdown(&faults),
                firmware_faults::markdown(
                    &scenario.firmware.faults_dir,
                    &firmware_faults::read_dir(&scenario.firmware.faults_dir)
                )
            )),
            soak: soak.as_ref().map(soak::soak_markdown),
            cycle_budget: Some(cycle_budget),
            run_time: Some(clock.markdown()),
            known_deviations: scenario.known_deviations.clone(),
            ..Report::default()
        },
    )?;
    write_atomic(
        &cli.out.join("faults.json"),
        fault_run::faults_json(&faults)?.as_bytes(),
    )?;
    if let Some(s) = &soak {
        write_atomic(&cli.out.join("soak.json"), soak::soak_json(s)?.as_bytes())?;
    }
    let mut failures = fault_run::check_failures(&faults, &scenario.known_deviations);
    if let Some(s) = &soak {
        failures.extend(s.check_failures(&scenario.known_deviations));
    }
    for p in &report.presets {
        for c in &p.claims {
            if let Some(f) = claims::check_failure(&p.preset, c, &scenario.known_deviations) {
                failures.push(f);
            }
        }
    }
    for c in checks.iter().filter(|c| !c.passed) {
        failures.push(format!("check {} fails: {}", c.name, c.detail));
    }
    Ok(Outcome {
        report,
        failures,
        soak,
    })
}

/// `--soak`: the soak alone, written as soak.md and soak.json.
fn soak_only(cli: &Cli, plan: &Plan) -> Result<Outcome, SilError> {
    let soak = soak::run_soak(plan, &plan.scenario.soak)?;
    let mut failures = Vec::new();
    let body = match &soak {
        Some(s) => {
            write_atomic(&cli.out.join("soak.json"), soak::soak_json(s)?.as_bytes())?;
            failures = s.check_failures(&plan.scenario.known_deviations);
            soak::soak_markdown(s)
        }
        None => crate::report::PLACEHOLDER.to_string(),
    };
    write_atomic(
        &cli.out.join("soak.md"),
        format!("# Soak\n\n{body}").as_bytes(),
    )?;
    Ok(Outcome {
        report: Report {
            soak: Some(body),
            ..Report::default()
        },
        failures,
        soak,
    })
}

/// Wall time per phase of the job, for the report.
#[derive(Debug)]
struct Phases {
    last: Instant,
    laps: Vec<(String, f64)>,
}

impl Default for Phases {
    fn default() -> Self {
        Self {
            last: Instant::now(),
            laps: Vec::new(),
        }
    }
}

impl Phases {
    /// Ends a phase named `what`; returns its duration \[s\].
    fn lap(&mut self, what: String) -> f64 {
        let now = Instant::now();
        let s = (now - self.last).as_secs_f64();
        self.last = now;
        self.laps.push((what, s));
        s
    }

    fn markdown(&self) -> String {
        let mut md = String::from(
            "Wall time of this run's phases on this machine (before the output files, whose \
             writing time `ndo-smc-sil` prints on the terminal):\n\n| phase | s |\n|---|---:|\n",
        );
        for (what, s) in &self.laps {
            let _ = writeln!(md, "| {what} | {s:.3} |");
        }
        let total: f64 = self.laps.iter().map(|(_, s)| s).sum();
        let _ = writeln!(md, "| **total** | **{total:.3}** |");
        md
    }
}

fn metrics_of(
    runs: &[PresetRun],
    cfg: &MetricsConfig,
) -> Result<BTreeMap<String, ControllerMetrics>, SilError> {
    let mut out = BTreeMap::new();
    for run in runs {
        let mut m = ControllerMetrics::new();
        for (c, t) in &run.traces {
            let x = Metrics::compute(t, cfg).map_err(|source| SilError::Metrics {
                preset: run.preset.clone(),
                controller: *c,
                source,
            })?;
            m.insert(*c, x);
        }
        out.insert(run.preset.clone(), m);
    }
    Ok(out)
}

fn fixed_point_checks(
    runs: &[PresetRun],
    metrics: &BTreeMap<String, ControllerMetrics>,
) -> Vec<Check> {
    let mut checks = Vec::new();
    for run in runs {
        let (Some(a), Some(b)) = (
            run.traces.get(&Controller::SmcNdo),
            run.traces.get(&Controller::SmcNdoFixed),
        ) else {
            continue;
        };
        let m = &metrics[&run.preset];
        let agr = agreement::fixed_vs_f32(
            a,
            b,
            m[&Controller::SmcNdo].dev_rms,
            m[&Controller::SmcNdoFixed].dev_rms,
        );
        checks.push(Check {
            name: format!("`{}`: smc_ndo (f32) vs smc_ndo_fixed (Q16.16)", run.preset),
            passed: agr.passed(),
            detail: agr.detail(),
        });
    }
    checks
}

fn golden_checks(runs: &[PresetRun], bless: bool, reference: bool) -> Result<Vec<Check>, SilError> {
    let mut checks = Vec::new();
    if !reference {
        return Ok(checks);
    }
    let dir = golden::default_golden_dir();
    for run in runs {
        for (c, trace) in &run.traces {
            let path = golden::golden_path(&dir, &run.preset, c.name());
            let name = format!("`{}`/`{c}` vs golden trace", run.preset);
            if bless {
                golden::bless(&path, trace)?;
                checks.push(Check {
                    name,
                    passed: true,
                    detail: format!("blessed: {} rewritten", path.display()),
                });
                continue;
            }
            let check = match golden::check(&path, trace) {
                Ok(diff) => Check {
                    name,
                    passed: diff.is_clean(),
                    detail: diff.to_string(),
                },
                Err(e @ GoldenError::Missing(_)) => Check {
                    name,
                    passed: false,
                    detail: e.to_string(),
                },
                Err(e) => return Err(e.into()),
            };
            checks.push(check);
        }
    }
    Ok(checks)
}

fn scheduling_checks(parallel: &[PresetRun], sequential: &[PresetRun]) -> Vec<Check> {
    let mut differences = Vec::new();
    let mut count = 0;
    for (p, s) in parallel.iter().zip(sequential) {
        for (c, t) in &p.traces {
            count += 1;
            match s.traces.get(c) {
                Some(u) => {
                    if let Some(d) = agreement::first_difference(t, u) {
                        differences.push(format!("{}/{c}: {d}", p.preset));
                    }
                }
                None => differences.push(format!("{}/{c}: missing in sequence", p.preset)),
            }
        }
    }
    vec![Check {
        name: "parallel (rayon) = sequential runs, bit for bit".to_string(),
        passed: differences.is_empty(),
        detail: if differences.is_empty() {
            format!("all {count} traces bit-identical in every column")
        } else {
            differences.join("; ")
        },
    }]
}

fn run_studies(
    plan: &Plan,
    clean: &BTreeMap<String, ControllerMetrics>,
    runs: usize,
    cfg: &MetricsConfig,
    clock: &mut Phases,
) -> Result<String, SilError> {
    let s = &plan.scenario.studies;
    let mut md = String::new();
    let noisy = studies::noise_study(plan, s.noise_std_dev, s.noise_seed, cfg)?;
    md.push_str(&studies::noise_markdown(s.noise_std_dev, clean, &noisy));
    clock.lap("study 1: measurement noise".to_string());
    let searches = studies::equal_accuracy(
        plan,
        s.target_dev_rms,
        s.max_switching_gain,
        (s.noise_std_dev, s.noise_seed),
        cfg,
    )?;
    md.push_str(&studies::equal_accuracy_markdown(
        s.target_dev_rms,
        s.max_switching_gain,
        &searches,
    ));
    let evaluations: usize = searches.iter().map(|g| g.evaluations).sum();
    clock.lap(format!("study 2: equal accuracy ({evaluations} runs)"));
    let (draws, summaries) = studies::sweep(plan, runs, cfg)?;
    clock.lap(format!(
        "study 3: robustness sweep ({} runs)",
        runs * plan.presets.first().map_or(0, |p| p.laws.len())
    ));
    if let Some(p) = plan.presets.first() {
        md.push_str(&studies::sweep_markdown(
            &p.name, &s.sweep, &draws, &summaries,
        ));
    }
    Ok(md)
}

fn cycle_budget(plan: &Plan) -> Result<String, SilError> {
    let mut host = Vec::new();
    if let Some(p) = plan.presets.first() {
        for (c, f) in &p.laws {
            host.push(budget::time_control_steps(&p.setup, f, *c)?);
        }
    }
    let b = &plan.scenario.budget;
    Ok(budget::markdown(
        b,
        plan.scenario.run.period_s,
        &host,
        &budget::read_counts(&b.counts_file),
    ))
}

/// `<out>/replay/<preset>-<controller>.bin` for every run, plus `index.json`.
fn write_replay(cli: &Cli, plan: &Plan) -> Result<(), SilError> {
    let dir = cli.out.join("replay");
    let mut index = serde_json::Map::new();
    for p in &plan.presets {
        for (c, f) in &p.laws {
            let (_, records) = replay::record_controller_inputs(
                &p.setup,
                f.instantiate().as_mut(),
                c.has_observer(),
            )?;
            let file = format!("{}-{c}.bin", p.name);
            write_atomic(&dir.join(&file), &replay::encode(&records))?;
            index.insert(
                file,
                serde_json::json!({
                    "preset": p.name,
                    "controller": c.name(),
                    "records": records.len(),
                    "record_bytes": replay::RECORD_BYTES,
                    "period_s": p.setup.period_s,
                }),
            );
        }
    }
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "format": "ndo-smc-sil replay v1: headerless little-endian f32 records, fields as in docs/sil.md",
        "fields": replay::INPUT_FIELDS
            .iter()
            .chain(replay::OUTPUT_FIELDS.iter())
            .chain(["sat_r", "sat_l"].iter())
            .collect::<Vec<_>>(),
        "files": index,
    }))?;
    write_atomic(&dir.join("index.json"), json.as_bytes())?;
    Ok(())
}
