//! Host side of the processor-in-the-loop runs on QEMU.
//!
//! ```text
//! ndo-smc-pil-host replay    --board B --image ELF [--controller C]... [--inputs reference|corners]
//!                            [--sil-replay FILE.bin] [--plugin SO] [--work DIR] [--budget TOML]
//! ndo-smc-pil-host lockstep  --board B --image ELF [--controller C]... [--steps N]
//!                            [--metrics-only yes] [--encoder COUNTS_PER_REV]
//! ndo-smc-pil-host budget    --m4 ELF --m4-micromath ELF --m0 ELF --plugin SO
//!                            --budget TOML --out JSON [--work DIR]
//! ndo-smc-pil-host calibrate --board B --image ELF --plugin SO [--work DIR]
//! ndo-smc-pil-host systick   --board B --image ELF
//! ndo-smc-pil-host watchdog  --image ELF [--budget TOML] [--record JSON]   (mps2-an386)
//! ndo-smc-pil-host flood     --board B --image ELF --plugin SO --budget TOML [--work DIR]
//!                            [--record JSON]
//! ndo-smc-pil-host run       --board B --image ELF [--needle TEXT] -- MODE ARGS…
//! ndo-smc-pil-host expect-failure --needle TEXT -- COMMAND ARGS…
//! ```
//!
//! `B` is `mps2-an386` or `microbit`; `C` a controller of the SIL reference scenario
//! (`pid`, `pid_fwd`, `smc`, `smc_ndo`, `smc_ndo_fixed`; default: all). Exit status 0
//! means the check passed. `--record JSON` (flood, watchdog) also writes the check's
//! fault cases, passed or not, for the SIL report (`record`).

mod board;
mod budget;
mod calibrate;
mod estimator;
mod flood;
mod image;
mod inputs;
mod lockstep;
mod period;
mod record;
mod reference;
mod replay;
mod stack;
mod stats;
mod systick;
mod watchdog;
mod words;

use board::Board;
use ndo_smc_sil::controller::Controller;
use std::path::PathBuf;
use std::process::ExitCode;

const USAGE: &str = "usage:
  ndo-smc-pil-host replay    --board B --image ELF [--controller C]... [--inputs reference|corners]
                             [--sil-replay FILE.bin] [--plugin SO] [--work DIR] [--budget TOML]
  ndo-smc-pil-host lockstep  --board B --image ELF [--controller C]... [--steps N]
                             [--metrics-only yes] [--encoder COUNTS_PER_REV]
  ndo-smc-pil-host budget    --m4 ELF --m4-micromath ELF --m0 ELF --plugin SO
                             --budget TOML --out JSON [--work DIR]
  ndo-smc-pil-host calibrate --board B --image ELF --plugin SO [--work DIR]
  ndo-smc-pil-host systick   --board B --image ELF
  ndo-smc-pil-host watchdog  --image ELF [--budget TOML] [--record JSON]   (mps2-an386)
  ndo-smc-pil-host flood     --board B --image ELF --plugin SO --budget TOML [--work DIR]
                             [--record JSON]
  ndo-smc-pil-host run       --board B --image ELF [--needle TEXT] -- MODE ARGS...
  ndo-smc-pil-host expect-failure --needle TEXT -- COMMAND ARGS...
B: mps2-an386 | microbit
C: pid | pid_fwd | smc | smc_ndo | smc_ndo_fixed (default: all)";

/// Parsed `--flag value` options.
#[derive(Default)]
struct Options {
    board: Option<Board>,
    image: Option<PathBuf>,
    plugin: Option<PathBuf>,
    work: Option<PathBuf>,
    controllers: Vec<Controller>,
    source: Option<replay::Source>,
    steps: Option<usize>,
    metrics_only: bool,
    encoder: Option<u32>,
    m4: Option<PathBuf>,
    m4_micromath: Option<PathBuf>,
    m0: Option<PathBuf>,
    budget: Option<PathBuf>,
    out: Option<PathBuf>,
    record: Option<PathBuf>,
    needle: Option<String>,
    command: Vec<String>,
}

fn parse(args: &[String]) -> Result<Options, String> {
    let mut o = Options::default();
    let mut it = args.iter();
    while let Some(flag) = it.next() {
        if flag == "--" {
            o.command = it.by_ref().cloned().collect();
            break;
        }
        let value = it.next().ok_or_else(|| format!("`{flag}` needs a value"))?;
        match flag.as_str() {
            "--board" => {
                o.board = Some(Board::parse(value).ok_or_else(|| {
                    format!("--board: unknown board `{value}` (mps2-an386 | microbit)")
                })?)
            }
            "--image" => o.image = Some(value.into()),
            "--plugin" => o.plugin = Some(value.into()),
            "--work" => o.work = Some(value.into()),
            "--controller" => o.controllers.push(reference::controller(value)?),
            "--sil-replay" => o.source = Some(replay::Source::SilFile(value.into())),
            "--inputs" => {
                o.source = Some(match value.as_str() {
                    "reference" => replay::Source::Reference,
                    "corners" => replay::Source::Corners,
                    _ => {
                        return Err(format!(
                            "--inputs: `{value}` is neither `reference` nor `corners`"
                        ));
                    }
                })
            }
            "--steps" => {
                o.steps = Some(
                    value
                        .parse()
                        .map_err(|_| format!("--steps: `{value}` is not a count"))?,
                )
            }
            "--encoder" => {
                o.encoder =
                    Some(
                        value.parse().ok().filter(|n| *n > 0).ok_or_else(|| {
                            format!("--encoder: `{value}` is not a positive count")
                        })?,
                    )
            }
            "--metrics-only" => {
                o.metrics_only = match value.as_str() {
                    "yes" => true,
                    "no" => false,
                    _ => return Err(format!("--metrics-only: `{value}` is neither yes nor no")),
                }
            }
            "--m4" => o.m4 = Some(value.into()),
            "--m4-micromath" => o.m4_micromath = Some(value.into()),
            "--m0" => o.m0 = Some(value.into()),
            "--budget" => o.budget = Some(value.into()),
            "--out" => o.out = Some(value.into()),
            "--record" => o.record = Some(value.into()),
            "--needle" => o.needle = Some(value.clone()),
            _ => return Err(format!("unknown option `{flag}`")),
        }
    }
    Ok(o)
}

fn run(args: &[String]) -> Result<(), String> {
    let (command, rest) = args.split_first().ok_or(USAGE)?;
    let o = parse(rest)?;
    let board = || o.board.ok_or("--board is required");
    let image = || o.image.clone().ok_or("--image is required");
    let plugin = || o.plugin.clone().ok_or("--plugin is required");
    let path = |p: &Option<PathBuf>, flag: &str| p.clone().ok_or(format!("{flag} is required"));
    let work = || -> Result<PathBuf, String> {
        let dir = o
            .work
            .clone()
            .unwrap_or_else(|| PathBuf::from("target/pil-work"));
        // Absolute, because QEMU opens the image's files relative to its own cwd.
        replay::absolute(&dir).map_err(|e| format!("--work {e}"))
    };
    // `[stack.<board>]` of the budget file, if one is given.
    let stack_budget = |b: Board| -> Result<Option<stack::StackBudget>, String> {
        let Some(p) = &o.budget else { return Ok(None) };
        let file = budget::read_budget(p)?;
        Ok(Some(
            *file
                .stack
                .get(b.machine())
                .ok_or(format!("budget file has no [stack.{b}] table"))?,
        ))
    };
    let controllers = if o.controllers.is_empty() {
        Controller::ALL.to_vec()
    } else {
        o.controllers.clone()
    };
    match command.as_str() {
        "replay" => replay::run(
            board()?,
            &image()?,
            &controllers,
            &o.source.clone().unwrap_or(replay::Source::Reference),
            &work()?,
            o.plugin.as_deref(),
            stack_budget(board()?)?.map(|s| s.replay_max),
        ),
        "lockstep" => lockstep::run(
            board()?,
            &image()?,
            &controllers,
            &lockstep::Options {
                steps: o.steps,
                metrics_only: o.metrics_only,
                encoder: o.encoder,
            },
        ),
        "budget" => budget::run(
            &budget::Images {
                m4: path(&o.m4, "--m4")?,
                m4_micromath: path(&o.m4_micromath, "--m4-micromath")?,
                m0: path(&o.m0, "--m0")?,
            },
            &plugin()?,
            &path(&o.budget, "--budget")?,
            &path(&o.out, "--out")?,
            &work()?,
        ),
        "calibrate" => {
            let b = board()?;
            let overhead = calibrate::overhead(b, &image()?, &plugin()?, &work()?)?;
            println!(
                "calibrate on {b}: every nop block counted exactly N more than the empty \
                 block; marker overhead {overhead} instructions"
            );
            Ok(())
        }
        "systick" => systick::run(board()?, &image()?),
        "watchdog" => watchdog::run(
            &image()?,
            stack_budget(Board::Mps2An386)?.and_then(|s| s.interrupt_max),
            o.record.as_deref(),
        ),
        "flood" => {
            let b = board()?;
            let file = budget::read_budget(&path(&o.budget, "--budget")?)?;
            let limits = file
                .flood
                .get(b.machine())
                .ok_or(format!("budget file has no [flood.{b}] table"))?;
            let stack = stack_budget(b)?.map(|s| s.flood_max);
            flood::run(
                b,
                &image()?,
                &plugin()?,
                limits,
                stack,
                &work()?,
                o.record.as_deref(),
            )
        }
        "run" => run_image(board()?, &image()?, o.needle.as_deref(), &o.command),
        "expect-failure" => expect_failure(
            o.needle.as_deref().ok_or("--needle is required")?,
            &o.command,
        ),
        _ => Err(USAGE.into()),
    }
}

/// Runs the image with `args`. Without `needle` it must succeed; with it, it must
/// fail and print `needle` (used to show that faults and panics end the run with
/// a failure exit instead of hanging).
fn run_image(
    board: Board,
    image: &std::path::Path,
    needle: Option<&str>,
    args: &[String],
) -> Result<(), String> {
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let run = board::run(board, image, &args, None).map_err(|e| e.to_string())?;
    let text = format!("{}{}", run.stdout, run.stderr);
    match (needle, run.success) {
        (None, true) => {
            print!("{text}");
            Ok(())
        }
        (None, false) => Err(format!("the image failed on {board}:\n{text}")),
        (Some(n), false) if text.contains(n) => {
            println!("run on {board}: failed as expected ({n}), exit status non-zero");
            Ok(())
        }
        (Some(n), _) => Err(format!(
            "expected a failure exit printing `{n}` on {board}; success = {}:\n{text}",
            run.success
        )),
    }
}

/// Runs a command that must fail with `needle` in its output (used to show that
/// the panic-freedom link check rejects a reachable panic).
fn expect_failure(needle: &str, command: &[String]) -> Result<(), String> {
    let (program, args) = command
        .split_first()
        .ok_or("expect-failure: no command after `--`")?;
    let out = std::process::Command::new(program)
        .args(args)
        .output()
        .map_err(|e| format!("cannot run `{program}`: {e}"))?;
    let text = String::from_utf8_lossy(&out.stderr) + String::from_utf8_lossy(&out.stdout);
    match (out.status.success(), text.contains(needle)) {
        (false, true) => {
            println!(
                "expect-failure: `{}` failed as expected ({needle})",
                command.join(" ")
            );
            Ok(())
        }
        (true, _) => Err(format!("`{}` succeeded but must fail", command.join(" "))),
        (false, false) => Err(format!(
            "`{}` failed, but not with `{needle}`:\n{text}",
            command.join(" ")
        )),
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("ndo-smc-pil-host: {e}");
            ExitCode::FAILURE
        }
    }
}
