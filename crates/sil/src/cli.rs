//! Command-line arguments of `ndo-smc-sil` (also reached as `cargo xtask sil`).

use crate::batch::Shard;
use crate::controller::Controller;
use crate::evaluate::Selection;
use clap::{Parser, Subcommand};
use std::path::PathBuf;

mod identify;
mod new;
pub use identify::{ExciteArgs, IdentifyArgs};
pub use new::{NewArgs, Points};

/// Reproduce the paper's results in simulation and report them honestly.
#[derive(Debug, Clone, PartialEq, Parser)]
#[command(
    name = "ndo-smc-sil",
    version,
    about,
    args_conflicts_with_subcommands = true
)]
pub struct Cli {
    /// Instead of a run: write a starter scenario.
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Output directory for metrics.json, traces, figures and report.md.
    #[arg(long, value_name = "DIR", default_value = "target/sil")]
    pub out: PathBuf,
    /// Exit non-zero if any claim of spec §6 or any agreement check fails.
    #[arg(long)]
    pub check: bool,
    /// Rewrite the committed golden traces from this run.
    #[arg(long)]
    pub bless: bool,
    /// The scenario, the controllers and presets run, and the sweep's run count.
    #[command(flatten)]
    pub selected: Selected,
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

/// What a run and `sweep` run: the scenario, its controllers and presets, and the sweep's
/// run count.
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct Selected {
    /// Scenario file (TOML); default: the reference scenario of the spec.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Run only these controllers (repeatable); default: all.
    #[arg(long = "controller", value_name = "NAME", value_enum)]
    pub controllers: Vec<Controller>,
    /// Run only these robot presets (repeatable); default: all in the scenario (the
    /// robustness sweep runs on the first).
    #[arg(long = "preset", value_name = "NAME")]
    pub presets: Vec<String>,
    /// Number of robustness-sweep runs (draws) in the whole sweep.
    #[arg(long, value_name = "N", default_value_t = 200,
          value_parser = clap::value_parser!(u32).range(1..))]
    pub runs: u32,
}

/// What `ndo-smc-sil` does besides a run.
#[derive(Debug, Clone, PartialEq, Subcommand)]
pub enum Command {
    /// Write a commented starter scenario for your robot and path that runs as written.
    New(NewArgs),
    /// Estimate the robot's nominal model (M_n, b_w, Coulomb friction) from a log.
    Identify(IdentifyArgs),
    /// Write the identification excitation profile and/or record a SIL log of it.
    Excite(ExciteArgs),
    /// Run only the robustness sweep (study 3), whole or one shard of a batch.
    Sweep(SweepArgs),
    /// Merge a sharded sweep's or evaluation's part files into the whole run's outputs.
    Merge(MergeArgs),
    /// Write a preset's robot and the scenario's smc_ndo gains as the board's parameter
    /// file (tables robot, motor, encoder, gains, observer), for `ndo-smc-ctl load FILE`.
    BoardParams(BoardParamsArgs),
    /// Tune one controller's gains on the scenario's `[tune]` ensemble (docs/tune.md).
    Tune(TuneArgs),
    /// Score one set of gains on the `[tune]` ensemble's members, whole or one shard.
    Evaluate(EvaluateArgs),
}

/// `ndo-smc-sil sweep`'s arguments.
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct SweepArgs {
    /// The scenario, the controllers and presets run, and the sweep's run count.
    #[command(flatten)]
    pub selected: Selected,
    /// Run only shard I of N (numbered from 0, as JOB_COMPLETION_INDEX or
    /// SLURM_ARRAY_TASK_ID with --array=0-(N-1)) and write sweep-part-I-of-N.json.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<Shard>,
    /// Output directory for sweep.json and sweep.md, or the part file.
    #[arg(long, value_name = "DIR", default_value = "target/sil")]
    pub out: PathBuf,
}

/// `ndo-smc-sil merge`'s arguments.
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct MergeArgs {
    /// The part files (sweep-part-I-of-N.json or evaluation-part-I-of-N.json, all of
    /// one batch), in any order.
    #[arg(value_name = "PARTS", required = true)]
    pub parts: Vec<PathBuf>,
    /// Output directory for sweep.json and sweep.md, or evaluation.json and evaluation.md.
    #[arg(long, value_name = "DIR", default_value = "target/sil")]
    pub out: PathBuf,
}

/// `ndo-smc-sil board-params`' arguments.
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct BoardParamsArgs {
    /// The scenario file (default: the reference scenario).
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// The robot: a `[robots.NAME]` table of the scenario or a built-in preset.
    #[arg(long, value_name = "NAME")]
    pub preset: String,
    /// The parameter file to write.
    #[arg(long, value_name = "FILE", default_value = "board.toml")]
    pub out: PathBuf,
    /// The smc_ndo gains from this gains file (as `tune` writes it) instead of the
    /// scenario's `[smc_ndo]`; its `[speed_estimator]` bandwidth, if any, goes into the
    /// board's `[encoder]` table.
    #[arg(long, value_name = "FILE")]
    pub gains: Option<PathBuf>,
}

/// `ndo-smc-sil tune`'s arguments.
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct TuneArgs {
    /// Scenario file with a `[tune]` section (default: the reference scenario, `[tune]` defaults).
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// The controller whose gains are tuned (smc_ndo, smc or pid; also pid_fwd, smc_ndo_fixed).
    #[arg(long, value_name = "NAME", value_enum)]
    pub controller: Controller,
    /// Seed of the ensemble draws (overrides `tune.seed`).
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Cost evaluations per weight (overrides `tune.evaluations`).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub evaluations: Option<u32>,
    /// Weight w of hf_u in the cost, repeatable: one search each (overrides `tune.weights`).
    #[arg(long = "weight", value_name = "W", value_parser = non_negative)]
    pub weights: Vec<f64>,
    /// White wheel-speed noise σ [rad/s] of every member (overrides `tune.noise_std_dev`).
    #[arg(long, value_name = "SIGMA", value_parser = non_negative)]
    pub noise_std_dev: Option<f64>,
    /// Output directory for gains.toml, tune.json and pareto.svg.
    #[arg(long, value_name = "DIR", default_value = "target/tune")]
    pub out: PathBuf,
}

fn non_negative(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!("`{s}` is not a finite number >= 0")),
    }
}

impl TuneArgs {
    /// The library's request for these arguments.
    pub fn request(&self) -> crate::tune::job::Request {
        crate::tune::job::Request {
            scenario: self.scenario.clone(),
            controller: self.controller,
            seed: self.seed,
            evaluations: self.evaluations.map(|n| n as usize),
            weights: self.weights.clone(),
            noise_std_dev: self.noise_std_dev,
            out: self.out.clone(),
        }
    }
}

/// `ndo-smc-sil evaluate`'s arguments.
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct EvaluateArgs {
    /// Scenario file with a `[tune]` section (default: the reference scenario, `[tune]` defaults).
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// The controller whose gains are scored.
    #[arg(long, value_name = "NAME", value_enum)]
    pub controller: Controller,
    /// A gains file as `tune` writes it (gains.toml); default: the scenario's own gains.
    #[arg(long, value_name = "FILE")]
    pub gains: Option<PathBuf>,
    /// The members scored: the tuning set, the held-out set, or both.
    #[arg(
        long = "set",
        value_name = "SET",
        value_enum,
        default_value = "held-out"
    )]
    pub selection: Selection,
    /// Score only shard I of N of the selected members (numbered from 0) and write
    /// evaluation-part-I-of-N.json.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<Shard>,
    /// Output directory for evaluation.json and evaluation.md, or the part file.
    #[arg(long, value_name = "DIR", default_value = "target/evaluate")]
    pub out: PathBuf,
}

impl EvaluateArgs {
    /// The library's request for these arguments.
    pub fn request(&self) -> crate::evaluate::Request {
        crate::evaluate::Request {
            scenario: self.scenario.clone(),
            controller: self.controller,
            gains: self.gains.clone(),
            selection: self.selection,
            shard: self.shard,
            out: self.out.clone(),
        }
    }
}

#[cfg(test)]
mod tests;
