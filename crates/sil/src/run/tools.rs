//! `identify` and `excite` from the command line: run, print a summary, exit code.

use crate::cli::{ExciteArgs, IdentifyArgs};
use crate::identify::command::{run_excite, run_identify};
use std::process::ExitCode;

/// Runs `ndo-smc-sil identify`, printing the summary table and the files written.
pub fn identify(args: &IdentifyArgs) -> ExitCode {
    match run_identify(&args.request()) {
        Ok(outcome) => {
            print!("{}", outcome.estimate.summary());
            for w in outcome.estimate.warnings() {
                eprintln!("ndo-smc-sil identify: warning: {w}");
            }
            if outcome.snippet.is_none() {
                println!(
                    "no robot snippet: give --geometry r,b (or --scenario FILE) for m, I and [robots.{}]",
                    args.name.as_deref().unwrap_or("identified")
                );
            }
            for f in &outcome.files {
                println!("wrote {}", f.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("ndo-smc-sil identify: error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Runs `ndo-smc-sil excite`, printing the files written.
pub fn excite(args: &ExciteArgs) -> ExitCode {
    match run_excite(&args.request()) {
        Ok(outcome) => {
            println!(
                "profile: {} rows, {:.1} s",
                outcome.profile_rows, outcome.duration_s
            );
            for f in &outcome.files {
                println!("wrote {}", f.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("ndo-smc-sil excite: error: {e}");
            ExitCode::FAILURE
        }
    }
}
