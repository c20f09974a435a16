//! Command-line arguments of `ndo-smc-sil` (also reached as `cargo xtask sil`).

use crate::controller::Controller;
use clap::Parser;
use std::path::PathBuf;

/// Reproduce the paper's results in simulation and report them honestly.
#[derive(Debug, Clone, PartialEq, Eq, Parser)]
#[command(name = "ndo-smc-sil", version, about)]
pub struct Cli {
    /// Output directory for metrics.json, traces, figures and report.md.
    #[arg(long, value_name = "DIR", default_value = "target/sil")]
    pub out: PathBuf,
    /// Exit non-zero if any claim of spec §6 or any agreement check fails.
    #[arg(long)]
    pub check: bool,
    /// Rewrite the committed golden traces from this run.
    #[arg(long)]
    pub bless: bool,
    /// Scenario file (TOML); default: the reference scenario of the spec.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Run only these controllers (repeatable); default: all.
    #[arg(long = "controller", value_name = "NAME", value_enum)]
    pub controllers: Vec<Controller>,
    /// Run only these robot presets (repeatable); default: all in the scenario.
    #[arg(long = "preset", value_name = "NAME")]
    pub presets: Vec<String>,
    /// Number of robustness-sweep runs.
    #[arg(long, value_name = "N", default_value_t = 200,
          value_parser = clap::value_parser!(u32).range(1..))]
    pub runs: u32,
    /// Skip the studies (noise, equal accuracy, robustness sweep).
    #[arg(long)]
    pub no_studies: bool,
    /// Skip the soak (`[soak]`) for this run.
    #[arg(long)]
    pub no_soak: bool,
    /// Skip the fault cases (`[[faults]]`) for this run.
    #[arg(long)]
    pub no_faults: bool,
    /// Also run every job again in sequence and check the traces are bit-identical to
    /// the parallel runs (a test does this on every `cargo xtask test`).
    #[arg(long)]
    pub scheduling_check: bool,
    /// Run only the soak (`[soak]`: an hour of closed loop with speed noise) and write
    /// soak.md and soak.json; with --check, fail if smc_ndo's soak checks fail.
    #[arg(long)]
    pub soak: bool,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(args: &[&str]) -> Result<Cli, clap::Error> {
        Cli::try_parse_from(std::iter::once("ndo-smc-sil").chain(args.iter().copied()))
    }

    #[test]
    fn defaults() {
        let c = parse(&[]).unwrap();
        assert_eq!(c.out, PathBuf::from("target/sil"));
        assert_eq!(c.runs, 200);
        assert!(!c.check && !c.bless && !c.no_studies && !c.soak);
        assert!(c.controllers.is_empty() && c.presets.is_empty() && c.scenario.is_none());
    }

    #[test]
    fn repeated_selections() {
        let c = parse(&[
            "--controller",
            "smc",
            "--controller",
            "smc_ndo_fixed",
            "--preset",
            "paper-table",
            "--runs",
            "7",
            "--out",
            "x",
            "--check",
            "--no-studies",
        ])
        .unwrap();
        assert_eq!(
            c.controllers,
            vec![Controller::Smc, Controller::SmcNdoFixed]
        );
        assert_eq!(c.presets, vec!["paper-table".to_string()]);
        assert_eq!(
            (c.runs, c.out, c.check, c.no_studies),
            (7, PathBuf::from("x"), true, true)
        );
    }

    #[test]
    fn bad_values_are_rejected_with_the_argument_named() {
        let e = parse(&["--controller", "lqr"]).unwrap_err().to_string();
        assert!(e.contains("--controller") && e.contains("smc_ndo"), "{e}");
        let e = parse(&["--runs", "0"]).unwrap_err().to_string();
        assert!(e.contains("--runs"), "{e}");
        assert!(parse(&["--runs", "-3"]).is_err());
    }
}
