//! The flood check (`pil-host flood`): the board's link decoder and control tick in
//! the image, on a quiet schedule (valid commands only) and on a flood (the same plus
//! junk at or above the UART's byte rate); see docs/firmware.md, "Loop timing under a
//! UART flood".
//!
//! Pass criteria, all required:
//! 1. every output record of the flood equals the quiet run's, bit for bit (nothing
//!    the junk carries was acted on);
//! 2. the decoder's counters match the schedules by construction (every valid frame
//!    accepted, every junk frame dropped, replayed/oversize/non-finite exactly);
//! 3. the tick's instruction count is the same in every period with and without the
//!    flood;
//! 4. the tick's worst count and the decoder's worst count per period at line rate are
//!    within `[flood]` of budget.toml, and so is the whole-buffer burst.

mod schedule;

use crate::board::{self, Board, Counter};
use crate::calibrate;
use crate::image;
use crate::record::{self, Cases};
use ndo_smc_pil_kernel::flood::{
    MAX_PERIOD_BYTES, PERIOD_BYTES, QUEUE_CAPACITY, TRAILER_WORDS, word,
};
use schedule::{Expected, Schedule};
use serde::Deserialize;
use std::path::Path;

/// The `[flood]` table of budget.toml: instruction counts, marker overhead removed.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FloodBudget {
    /// Most instructions of one control tick (drain of up to 7 queued commands
    /// included), quiet or flooded.
    pub tick_max: u64,
    /// Most instructions of the decoder in one period at line rate (junk and valid
    /// frames, burst excluded).
    pub link_max: u64,
    /// The clock \[Hz\] of the board whose 1 ms period the line-rate worst case (tick +
    /// decoder) must fit, at [`CYCLES_PER_INSTRUCTION`] and within [`PERIOD_SHARE`];
    /// none: reported, not required.
    pub fit_clock_hz: Option<u64>,
    /// Most instructions of the decoder in either burst period (a whole buffer of junk,
    /// or nine valid frames at once).
    pub burst_link_max: u64,
}

/// A pessimistic cycles-per-instruction bound for the fit check (Cortex-M4 loads,
/// taken branches and flash wait states; docs/firmware.md, "What an instruction count
/// says about cycles").
pub const CYCLES_PER_INSTRUCTION: u64 = 3;
/// Largest share of the control period the tick and the decoder may take together.
pub const PERIOD_SHARE: f64 = 0.5;
/// The control period \[s\].
const PERIOD_S: f64 = 1.0e-3;

/// What one image run produced.
struct FloodRun {
    records: Vec<u8>,
    stack: u32,
    trailer: [u32; TRAILER_WORDS],
    counts: Vec<u64>,
}

fn run_once(
    board: Board,
    image: &Path,
    plugin: &Path,
    work: &Path,
    name: &str,
    schedule: &Schedule,
    probe: &str,
) -> Result<FloodRun, String> {
    let input = work.join(format!("flood-{board}-{name}.bin"));
    let output = work.join(format!("flood-{board}-{name}-{probe}.out"));
    std::fs::write(&input, schedule.to_bytes())
        .map_err(|e| format!("cannot write {}: {e}", input.display()))?;
    let m = image::markers(image)?;
    let counter = Counter {
        plugin: plugin.to_owned(),
        begin: m.begin,
        end: m.end,
        out: work.join(format!("flood-{board}-{name}-{probe}.counts")),
    };
    let _ = std::fs::remove_file(&counter.out);
    let (i, o) = (input.display().to_string(), output.display().to_string());
    let run = board::run(board, image, &["flood", &i, &o, probe], Some(&counter))
        .map_err(|e| e.to_string())?;
    if !run.success || !run.stderr.contains("unmatched=0") {
        return Err(format!(
            "flood run `{name}` ({probe}) failed on {board}:\n{}{}",
            run.stdout, run.stderr
        ));
    }
    let bytes =
        std::fs::read(&output).map_err(|e| format!("cannot read {}: {e}", output.display()))?;
    let n = schedule.periods.len();
    if bytes.len() != n * PERIOD_BYTES + 4 * TRAILER_WORDS {
        return Err(format!(
            "flood output {}: {} bytes, expected {n} records and the trailer",
            output.display(),
            bytes.len()
        ));
    }
    let (records, tail) = bytes.split_at(n * PERIOD_BYTES);
    let mut trailer = [0u32; TRAILER_WORDS];
    for (t, c) in trailer.iter_mut().zip(tail.chunks_exact(4)) {
        *t = u32::from_le_bytes([c[0], c[1], c[2], c[3]]);
    }
    Ok(FloodRun {
        records: records.to_vec(),
        stack: crate::stack::parse(&run.stderr, "flood loop")?,
        trailer,
        counts: calibrate::read_counts(&counter.out)?,
    })
}

/// The decoder's counters (`LinkStats` and queue overflows), in the trailer's order.
struct Counters {
    accepted: u32,
    oversize: u32,
    line: u32,
    cobs: u32,
    truncated: u32,
    checksum: u32,
    payload: u32,
    non_finite: u32,
    replayed: u32,
    queue_full: u32,
}

impl Counters {
    fn of(t: &[u32; TRAILER_WORDS]) -> Self {
        let [
            accepted,
            oversize,
            line,
            cobs,
            truncated,
            checksum,
            payload,
            non_finite,
            replayed,
            queue_full,
        ] = *t;
        Self {
            accepted,
            oversize,
            line,
            cobs,
            truncated,
            checksum,
            payload,
            non_finite,
            replayed,
            queue_full,
        }
    }

    /// Every frame the decoder dropped, whatever the cause.
    fn dropped(&self) -> u32 {
        self.oversize
            + self.line
            + self.cobs
            + self.truncated
            + self.checksum
            + self.payload
            + self.non_finite
            + self.replayed
    }
}

/// The decoder's counters in words.
fn counters_line(t: &[u32; TRAILER_WORDS]) -> String {
    let c = Counters::of(t);
    format!(
        "accepted {}, dropped {} (replayed {}, checksum {}, truncated {}, COBS {}, \
         oversize {}, non-finite {}, payload {}, line {}), queue overflows {}",
        c.accepted,
        c.dropped(),
        c.replayed,
        c.checksum,
        c.truncated,
        c.cobs,
        c.oversize,
        c.non_finite,
        c.payload,
        c.line,
        c.queue_full
    )
}

/// Queue overflows: the trailer's last word.
fn queue_full(t: &[u32; TRAILER_WORDS]) -> u32 {
    Counters::of(t).queue_full
}

/// Checks the decoder's counters (`LinkStats` and queue overflows) against the schedule;
/// the counters in words when they match.
fn check_counters(name: &str, t: &[u32; TRAILER_WORDS], e: &Expected) -> Result<String, String> {
    let c = Counters::of(t);
    let checks = [
        ("accepted = valid frames sent", c.accepted == e.accepted),
        ("queue overflows", c.queue_full == e.queue_full),
        ("dropped = junk frames sent", c.dropped() == e.junk),
        ("replayed", c.replayed == e.replayed),
        ("oversize", c.oversize == e.oversize),
        ("non-finite", c.non_finite == e.non_finite),
        ("line errors", c.line == 0),
        ("checksum ≥ corrupted frames", c.checksum >= e.checksum),
        ("truncated ≥ short frames", c.truncated >= e.truncated),
        ("COBS ≥ bad COBS frames", c.cobs >= e.cobs),
        ("payload ≥ bad payload frames", c.payload >= e.payload),
    ];
    if let Some((what, _)) = checks.iter().find(|(_, ok)| !ok) {
        return Err(format!(
            "{name}: decoder counters wrong ({what}): got {}, expected {e:?}",
            counters_line(t)
        ));
    }
    Ok(counters_line(t))
}

/// Net counts (marker overhead removed), one per period.
fn net(counts: &[u64], overhead: u64, periods: usize) -> Result<Vec<u64>, String> {
    if counts.len() != periods {
        return Err(format!(
            "expected {periods} windows, the plugin saw {}",
            counts.len()
        ));
    }
    Ok(counts.iter().map(|c| c.saturating_sub(overhead)).collect())
}

/// The first period whose records differ, with the word.
fn first_difference(a: &[u8], b: &[u8]) -> Option<(usize, usize)> {
    let k = a.iter().zip(b).position(|(x, y)| x != y)?;
    Some((k / PERIOD_BYTES, (k % PERIOD_BYTES) / 4))
}

/// The cases of the record, in order: name, what is injected, the criterion.
fn cases(board: Board, budget: &FloodBudget) -> Cases {
    let fit = budget.fit_clock_hz.map_or_else(
        || "no clock to fit (reported)".to_owned(),
        |hz| {
            format!(
                "line-rate worst case (tick + decoder) at {CYCLES_PER_INSTRUCTION} cycles/instruction \
                 ≤ {:.0} % of 1 ms at {} MHz",
                100.0 * PERIOD_SHARE,
                hz / 1_000_000
            )
        },
    );
    Cases::new(vec![
        (
            "junk_at_line_rate",
            format!(
                "{} junk bytes in each of {} periods on top of the valid commands (the UART \
                 carries 11.52 bytes a period): replayed, corrupted, truncated, bad-COBS, oversize, \
                 NaN, bad-payload and noise frames",
                schedule::JUNK_BYTES_PER_PERIOD,
                schedule::PERIODS
            ),
            "output records bit-identical to the quiet run, drive running in ≥ half the \
             periods; every valid frame accepted, every junk frame dropped, drops by kind as \
             constructed"
                .to_owned(),
        ),
        (
            "junk_burst",
            format!(
                "a receive buffer's worth of junk at once in period {} (a period holds at \
                 most {MAX_PERIOD_BYTES} bytes)",
                schedule::JUNK_BURST_PERIOD
            ),
            format!(
                "nothing acted on (records identical); decoder ≤ {} instructions \
                 (budget.toml [flood.{board}] burst_link_max)",
                budget.burst_link_max
            ),
        ),
        (
            "command_burst",
            format!(
                "{} valid references in period {}; the command queue holds {QUEUE_CAPACITY}",
                schedule::COMMAND_BURST,
                schedule::COMMAND_BURST_PERIOD
            ),
            format!(
                "the overflow counted in both runs (by construction); tick ≤ {} and decoder ≤ {} \
                 instructions (budget.toml tick_max, burst_link_max)",
                budget.tick_max, budget.burst_link_max
            ),
        ),
        (
            "tick_timing",
            "the whole flood (all of the above)".to_owned(),
            format!(
                "tick instruction count equal in every period with and without the flood; \
                 tick ≤ {}, decoder per period ≤ {} (budget.toml); {fit}",
                budget.tick_max, budget.link_max
            ),
        ),
    ])
}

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
    let mut cases = cases(board, budget);
    let outcome = check(board, image, plugin, budget, stack_max, work, &mut cases);
    record::finish(record, "flood", board, cases, outcome)
}

fn check(
    board: Board,
    image: &Path,
    plugin: &Path,
    budget: &FloodBudget,
    stack_max: Option<u32>,
    work: &Path,
    cases: &mut Cases,
) -> Result<(), String> {
    std::fs::create_dir_all(work).map_err(|e| format!("cannot create {}: {e}", work.display()))?;
    let overhead = calibrate::overhead(board, image, plugin, work)?;
    let quiet = schedule::build(false);
    let flood = schedule::build(true);
    let n = schedule::PERIODS;
    let q = run_once(board, image, plugin, work, "quiet", &quiet, "tick")?;
    let f = run_once(board, image, plugin, work, "flood", &flood, "tick")?;
    let fl = run_once(board, image, plugin, work, "flood", &flood, "link")?;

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
    let mut quiet_expected = quiet.expected;
    quiet_expected.junk = 0;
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
            "tick instruction count differs in period {p}: quiet {}, flood {}",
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
        "flood on {board}: tick instructions per period identical with and without the flood: \
         max {tick_max} (period {tick_at}: {drained} queued commands), max {tick_max_single} with at most one"
    );
    println!(
        "flood on {board}: decoder per period at line rate: max {link_max} instructions \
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
                "tick + decoder worst case {worst} instructions ≤ {cycles} cycles at \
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
            let text = format!("tick + decoder worst case {worst} instructions (no clock to fit)");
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
        over("tick", tick_max, budget.tick_max),
        over("decoder per period", link_max, budget.link_max),
        over(
            "decoder, burst",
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
             commands only",
            text(&identical),
            text(&counted_flood)
        ),
        identical.is_ok() && drive.is_ok() && counted_quiet.is_ok() && counted_flood.is_ok(),
    );
    cases.set(
        "junk_burst",
        format!(
            "decoder {burst} instructions for the {burst_bytes} bytes; {}",
            text(&identical)
        ),
        identical.is_ok() && burst <= budget.burst_link_max,
    );
    let (qf_quiet, qf_flood) = (queue_full(&q.trailer), queue_full(&f.trailer));
    cases.set(
        "command_burst",
        format!(
            "queue overflows counted: {qf_quiet} quiet, {qf_flood} flood (expected {}); tick \
             draining {drained} queued commands: {tick_max} instructions; decoder \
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
            "{}; tick max {tick_max} quiet, {tick_max_flood} flood ({tick_max_single} with ≤ 1 \
             command); decoder per period max {link_max} ({bytes} bytes); {}",
            match &tick_same {
                Ok(()) => format!("tick instruction count identical in all {n} periods"),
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
            "flood on {board}: stack of the flood loop (decoder, tick, semihosting): {used} bytes (max {max})"
        );
    }
    fit?;
    match bounded.into_iter().next() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn expected() -> Expected {
        Expected {
            accepted: 10,
            queue_full: 2,
            junk: 8,
            replayed: 1,
            oversize: 1,
            non_finite: 1,
            checksum: 1,
            truncated: 1,
            cobs: 1,
            payload: 1,
            noise: 1,
        }
    }

    /// accepted, oversize, line, cobs, truncated, checksum, payload, non_finite,
    /// replayed, queue_full: the noise frame counted as a COBS error.
    const GOOD: [u32; TRAILER_WORDS] = [10, 1, 0, 2, 1, 1, 1, 1, 1, 2];

    #[test]
    fn counters_by_construction_pass() {
        let line = check_counters("t", &GOOD, &expected()).unwrap();
        // dropped = oversize 1 + COBS 2 + truncated 1 + checksum 1 + payload 1 +
        // non-finite 1 + replayed 1 = 8 = the junk frames sent.
        assert!(
            line.starts_with("accepted 10, dropped 8 (replayed 1"),
            "{line}"
        );
        assert!(line.ends_with("queue overflows 2"), "{line}");
        assert_eq!(queue_full(&GOOD), 2);
    }

    #[test]
    fn any_counter_off_by_one_fails() {
        for k in 0..TRAILER_WORDS {
            for delta in [1i64, -1] {
                let mut t = GOOD;
                t[k] = (i64::from(t[k]) + delta).max(0) as u32;
                if t != GOOD {
                    assert!(
                        check_counters("t", &t, &expected()).is_err(),
                        "word {k} {delta:+}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_first_differing_record_word_is_named() {
        let a = vec![0u8; 3 * PERIOD_BYTES];
        let mut b = a.clone();
        b[2 * PERIOD_BYTES + 4 * word::FLAGS + 1] = 1;
        assert_eq!(first_difference(&a, &b), Some((2, word::FLAGS)));
        assert_eq!(first_difference(&a, &a), None);
    }
}
