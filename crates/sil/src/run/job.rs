//! `ndo-smc-sil` end to end, one named step after another.

use super::phases::Phases;
use super::{Outcome, SilError, prepare};
use crate::cli::Cli;
use crate::output::write_atomic;
use crate::plan::{Plan, PresetRun};
use crate::progress;
use crate::report::{
    self, PresetReport, Report, agreement as agreement_md, faults as faults_md,
    firmware as firmware_md, soak as soak_md, studies as studies_md, write,
};
use crate::scenario::StudiesSection;
use crate::verdict::metrics::{ControllerMetrics, MetricsConfig};
use crate::verdict::{
    Finding, agreement, budget, claims, criteria, faults, firmware, golden, rejected, score, soak,
    studies, unexpected,
};
use std::collections::BTreeMap;
use std::fmt::Write;

/// Runs the harness for parsed arguments: everything `cargo xtask sil` does.
pub fn run(cli: &Cli) -> Result<Outcome, SilError> {
    let plan = prepare(cli)?;
    for w in &plan.warnings {
        eprintln!("ndo-smc-sil: warning: {w}");
    }
    if cli.soak {
        return soak_only(cli, &plan);
    }
    let cfg = MetricsConfig::default();
    let mut clock = Phases::default();

    let runs = runs_with_progress(&plan)?;
    let runs_s = clock.lap(format!(
        "{} closed-loop runs on the rayon pool",
        plan.jobs().len()
    ));
    let metrics = score::score_runs(&runs, &plan.scenario, &cfg)?;
    clock.lap("metrics of those runs");
    let blind = rejected::findings(&runs);
    for f in blind.iter().filter(|f| !f.detail.starts_with("none")) {
        if let (Some(p), Some(c)) = (&f.preset, f.controller) {
            eprintln!(
                "ndo-smc-sil: warning: {p}/{c}: the controller rejected its inputs in {}",
                f.detail
            );
        }
    }

    let on_counts = plan.scenario.estimator().is_some();
    let mut agreement = agreement_findings(cli, &runs, &metrics, on_counts)?;
    clock.lap("f32 vs fixed point and golden checks");
    if cli.scheduling_check {
        agreement.push(scheduling_finding(&plan, &runs)?);
        clock.lap("the same runs in sequence (scheduling check)");
    }
    let agreement_section = agreement_markdown(cli, &plan, &agreement, runs_s);

    let scenario = &plan.scenario;
    let studies = match &scenario.studies {
        _ if cli.no_studies => "_Skipped (`--no-studies`)._".to_string(),
        None => "_The scenario has no `[studies]`._".to_string(),
        Some(s) => run_studies(
            &plan,
            s,
            &metrics,
            cli.selected.runs as usize,
            &cfg,
            &mut clock,
        )?,
    };

    let fault_outcomes = if cli.no_faults || scenario.faults.is_empty() {
        Vec::new()
    } else {
        let o = faults::run_faults(&plan, &scenario.fault_controllers)?;
        clock.lap(format!("fault cases ({} runs)", fault_runs(&plan, &o)));
        o
    };
    let soak = match &scenario.soak {
        Some(s) if !cli.no_soak => {
            let r = soak::run_soak(&plan, s)?;
            clock.lap("soak");
            r
        }
        _ => None,
    };

    let (cycle_budget, budget_summary) = cycle_budget(&plan)?;
    clock.lap("host timing of every control step (budget)");
    if scenario.outputs.replay {
        write::write_replay(&cli.out, &plan)?;
        clock.lap("replay files (runs again, recording)");
    }

    let mut findings = blind;
    findings.extend(criteria::findings(scenario, &metrics));
    findings.extend(agreement);
    findings.extend(faults::findings(&fault_outcomes));
    if let Some(s) = &soak {
        findings.extend(s.findings());
    }
    let firmware_dir = &scenario.firmware.faults_dir;
    let sections = Report {
        presets: preset_reports(&metrics, scenario.paper_claims),
        agreement: Some(agreement_section),
        studies: Some(studies),
        faults: Some(format!(
            "{}\n{}",
            if cli.no_faults {
                "_Skipped (`--no-faults`)._\n".to_string()
            } else {
                faults_md::faults_markdown(&fault_outcomes, &scenario.known_deviations)
            },
            firmware_md::markdown(firmware_dir, &firmware::read_dir(firmware_dir))
        )),
        soak: Some(match &soak {
            Some(s) => soak_md::soak_markdown(s, &scenario.known_deviations),
            None if cli.no_soak => "_Skipped (`--no-soak`)._".to_string(),
            None => "_The scenario has no `[soak]`._".to_string(),
        }),
        cycle_budget: Some(cycle_budget),
        budget_summary: Some(budget_summary),
        run_time: Some(clock.markdown()),
        known_deviations: scenario.known_deviations.clone(),
        findings,
    };
    let report = write::write_outputs(
        &cli.out,
        &runs,
        &scenario.plant.terrain,
        &scenario.outputs,
        sections,
    )?;
    write_atomic(
        &cli.out.join("faults.json"),
        faults_md::faults_json(&fault_outcomes)?.as_bytes(),
    )?;
    if let Some(s) = &soak {
        write_atomic(
            &cli.out.join("soak.json"),
            soak_md::soak_json(s)?.as_bytes(),
        )?;
    }
    clock.lap("output files (traces, figures, JSON, report.md)");
    let all: Vec<Finding> = report.all_findings().cloned().collect();
    Ok(Outcome {
        failures: unexpected(&all, &scenario.known_deviations),
        report,
        soak,
        phases: clock,
    })
}

/// [`Plan::run_parallel`] with a progress bar.
fn runs_with_progress(plan: &Plan) -> Result<Vec<PresetRun>, SilError> {
    let bar = progress::bar(plan.jobs().len() as u64, "runs");
    let runs = plan.run_parallel_with(&|| bar.inc(1))?;
    bar.finish_and_clear();
    Ok(runs)
}

/// Per preset: its metrics and, when the scenario judges them, the paper's claims.
fn preset_reports(
    metrics: &BTreeMap<String, ControllerMetrics>,
    paper_claims: bool,
) -> Vec<PresetReport> {
    metrics
        .iter()
        .map(|(preset, m)| PresetReport {
            preset: preset.clone(),
            metrics: m.clone(),
            claims: if paper_claims {
                claims::evaluate(preset, m)
            } else {
                Vec::new()
            },
            figures: Vec::new(),
        })
        .collect()
}

/// f32 vs fixed point on every preset (`on_counts`: read through a speed estimator),
/// and the golden traces for the reference scenario.
fn agreement_findings(
    cli: &Cli,
    runs: &[PresetRun],
    metrics: &BTreeMap<String, ControllerMetrics>,
    on_counts: bool,
) -> Result<Vec<Finding>, SilError> {
    let mut out = agreement::fixed_point_findings(runs, metrics, on_counts);
    if cli.selected.scenario.is_none() {
        out.extend(agreement::golden_findings(
            runs,
            &golden::default_golden_dir(),
            cli.bless,
        )?);
    }
    Ok(out)
}

/// `--scheduling-check`: the same runs one after the other, bit-identical to the pool's.
fn scheduling_finding(plan: &Plan, parallel: &[PresetRun]) -> Result<Finding, SilError> {
    let sequential = plan.run_sequential()?;
    let mut differences = Vec::new();
    let mut count = 0;
    for (p, s) in parallel.iter().zip(&sequential) {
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
    let detail = if differences.is_empty() {
        format!("all {count} traces bit-identical in every column")
    } else {
        differences.join("; ")
    };
    Ok(Finding::new(
        "agreement.scheduling",
        "parallel (rayon) = sequential runs, bit for bit",
        differences.is_empty(),
    )
    .with_detail(detail))
}

fn agreement_markdown(cli: &Cli, plan: &Plan, checks: &[Finding], runs_s: f64) -> String {
    let mut md = agreement_md::markdown(checks);
    let golden_note = if cli.selected.scenario.is_some() {
        "not checked: they belong to the reference scenario, and this run used --scenario"
    } else {
        "every 10th period of the first 5 s, per-signal absolute tolerances (`docs/sil.md`); \
         `cargo xtask sil --bless` rewrites them"
    };
    let _ = writeln!(
        md,
        "\nGolden traces: {golden_note}. Simulation time of the {} runs: {runs_s:.3} s on the \
         rayon pool. That the pool's scheduling changes no bit is a test \
         (`tests/tests/agreement.rs`; `--scheduling-check` adds it to a run).",
        plan.jobs().len(),
    );
    md
}

/// Closed-loop runs of the fault cases: one per case, plus one fault-free run, for each
/// fault controller the plan runs on each preset.
fn fault_runs(plan: &Plan, outcomes: &[faults::FaultOutcome]) -> usize {
    let controllers = &plan.scenario.fault_controllers;
    outcomes.len()
        + plan
            .presets
            .iter()
            .map(|p| {
                p.laws
                    .iter()
                    .filter(|(c, _)| controllers.contains(c))
                    .count()
            })
            .sum::<usize>()
}

/// `--soak`: the soak alone, written as soak.md and soak.json.
fn soak_only(cli: &Cli, plan: &Plan) -> Result<Outcome, SilError> {
    let Some(section) = &plan.scenario.soak else {
        return Err(SilError::Scenario(crate::scenario::ScenarioError::new(
            "soak",
            "--soak: the scenario has no [soak] section",
        )));
    };
    let mut clock = Phases::default();
    let soak = soak::run_soak(plan, section)?;
    clock.lap("soak");
    let mut failures = Vec::new();
    let body = match &soak {
        Some(s) => {
            write_atomic(
                &cli.out.join("soak.json"),
                soak_md::soak_json(s)?.as_bytes(),
            )?;
            failures = unexpected(&s.findings(), &plan.scenario.known_deviations);
            soak_md::soak_markdown(s, &plan.scenario.known_deviations)
        }
        None => report::PLACEHOLDER.to_string(),
    };
    write_atomic(
        &cli.out.join("soak.md"),
        format!("# Soak\n\n{body}").as_bytes(),
    )?;
    Ok(Outcome {
        report: Report {
            soak: Some(body),
            known_deviations: plan.scenario.known_deviations.clone(),
            ..Report::default()
        },
        failures,
        soak,
        phases: clock,
    })
}

fn run_studies(
    plan: &Plan,
    s: &StudiesSection,
    clean: &BTreeMap<String, ControllerMetrics>,
    runs: usize,
    cfg: &MetricsConfig,
    clock: &mut Phases,
) -> Result<String, SilError> {
    let mut md = String::new();
    let noisy = studies::noise_study(plan, s.noise_std_dev, s.noise_seed, cfg)?;
    md.push_str(&studies_md::noise_markdown(s.noise_std_dev, clean, &noisy));
    clock.lap("study 1: measurement noise");
    let searches = studies::equal_accuracy(
        plan,
        s.target_dev_rms,
        s.max_switching_gain,
        (s.noise_std_dev, s.noise_seed),
        cfg,
    )?;
    md.push_str(&studies_md::equal_accuracy_markdown(
        s.target_dev_rms,
        s.max_switching_gain,
        &searches,
    ));
    let evaluations: usize = searches.iter().map(|g| g.evaluations).sum();
    clock.lap(format!("study 2: equal accuracy ({evaluations} runs)"));
    let (draws, summaries) = studies::sweep(plan, &s.sweep, runs, cfg)?;
    clock.lap(format!(
        "study 3: robustness sweep ({} runs)",
        runs * plan.presets.first().map_or(0, |p| p.laws.len())
    ));
    if let Some(p) = plan.presets.first() {
        md.push_str(&studies_md::sweep_markdown(
            &p.name, &s.sweep, &draws, &summaries,
        ));
    }
    Ok(md)
}

/// The Cycle-time budget section and its line for the Summary.
fn cycle_budget(plan: &Plan) -> Result<(String, String), SilError> {
    let mut host = Vec::new();
    if let Some(p) = plan.presets.first() {
        for (c, f) in &p.laws {
            host.push(budget::time_control_steps(&p.setup, f, *c)?);
        }
    }
    let b = &plan.scenario.budget;
    let period_s = plan.scenario.run.period_s;
    let counts = budget::read_counts(&b.counts_file);
    let budget = report::budget::Budget {
        section: b,
        period_s,
        host: &host,
        counts: &counts,
    };
    Ok((budget.markdown(), budget.summary()))
}
