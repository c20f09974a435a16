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
    if let Some(Command::Tune(args)) = &cli.command {
        return match ndo_smc_sil::tune::job::tune(&args.request()) {
            Ok(outcome) => {
                print!("{}", outcome.summary);
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("ndo-smc-sil tune: error: {e}");
                ExitCode::FAILURE
            }
        };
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
