//! `ndo-smc-sil`: the SIL harness binary; all logic lives in the library.

use clap::Parser;
use ndo_smc_sil::batch::{BatchError, Written};
use ndo_smc_sil::cli::{Cli, Command};
use ndo_smc_sil::run::merge::MergedBatch;
use ndo_smc_sil::{evaluate, report, run, sweep};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match &cli.command {
        None => full_run(&cli),
        Some(Command::New(args)) => new_scenario(args),
        Some(Command::Identify(args)) => run::identify(args),
        Some(Command::Excite(args)) => run::excite(args),
        Some(Command::Sweep(args)) => sweep_command(args),
        Some(Command::Merge(args)) => merge_command(args),
        Some(Command::BoardParams(args)) => board_params(args),
        Some(Command::Tune(args)) => tune(args),
        Some(Command::Evaluate(args)) => evaluate_command(args),
    }
}

/// `ndo-smc-sil evaluate`: one set of gains scored on the ensemble, whole or one shard.
fn evaluate_command(args: &ndo_smc_sil::cli::EvaluateArgs) -> ExitCode {
    let request = args.request();
    let written =
        evaluate::prepare(&request).and_then(|p| evaluate::run(&p, request.shard, &request.out));
    report_evaluation("evaluate", written)
}

fn report_evaluation(command: &str, written: Result<evaluate::Written, BatchError>) -> ExitCode {
    let mm = |v: Option<f64>| v.map_or("—".into(), |x| format!("{:.4} mm", x * 1e3));
    let nm = |v: Option<f64>| v.map_or("—".into(), |x| format!("{x:.4} N m"));
    report_batch(
        command,
        written,
        |s| {
            format!(
                "{}: {} members, mean dev_rms {}, mean hf_u {}, {} violating",
                s.set.name(),
                s.members,
                mm(s.dev_rms_mean),
                nm(s.hf_u_mean),
                s.violations
            )
        },
        |w| {
            format!(
                "members {}..{}, {} selected",
                w.items.start, w.items.end, w.total
            )
        },
    )
}

/// Prints what a batch command wrote (a line per summary row, then the files and the
/// items), or its error.
fn report_batch<S>(
    command: &str,
    written: Result<Written<S>, BatchError>,
    row: impl Fn(&S) -> String,
    items: impl Fn(&Written<S>) -> String,
) -> ExitCode {
    match written {
        Ok(w) => {
            for s in &w.summary {
                println!("{}", row(s));
            }
            let files: Vec<String> = w.files.iter().map(|f| f.display().to_string()).collect();
            println!("wrote {} ({})", files.join(", "), items(&w));
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("ndo-smc-sil {command}: error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// `ndo-smc-sil tune`: gains tuned on the scenario's ensemble.
fn tune(args: &ndo_smc_sil::cli::TuneArgs) -> ExitCode {
    match ndo_smc_sil::tune::job::tune(&args.request()) {
        Ok(outcome) => {
            print!("{}", outcome.summary);
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("ndo-smc-sil tune: error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// `ndo-smc-sil new`: a starter scenario.
fn new_scenario(args: &ndo_smc_sil::cli::NewArgs) -> ExitCode {
    match run::write_starter(args) {
        Ok(()) => {
            println!(
                "wrote {}: run it with `ndo-smc-sil --scenario {} --check` \
                 (from the repository: `cargo xtask sil --scenario {} --check`)",
                args.out.display(),
                args.out.display(),
                std::path::absolute(&args.out)
                    .unwrap_or_else(|_| args.out.clone())
                    .display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("ndo-smc-sil new: error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// `ndo-smc-sil` without a subcommand: the harness run.
fn full_run(cli: &Cli) -> ExitCode {
    let started = std::time::Instant::now();
    match run::run(cli) {
        Ok(outcome) => {
            if !outcome.report.presets.is_empty() {
                print!("{}", report::headline_table(&outcome.report));
            }
            print!("{}", outcome.phases.terminal());
            if let Some(s) = &outcome.soak {
                print!(
                    "{}",
                    report::soak::summary(s, &outcome.report.known_deviations)
                );
            }
            println!(
                "wrote {} in {:.1} s (report.md has the claims, checks, studies and budget)",
                cli.out.display(),
                started.elapsed().as_secs_f64()
            );
            for f in &outcome.failures {
                eprintln!("ndo-smc-sil: {f}");
            }
            if cli.check && !outcome.failures.is_empty() {
                eprintln!(
                    "ndo-smc-sil: --check: {} failure(s)",
                    outcome.failures.len()
                );
                ExitCode::FAILURE
            } else {
                ExitCode::SUCCESS
            }
        }
        Err(e) => {
            eprintln!("ndo-smc-sil: error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// `ndo-smc-sil sweep`: the robustness sweep alone, whole or one shard.
fn sweep_command(args: &ndo_smc_sil::cli::SweepArgs) -> ExitCode {
    let s = &args.selected;
    let written =
        sweep::prepare(s.scenario.as_deref(), &s.presets, &s.controllers).and_then(|plan| {
            for w in &plan.warnings {
                eprintln!("ndo-smc-sil sweep: warning: {w}");
            }
            sweep::run(&plan, s.runs as usize, args.shard, &args.out)
        });
    report_written("sweep", written)
}

/// `ndo-smc-sil merge`: a sharded sweep's or evaluation's parts into the whole outputs.
fn merge_command(args: &ndo_smc_sil::cli::MergeArgs) -> ExitCode {
    match run::merge::merge(&args.parts, &args.out) {
        Ok(MergedBatch::Sweep(w)) => report_written("merge", Ok(w)),
        Ok(MergedBatch::Evaluation(w)) => report_evaluation("merge", Ok(w)),
        Err(e) => {
            eprintln!("ndo-smc-sil merge: error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn report_written(command: &str, written: Result<sweep::Written, BatchError>) -> ExitCode {
    report_batch(
        command,
        written,
        |s| {
            format!(
                "{}: dev_max median {:.3} mm, p95 {:.3} mm; {:.1} % of runs under the limit",
                s.controller,
                s.dev_max_median * 1e3,
                s.dev_max_p95 * 1e3,
                s.under_limit * 100.0
            )
        },
        |w| format!("runs {}..{} of {}", w.items.start, w.items.end, w.total),
    )
}

/// `ndo-smc-sil board-params`: the board parameter file of a scenario's preset.
fn board_params(args: &ndo_smc_sil::cli::BoardParamsArgs) -> ExitCode {
    let (scenario, source) = match &args.scenario {
        Some(file) => match ndo_smc_sil::scenario::Scenario::from_file(file) {
            Ok(s) => (s, file.display().to_string()),
            Err(e) => {
                eprintln!("ndo-smc-sil board-params: error: {e}");
                return ExitCode::FAILURE;
            }
        },
        None => match ndo_smc_sil::scenario::Scenario::reference() {
            Ok(s) => (s, "the reference scenario".to_owned()),
            Err(e) => {
                eprintln!("ndo-smc-sil board-params: error: {e}");
                return ExitCode::FAILURE;
            }
        },
    };
    let mut scenario = scenario;
    let mut source = format!("{source}, preset {}", args.preset);
    if let Some(gains) = &args.gains {
        // Checked as `evaluate --gains` reads it: only an [smc_ndo] table and its
        // [speed_estimator] (the bandwidth tuned with the gains), every value valid.
        let tuned = evaluate::gains::apply(
            &mut scenario,
            gains,
            ndo_smc_sil::controller::Controller::SmcNdo,
        );
        match tuned {
            Ok(()) => {}
            Err(e) => {
                eprintln!("ndo-smc-sil board-params: error: --gains: {e}");
                return ExitCode::FAILURE;
            }
        }
        source = format!("{source}, smc_ndo gains from {}", gains.display());
    }
    match ndo_smc_sil::export::board::write(&scenario, &args.preset, &source, &args.out) {
        Ok(_) => {
            println!(
                "wrote {}: load it with `ndo-smc-ctl load {}`",
                args.out.display(),
                args.out.display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("ndo-smc-sil board-params: error: {e}");
            ExitCode::FAILURE
        }
    }
}
