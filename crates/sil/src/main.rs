//! `ndo-smc-sil`: the SIL harness binary; all logic lives in the library.

use clap::Parser;
use ndo_smc_sil::{cli::Cli, report, run};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run::run(&cli) {
        Ok(r) => {
            print!("{}", report::headline_table(&r));
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("ndo-smc-sil: error: {e}");
            ExitCode::FAILURE
        }
    }
}
