//! Processor-in-the-loop image for QEMU: `mps2-an386` (Cortex-M4F) or `microbit`
//! (Cortex-M0), chosen by the build target.
//!
//! HAL-free: cortex-m-rt for start-up, semihosting for the command line, host
//! files and the exit code. The command line selects the mode:
//!
//! - `<image> replay <input> <output>`: reads a [`Header`](ndo_smc_pil_kernel::Header)
//!   (which law, its parameters, what to measure), builds the `ndo-smc` law from it,
//!   runs the step on every [`Input`](ndo_smc_pil_kernel::Input) record with the
//!   measured part between the probe markers, writes
//!   [`Output`](ndo_smc_pil_kernel::Output) records.
//! - `<image> lockstep`: the same, reading the header and then one record at a time
//!   from QEMU's stdin and writing each output to QEMU's stdout at once, so that the
//!   host can run the plant in between (closed loop).
//! - `<image> calibrate`: runs blocks of known numbers of `nop`s between the probe
//!   markers, for the instruction-count plugin's calibration.
//! - `<image> systick`: the same blocks timed with SysTick (for comparison).
//! - `<image> fault`: executes an undefined instruction, to show that a HardFault
//!   ends the run with failure instead of hanging.
//! - `<image> watchdog hang <N>` / `<image> watchdog fed <M>` (mps2-an386): the
//!   board's application ticks in a 1 kHz control interrupt that feeds the CMSDK
//!   watchdog; `hang` stops feeding after N periods and must be reset by it, `fed` must
//!   not be (see `watchdog.rs`).
//! - `<image> flood <schedule> <output> <tick|link|none>`: the board's link receiver
//!   (UART task) and control period, period by period, on the received bytes a host
//!   file lists per period; the named part between the probe markers (see `flood.rs`).
//! - `<image> period <output>`: the board's control period with the two-way link on
//!   (requests through the link service, tick, telemetry) and the largest telemetry
//!   frame's encoding, each between the probe markers (see `period.rs`).
//! - `<image> estimator <output>`: the board's speed estimator, each kind and scalar of
//!   the kernel's runs, one call per window on a fixed wheel motion (see `estimator.rs`).
//! - `<image>` alone: a short self test (what `cargo run` does).
//!
//! Every run ends with a semihosting exit: 0 on success, 1 on any error, panic or
//! fault. Paths must not contain spaces (the command line is split on spaces).
//! Console text goes to QEMU's stderr, so that stdout carries only lockstep records.

#![no_std]
#![no_main]

mod calibrate;
mod drive;
mod estimator;
mod faults;
mod flood;
mod period;
mod probe;
mod replay;
mod selftest;
mod semihost;
mod stack;
#[cfg(pil_board = "mps2-an386")]
mod watchdog;

#[cfg(feature = "panic-never")]
use panic_never as _;
#[cfg(not(feature = "panic-never"))]
use panic_semihosting as _;

use cortex_m_rt::entry;
use semihost::Console;
use ufmt::uwriteln;

/// The board this image was built for (from build.rs).
const BOARD: &str = env!("PIL_BOARD");

#[entry]
fn main() -> ! {
    let mut console = Console::open();
    let mut line = [0u8; 2 * semihost::MAX_PATH + 64];
    let ok = match semihost::cmdline(&mut line) {
        Ok(line) => run(line, &mut console),
        Err(e) => {
            let _ = uwriteln!(console, "ndo-smc-pil: {}", e.as_str());
            false
        }
    };
    #[cfg(feature = "deliberate-panic")]
    deliberate_panic();
    semihost::exit(ok)
}

/// Dispatches on the words after the image path; returns whether the mode succeeded.
fn run(line: &str, console: &mut Console) -> bool {
    let mut words = words(line).skip(1);
    match (words.next(), words.next(), words.next(), words.next()) {
        (Some("replay"), Some(input), Some(output), None) => {
            report(console, "replayed", replay::run(input, output))
        }
        (Some("lockstep"), None, None, None) => report(console, "stepped", replay::lockstep()),
        (Some("calibrate"), None, None, None) => {
            calibrate::nop_blocks();
            true
        }
        (Some("systick"), None, None, None) => {
            calibrate::systick(console);
            true
        }
        (Some("fault"), None, None, None) => cortex_m::asm::udf(),
        (Some("watchdog"), Some(kind), Some(n), None) => watchdog_mode(kind, n, console),
        (Some("flood"), Some(schedule), Some(output), Some(probe)) => {
            flood::run(schedule, output, probe, console)
        }
        (Some("period"), Some(output), None, None) => match period::run(output) {
            Ok(n) => {
                let _ = uwriteln!(console, "ndo-smc-pil: period ran {} windows", n);
                true
            }
            Err(e) => {
                let _ = uwriteln!(console, "ndo-smc-pil: period failed: {}", e.as_str());
                false
            }
        },
        (Some("estimator"), Some(output), None, None) => match estimator::run_all(output) {
            Ok(n) => {
                let _ = uwriteln!(console, "ndo-smc-pil: estimator ran {} steps", n);
                true
            }
            Err(e) => {
                let _ = uwriteln!(console, "ndo-smc-pil: estimator failed: {}", e.as_str());
                false
            }
        },
        (None, None, None, None) => {
            let ok = selftest::run();
            calibrate::nop_blocks();
            let verdict = if ok { "ok" } else { "FAILED" };
            let _ = uwriteln!(console, "ndo-smc-pil: self test {} on {}", verdict, BOARD);
            ok
        }
        _ => {
            let _ = uwriteln!(
                console,
                "ndo-smc-pil: usage: <image> [replay <input> <output> | lockstep | calibrate | systick | fault | watchdog hang|fed <periods> | flood <schedule> <output> tick|link|none | period <output> | estimator <output>]"
            );
            false
        }
    }
}

/// `watchdog hang <n>` / `watchdog fed <n>`; the watchdog is modelled on mps2-an386 only.
fn watchdog_mode(kind: &str, periods: &str, console: &mut Console) -> bool {
    let hang = match kind {
        "hang" => true,
        "fed" => false,
        _ => {
            let _ = uwriteln!(
                console,
                "ndo-smc-pil: watchdog: `hang` or `fed`, not `{}`",
                kind
            );
            return false;
        }
    };
    let Ok(periods) = periods.parse::<u32>() else {
        let _ = uwriteln!(
            console,
            "ndo-smc-pil: watchdog: `{}` is not a period count",
            periods
        );
        return false;
    };
    #[cfg(pil_board = "mps2-an386")]
    return watchdog::run(hang, periods, console);
    #[cfg(not(pil_board = "mps2-an386"))]
    {
        let _ = (hang, periods);
        let _ = uwriteln!(console, "ndo-smc-pil: watchdog: not modelled on {}", BOARD);
        false
    }
}

/// Prints the outcome of a replay; returns whether it succeeded.
fn report(
    console: &mut Console,
    verb: &str,
    outcome: Result<replay::Replayed, replay::ReplayError>,
) -> bool {
    match outcome {
        Ok((n, stack)) => {
            let _ = uwriteln!(console, "ndo-smc-pil: {} {} {} records", BOARD, verb, n);
            stack::report(console, "replay loop", stack);
            true
        }
        Err(e) => {
            let _ = uwriteln!(console, "ndo-smc-pil: replay failed: {}", e.as_str());
            if let Some(field) = e.field() {
                let _ = uwriteln!(console, "ndo-smc-pil: rejected field: {}", field);
            }
            false
        }
    }
}

/// The space-separated words of `line`. Built on `split_once`, whose slicing is
/// unchecked: `str::split` keeps a bounds-check panic the `panic-never` build rejects.
fn words(line: &str) -> impl Iterator<Item = &str> {
    let mut rest = Some(line);
    core::iter::from_fn(move || {
        loop {
            let (word, tail) = match rest?.split_once(' ') {
                Some((word, tail)) => (word, Some(tail)),
                None => (rest?, None),
            };
            rest = tail;
            if !word.is_empty() {
                return Some(word);
            }
        }
    })
}

/// One panic the optimiser cannot remove (an out-of-bounds index it cannot see
/// through), to show that the `panic-never` link check fails when a panic remains.
#[cfg(feature = "deliberate-panic")]
fn deliberate_panic() {
    let table = [1u8, 2, 3];
    #[allow(clippy::indexing_slicing)]
    let x = table[core::hint::black_box(3usize)];
    core::hint::black_box(x);
}
