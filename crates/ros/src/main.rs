//! `ndo-smc-ros`: see `docs/ros.md`.

use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = ndo_smc_ros::cli::Cli::parse();
    match ndo_smc_ros::app::run(&cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("ndo-smc-ros: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
