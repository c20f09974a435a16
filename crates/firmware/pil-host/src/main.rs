//! Host side of the processor-in-the-loop runs on QEMU.
//!
//! ```text
//! ndo-smc-pil-host replay    --board B --image ELF [--records N] [--work DIR] [--plugin SO]
//! ndo-smc-pil-host calibrate --board B --image ELF --plugin SO [--work DIR]
//! ndo-smc-pil-host systick   --board B --image ELF
//! ndo-smc-pil-host run       --board B --image ELF [--needle TEXT] -- MODE ARGS…
//! ndo-smc-pil-host expect-failure --needle TEXT -- COMMAND ARGS…
//! ```
//!
//! `B` is `mps2-an386` or `microbit`. Exit status 0 means the check passed.

mod board;
mod calibrate;
mod image;
mod inputs;
mod replay;
mod systick;

use board::Board;
use std::path::PathBuf;
use std::process::ExitCode;

const USAGE: &str = "usage:
  ndo-smc-pil-host replay    --board B --image ELF [--records N] [--work DIR] [--plugin SO]
  ndo-smc-pil-host calibrate --board B --image ELF --plugin SO [--work DIR]
  ndo-smc-pil-host systick   --board B --image ELF
  ndo-smc-pil-host run       --board B --image ELF [--needle TEXT] -- MODE ARGS...
  ndo-smc-pil-host expect-failure --needle TEXT -- COMMAND ARGS...
B: mps2-an386 | microbit";

/// Parsed `--flag value` options.
#[derive(Default)]
struct Options {
    board: Option<Board>,
    image: Option<PathBuf>,
    plugin: Option<PathBuf>,
    work: Option<PathBuf>,
    records: Option<usize>,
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
            "--records" => {
                o.records = Some(
                    value
                        .parse()
                        .map_err(|_| format!("--records: `{value}` is not a count"))?,
                )
            }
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
    let work = || -> Result<PathBuf, String> {
        let dir = o
            .work
            .clone()
            .unwrap_or_else(|| PathBuf::from("target/pil-work"));
        std::fs::create_dir_all(&dir).map_err(|e| format!("--work {}: {e}", dir.display()))?;
        // Absolute, because QEMU opens the image's files relative to its own cwd.
        std::path::absolute(&dir).map_err(|e| format!("--work {}: {e}", dir.display()))
    };
    match command.as_str() {
        "replay" => replay::run(
            board()?,
            &image()?,
            o.records.unwrap_or(40_000),
            &work()?,
            o.plugin.as_deref(),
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
