//! `ndo-smc-sil`: the SIL harness binary; all logic lives in the library.

use clap::Parser;
use ndo_smc_sil::cli::{Cli, Command};
use ndo_smc_sil::{report, run};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Some(Command::New(args)) = &cli.command {
        return match run::write_starter(args) {
            Ok(()) => {
                println!(
                    "wrote {}: run it with `cargo xtask sil --scenario {} --check`",
                    args.out.display(),
                    args.out.display()
                );
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("ndo-smc-sil new: error: {e}");
                ExitCode::FAILURE
            }
        };
    }
    if let Some(Command::BoardParams(args)) = &cli.command {
        return board_params(args);
    }
    let started = std::time::Instant::now();
    match run::run(&cli) {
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
    let source = format!("{source}, preset {}", args.preset);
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
