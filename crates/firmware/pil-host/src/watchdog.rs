//! The watchdog check (`pil-host watchdog`, mps2-an386): the image's control interrupt
//! feeds QEMU's CMSDK watchdog after every application tick.
//!
//! Three runs, all required:
//! 1. `watchdog hang N`: fed for N periods, then the control interrupt hangs; the
//!    watchdog must reset the machine and the rebooted image must report
//!    `watchdog reset after N fed periods` and exit 0;
//! 2. `watchdog fed M`: fed for M periods (ten reset timeouts), no early warning, no
//!    reset;
//! 3. the hang again with QEMU's watchdog action set to `none` (the watchdog fires
//!    but resets nothing): the image must end in failure with
//!    `did NOT reset` — so the check in 1 can fail and cannot hang.

use crate::board::{self, Board};
use std::path::Path;

/// Periods fed before the hang.
const HANG_AFTER: u32 = 50;
/// Periods fed in the run that must not reset: 200 ms, ten 20 ms timeouts.
const FED: u32 = 200;

fn expect(
    image: &Path,
    args: &[&str],
    action: &str,
    success: bool,
    needle: &str,
) -> Result<(String, String), String> {
    let run = board::run_with(
        Board::Mps2An386,
        image,
        args,
        None,
        &["-action", &format!("watchdog={action}")],
    )
    .map_err(|e| e.to_string())?;
    let text = format!("{}{}", run.stdout, run.stderr);
    if run.success != success || !text.contains(needle) {
        return Err(format!(
            "`{}` with -action watchdog={action}: expected {} with `{needle}`, got success = {}:\n{text}",
            args.join(" "),
            if success { "success" } else { "failure" },
            run.success
        ));
    }
    let line = text
        .lines()
        .find(|l| l.contains(needle))
        .unwrap_or_default()
        .trim()
        .to_owned();
    Ok((line, text))
}

/// Runs the three cases; with `stack_max`, the fed run's stack (idle loop + control
/// interrupt) must stay within it.
pub fn run(image: &Path, stack_max: Option<u32>) -> Result<(), String> {
    let hang = HANG_AFTER.to_string();
    let (line, _) = expect(
        image,
        &["watchdog", "hang", &hang],
        "reset",
        true,
        &format!("watchdog reset after {HANG_AFTER} fed periods"),
    )?;
    println!("watchdog on mps2-an386: {line}");
    let fed = FED.to_string();
    let (line, text) = expect(
        image,
        &["watchdog", "fed", &fed],
        "reset",
        true,
        &format!("watchdog fed for {FED} periods: early-warning NMIs 0"),
    )?;
    println!("watchdog on mps2-an386: {line}");
    if let Some(max) = stack_max {
        let what = "idle loop + control interrupt";
        let used = crate::stack::parse(&text, what)?;
        crate::stack::check(Board::Mps2An386, what, used, max)?;
        println!("watchdog on mps2-an386: stack of the {what}: {used} bytes (max {max})");
    }
    let (line, _) = expect(
        image,
        &["watchdog", "hang", &hang],
        "none",
        false,
        "did NOT reset",
    )?;
    println!("watchdog on mps2-an386, QEMU watchdog action `none`: {line} (fails as it must)");
    Ok(())
}
