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
use crate::record::{self, Cases};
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
        .trim_start_matches("ndo-smc-pil: ")
        .to_owned();
    Ok((line, text))
}

/// The cases of the record, in order: name, what is injected, the criterion.
fn cases() -> Cases {
    Cases::new(vec![
        (
            "hung_loop_resets",
            format!("the control interrupt hangs after {HANG_AFTER} fed periods"),
            format!(
                "the watchdog resets the MCU; the rebooted image reports `watchdog reset after \
                 {HANG_AFTER} fed periods` (one early-warning NMI first, drive running at the hang)"
            ),
        ),
        (
            "fed_loop_never_resets",
            format!("none: the control interrupt feeds for {FED} periods (ten 20 ms timeouts)"),
            "no early-warning NMI, no reset".to_owned(),
        ),
        (
            "check_can_fail",
            "the hang again with QEMU's `-action watchdog=none` (the watchdog resets nothing)"
                .to_owned(),
            "the run ends in failure with `did NOT reset`: the hang check can fail and cannot \
             hang"
                .to_owned(),
        ),
    ])
}

/// Runs the three cases (all of them, for the record; the first failure is returned);
/// with `stack_max`, the fed run's stack (idle loop + control interrupt) must stay
/// within it; with `record`, writes the cases there (pass or fail).
pub fn run(image: &Path, stack_max: Option<u32>, record: Option<&Path>) -> Result<(), String> {
    let mut cases = cases();
    let outcome = check(image, stack_max, &mut cases);
    record::finish(record, "watchdog", Board::Mps2An386, cases, outcome)
}

fn check(image: &Path, stack_max: Option<u32>, cases: &mut Cases) -> Result<(), String> {
    let hang = HANG_AFTER.to_string();
    let hung = expect(
        image,
        &["watchdog", "hang", &hang],
        "reset",
        true,
        &format!("watchdog reset after {HANG_AFTER} fed periods"),
    );
    match &hung {
        Ok((line, _)) => {
            println!("watchdog on mps2-an386: {line}");
            cases.set("hung_loop_resets", line.clone(), true);
        }
        Err(e) => cases.set("hung_loop_resets", record::brief(e), false),
    }
    let fed = FED.to_string();
    let fed = expect(
        image,
        &["watchdog", "fed", &fed],
        "reset",
        true,
        &format!("watchdog fed for {FED} periods: early-warning NMIs 0"),
    );
    match &fed {
        Ok((line, _)) => {
            println!("watchdog on mps2-an386: {line}");
            cases.set("fed_loop_never_resets", line.clone(), true);
        }
        Err(e) => cases.set("fed_loop_never_resets", record::brief(e), false),
    }
    let control = expect(
        image,
        &["watchdog", "hang", &hang],
        "none",
        false,
        "did NOT reset",
    );
    match &control {
        Ok((line, _)) => {
            println!(
                "watchdog on mps2-an386, QEMU watchdog action `none`: {line} (fails as it must)"
            );
            cases.set(
                "check_can_fail",
                format!("check can fail: yes — {line}"),
                true,
            );
        }
        Err(e) => cases.set(
            "check_can_fail",
            format!("check can fail: NO — {}", record::brief(e)),
            false,
        ),
    }
    hung?;
    let (_, text) = fed?;
    if let Some(max) = stack_max {
        let what = "idle loop + control interrupt";
        let used = crate::stack::parse(&text, what)?;
        crate::stack::check(Board::Mps2An386, what, used, max)?;
        println!("watchdog on mps2-an386: stack of the {what}: {used} bytes (max {max})");
    }
    control.map(|_| ())
}
