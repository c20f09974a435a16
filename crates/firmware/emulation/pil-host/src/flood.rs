//! The flood check (`pil-host flood`): the board's link receiver (UART task) and
//! control period in the image, on a quiet schedule (valid requests only) and on a
//! flood (the same plus malformed frames at or above the link's byte rate); see
//! docs/firmware.md, "Loop timing under a UART flood".
//!
//! Pass criteria, all required:
//! 1. every output record of the flood equals the quiet run's, bit for bit (nothing
//!    the junk carries was acted on);
//! 2. the receiver's counters match the schedules by construction (every valid request
//!    accepted, every junk frame dropped unread and counted by kind, none refused, the
//!    command burst's queue overflow, the `Done` answers);
//! 3. the control period's instruction count is the same in every period with and
//!    without the flood;
//! 4. the control period's worst count and the receiver's worst count per period at line
//!    rate are within `[flood]` of budget.toml, and so is the whole-buffer burst.

mod cases;
mod counters;
mod runs;
mod schedule;

use crate::board::Board;
use crate::calibrate;
use crate::record::{self, Cases};
use counters::check_counters;
use ndo_smc_pil_kernel::flood::{PERIOD_BYTES, QUEUE_CAPACITY, word};
use runs::{Setup, first_difference, net, run_once};
use serde::Deserialize;
use std::path::Path;

/// The `[flood]` table of budget.toml: instruction counts, marker overhead removed.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FloodBudget {
    /// Most instructions of one control period (swap, up to 7 queued requests, tick,
    /// telemetry), quiet or flooded.
    pub tick_max: u64,
    /// Most instructions of the receiver in one period at line rate (junk and valid
    /// frames, bursts excluded).
    pub link_max: u64,
    /// The clock \[Hz\] of the board whose 1 ms period the line-rate worst case (control
    /// period + receiver) must fit, at [`CYCLES_PER_INSTRUCTION`] and within
    /// [`PERIOD_SHARE`]; none: reported, not required.
    pub fit_clock_hz: Option<u64>,
    /// Most instructions of the receiver in either burst period (a whole buffer of junk,
    /// or nine valid references at once).
    pub burst_link_max: u64,
}

/// A pessimistic cycles-per-instruction bound for the fit check (Cortex-M4 loads,
/// taken branches and flash wait states; docs/firmware.md, "What an instruction count
/// says about cycles").
pub const CYCLES_PER_INSTRUCTION: u64 = 3;
/// Largest share of the control period the control period and the receiver may take
/// together.
pub const PERIOD_SHARE: f64 = 0.5;
/// The control period \[s\].
const PERIOD_S: f64 = 1.0e-3;

/// Runs the flood check on `board`; budget from `budget`; with `record`, writes the
/// cases there (pass or fail).
pub fn run(
    board: Board,
    image: &Path,
    plugin: &Path,
    budget: &FloodBudget,
    stack_max: Option<u32>,
    work: &Path,
    record: Option<&Path>,
) -> Result<(), String> {
    let mut cases = cases::cases(board, budget);
    let setup = Setup {
        board,
        image,
        plugin,
        work,
    };
    let outcome = check(&setup, budget, stack_max, &mut cases);
    record::finish(record, "flood", board, cases, outcome)
}

fn check(
    setup: &Setup<'_>,
    budget: &FloodBudget,
    stack_max: Option<u32>,
    cases: &mut Cases,
) -> Result<(), String> {
    let (board, work) = (setup.board, setup.work);
    std::fs::create_dir_all(work).map_err(|e| format!("cannot create {}: {e}", work.display()))?;
    let overhead = calibrate::overhead(board, setup.image, setup.plugin, work)?;
    let quiet = schedule::build(false);
    let flood = schedule::build(true);
    let n = schedule::PERIODS;
    let q = run_once(setup, "quiet", &quiet, "tick")?;
    let f = run_once(setup, "flood", &flood, "tick")?;
    let fl = run_once(setup, "flood", &flood, "link")?;

    // Every criterion is evaluated (for the record), then the first failure returned.
    // 1. Never acted on: identical records.
    let identical = match first_difference(&q.records, &f.records) {
        Some((p, w)) => Err(format!(
            "flood changed the control output: period {p}, record word {w} differs"
        )),
        None if fl.records != f.records => {
            Err("the link-probed flood run's records differ from the tick-probed one".to_owned())
        }
        None => Ok("records bit-identical to the quiet run".to_owned()),
    };
    let running = q
        .records
        .chunks_exact(PERIOD_BYTES)
        .filter(|r| r[4 * word::MODE] == 1)
        .count();
    if identical.is_ok() {
        println!(
            "flood on {board}: {n} periods, records bit-identical to the quiet run (drive running in {running})"
        );
    }
    let drive = if running < n / 2 {
        Err(format!("the drive ran in only {running} of {n} periods"))
    } else {
        Ok(())
    };

    // 2. Counted and dropped.
    let quiet_expected = quiet.expected;
    let counted_quiet = check_counters("quiet", &q.trailer, &quiet_expected);
    let counted_flood = check_counters("flood", &f.trailer, &flood.expected);
    for (name, c) in [("quiet", &counted_quiet), ("flood", &counted_flood)] {
        if let Ok(line) = c {
            println!("flood {name}: {line}");
        }
    }

    // 3. Tick timing unaffected.
    let (tq, tf) = (net(&q.counts, overhead, n)?, net(&f.counts, overhead, n)?);
    let tick_same = match tq.iter().zip(&tf).position(|(a, b)| a != b) {
        Some(p) => Err(format!(
            "control-period instruction count differs in period {p}: quiet {}, flood {}",
            tq[p], tf[p]
        )),
        None => Ok(()),
    };
    let max_at = |v: &[u64], skip: &[usize]| {
        v.iter()
            .enumerate()
            .filter(|(p, _)| !skip.contains(p))
            .max_by_key(|(_, c)| **c)
            .map(|(p, c)| (p, *c))
            .unwrap_or_default()
    };
    let bursts = [schedule::COMMAND_BURST_PERIOD, schedule::JUNK_BURST_PERIOD];
    let (tick_at, tick_max) = max_at(&tq, &[]);
    let (_, tick_max_single) = max_at(&tq, &bursts[..1]);
    let (_, tick_max_flood) = max_at(&tf, &[]);
    let link = net(&fl.counts, overhead, n)?;
    let (link_at, link_max) = max_at(&link, &bursts);
    let bytes = flood.periods[link_at].len();
    let [command_burst, burst] = bursts.map(|p| link[p]);
    let [command_burst_bytes, burst_bytes] = bursts.map(|p| flood.periods[p].len());
    let drained = schedule::COMMAND_BURST.min(QUEUE_CAPACITY);
    println!(
        "flood on {board}: control-period instructions identical with and without the flood: \
         max {tick_max} (period {tick_at}: {drained} queued requests), max {tick_max_single} outside the burst"
    );
    println!(
        "flood on {board}: receiver per period at line rate: max {link_max} instructions \
         (period {link_at}, {bytes} bytes); whole-buffer junk burst: {burst} instructions \
         ({burst_bytes} bytes); command burst: {command_burst} instructions ({command_burst_bytes} bytes)"
    );

    // 4. Bounded, and the line-rate worst case fits the period.
    let worst = tick_max + link_max;
    let fit = match budget.fit_clock_hz {
        Some(hz) => {
            let cycles = (worst * CYCLES_PER_INSTRUCTION) as f64;
            let share = cycles / (hz as f64 * PERIOD_S);
            let text = format!(
                "control period + receiver worst case {worst} instructions ≤ {cycles} cycles at \
                 {CYCLES_PER_INSTRUCTION} cycles/instruction = {:.1} % of a 1 ms period at {} MHz \
                 (limit {:.0} %)",
                100.0 * share,
                hz / 1_000_000,
                100.0 * PERIOD_SHARE
            );
            println!("flood on {board}: {text}");
            if share > PERIOD_SHARE {
                Err(format!(
                    "flood on {board}: the worst period does not fit ({text})"
                ))
            } else {
                Ok(text)
            }
        }
        None => {
            let text = format!(
                "control period + receiver worst case {worst} instructions (no clock to fit)"
            );
            println!("flood on {board}: {text}");
            Ok(text)
        }
    };
    let over = |what: &str, got: u64, max: u64| {
        (got > max).then(|| {
            format!("flood on {board}: {what} {got} instructions exceeds budget.toml [flood] {max}")
        })
    };
    let bounded: Vec<String> = [
        over("control period", tick_max, budget.tick_max),
        over("receiver per period", link_max, budget.link_max),
        over(
            "receiver, burst",
            burst.max(command_burst),
            budget.burst_link_max,
        ),
    ]
    .into_iter()
    .flatten()
    .collect();

    // The record's cases.
    let text = |r: &Result<String, String>| r.clone().unwrap_or_else(|e| e);
    cases.set(
        "junk_at_line_rate",
        format!(
            "{}; drive running in {running} of {n} periods; flood: {}; acted on the valid \
             requests only",
            text(&identical),
            text(&counted_flood)
        ),
        identical.is_ok() && drive.is_ok() && counted_quiet.is_ok() && counted_flood.is_ok(),
    );
    cases.set(
        "junk_burst",
        format!(
            "receiver {burst} instructions for the {burst_bytes} bytes; {}",
            text(&identical)
        ),
        identical.is_ok() && burst <= budget.burst_link_max,
    );
    let queue_full = |t| counters::Counters::of(t).queue_full;
    let (qf_quiet, qf_flood) = (queue_full(&q.trailer), queue_full(&f.trailer));
    cases.set(
        "command_burst",
        format!(
            "queue overflows counted: {qf_quiet} quiet, {qf_flood} flood (expected {}); control \
             period serving {drained} queued requests: {tick_max} instructions; receiver \
             {command_burst} instructions for the {command_burst_bytes} bytes",
            flood.expected.queue_full
        ),
        qf_quiet == quiet_expected.queue_full
            && qf_flood == flood.expected.queue_full
            && tick_max <= budget.tick_max
            && command_burst <= budget.burst_link_max,
    );
    cases.set(
        "tick_timing",
        format!(
            "{}; control period max {tick_max} quiet, {tick_max_flood} flood ({tick_max_single} \
             outside the burst); receiver per period max {link_max} ({bytes} bytes); {}",
            match &tick_same {
                Ok(()) => format!("control-period instruction count identical in all {n} periods"),
                Err(e) => e.clone(),
            },
            text(&fit)
        ),
        tick_same.is_ok()
            && fit.is_ok()
            && tick_max <= budget.tick_max
            && link_max <= budget.link_max,
    );

    identical?;
    drive?;
    counted_quiet?;
    counted_flood?;
    tick_same?;
    // Stack: the deepest of the three runs.
    let used = q.stack.max(f.stack).max(fl.stack);
    if let Some(max) = stack_max {
        crate::stack::check(board, "flood loop", used, max)?;
        println!(
            "flood on {board}: stack of the flood loop (receiver, control period, semihosting): {used} bytes (max {max})"
        );
    }
    fit?;
    match bounded.into_iter().next() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}
