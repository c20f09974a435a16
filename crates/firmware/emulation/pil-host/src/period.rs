//! The control period with the two-way link on (`<image> period`, `pil/src/period.rs`):
//! runs the image once under the instruction-count plugin, checks what each window
//! did, and gives the instruction counts per window kind for the budget.

use crate::calibrate::Counted;
use crate::stats::Stats;

/// Streaming periods the image measures (`STREAMING_PERIODS` there).
const STREAMING_PERIODS: usize = 200;
/// Parameter groups (`ParamGroup::ALL`).
const GROUPS: usize = 7;
/// Requests a full board request queue holds (8 slots, 7 usable). Working them off takes
/// one period more: each change is swapped in the period after the one that handed it
/// out, and the next waits until then.
const FULL_QUEUE: usize = 7;
/// Periods of a mixed full queue: the `SetParams` handed out (the light requests wait for
/// it), then swapped in with as many light answers as fit, then the rest.
const MIXED_PERIODS: usize = 3;
/// Answers the second period of a mixed full queue queues: the outgoing queue's 7 slots
/// less the one kept for the telemetry (the change's and five light requests'). The
/// third period answers the last one.
const MIXED_SECOND: u32 = 6;

/// The STM32F405's core clock \[Hz\] and control rate \[Hz\]: the cycles of one period.
pub const PERIOD_CYCLES: u64 = 168_000_000 / 1000;
/// The cycles of one period at a 10 kHz control rate (`cargo xtask fw --control-hz 10000`).
pub const PERIOD_CYCLES_10KHZ: u64 = 168_000_000 / 10_000;

/// What a window kind holds; the index is the image's `Window` number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A period with one reference request queued: handle, tick, telemetry.
    Streaming,
    /// The idle task's build of one `SetParams` candidate (`Built::new`).
    Build,
    /// A period working off a full request queue of `SetParams` (the last change swapped
    /// in, the next handed out), tick, telemetry.
    FullQueue,
    /// The largest telemetry frame's encoding (idle task).
    EncodeTelemetry,
    /// A period with a full request queue of one `SetParams` and light requests, tick,
    /// telemetry.
    Mixed,
    /// The period after a build: the change swapped in and answered, tick, telemetry.
    Swap,
}

impl Kind {
    /// Every kind, in the image's numbering.
    pub const ALL: [Kind; 6] = [
        Kind::Streaming,
        Kind::Build,
        Kind::FullQueue,
        Kind::EncodeTelemetry,
        Kind::Mixed,
        Kind::Swap,
    ];

    /// Windows of this kind in one run.
    fn windows(self) -> usize {
        match self {
            Kind::Streaming => STREAMING_PERIODS,
            Kind::Build | Kind::Swap => GROUPS,
            Kind::FullQueue => (FULL_QUEUE + 1) * GROUPS,
            Kind::EncodeTelemetry => 1,
            Kind::Mixed => MIXED_PERIODS * GROUPS,
        }
    }

    /// Whether the window holds a control period (tick and telemetry).
    pub fn ticks(self) -> bool {
        matches!(
            self,
            Kind::Streaming | Kind::FullQueue | Kind::Mixed | Kind::Swap
        )
    }
}

/// One window's record: kind, `Done` answers, telemetry flag.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Window {
    kind: u32,
    done: u32,
    flag: u32,
}

/// Checks the records against what the image must have done; returns the kind of each.
fn check(windows: &[Window]) -> Result<Vec<Kind>, String> {
    let expected: usize = Kind::ALL.iter().map(|k| k.windows()).sum();
    if windows.len() != expected {
        return Err(format!(
            "period: {} windows recorded, expected {expected}",
            windows.len()
        ));
    }
    let mut kinds = Vec::with_capacity(windows.len());
    let mut periods = 0usize;
    let mut full = 0usize;
    let mut mixed = 0usize;
    for (i, w) in windows.iter().enumerate() {
        let kind = *Kind::ALL
            .get(w.kind as usize)
            .ok_or(format!("period: window {i} has unknown kind {}", w.kind))?;
        let answers = match kind {
            Kind::Streaming | Kind::EncodeTelemetry => 0,
            Kind::Build | Kind::Swap => 1,
            Kind::FullQueue => {
                full += 1;
                // The first period of each queue only hands a change out.
                u32::from(full % (FULL_QUEUE + 1) != 1)
            }
            Kind::Mixed => {
                mixed += 1;
                match mixed % MIXED_PERIODS {
                    1 => 0,
                    2 => MIXED_SECOND,
                    _ => 1,
                }
            }
        };
        if w.done != answers {
            return Err(format!(
                "period: window {i} ({kind:?}) queued {} answers (Build: built; Swap, \
                 FullQueue: Done), \
                 expected {answers}",
                w.done
            ));
        }
        // At 500 Hz every second control period samples the telemetry; the encoding
        // has the largest frame's length.
        let flag = if kind.ticks() {
            periods += 1;
            u32::from(periods.is_multiple_of(2))
        } else {
            u32::from(kind == Kind::EncodeTelemetry)
        };
        if w.flag != flag {
            return Err(format!(
                "period: window {i} ({kind:?}) telemetry/full-frame flag {}, expected {flag}",
                w.flag
            ));
        }
        kinds.push(kind);
    }
    Ok(kinds)
}

fn parse(bytes: &[u8]) -> Result<Vec<Window>, String> {
    Ok(crate::words::triples(bytes, "period")?
        .into_iter()
        .map(|[kind, done, flag]| Window { kind, done, flag })
        .collect())
}

/// Runs the image's `period` mode; returns the statistics of each kind, in
/// [`Kind::ALL`]'s order, marker `overhead` removed.
pub fn measure(image: &Counted<'_>) -> Result<[Stats; 6], String> {
    let overhead = image.overhead;
    let (bytes, counts) = image.run("period")?;
    let kinds = check(&parse(&bytes)?)?;
    if counts.len() != kinds.len() {
        return Err(format!(
            "period: {} windows recorded, the plugin counted {}",
            kinds.len(),
            counts.len()
        ));
    }
    let per_kind = |k: Kind| -> Result<Stats, String> {
        let c: Vec<u64> = kinds
            .iter()
            .zip(&counts)
            .filter(|(kind, _)| **kind == k)
            .map(|(_, c)| *c)
            .collect();
        Stats::of(&c, overhead, k.windows())
    };
    Ok([
        per_kind(Kind::Streaming)?,
        per_kind(Kind::Build)?,
        per_kind(Kind::FullQueue)?,
        per_kind(Kind::EncodeTelemetry)?,
        per_kind(Kind::Mixed)?,
        per_kind(Kind::Swap)?,
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn good() -> Vec<Window> {
        let mut v = Vec::new();
        let mut periods = 0u32;
        let mut tick = |v: &mut Vec<Window>, kind: u32, done: u32| {
            periods += 1;
            v.push(Window {
                kind,
                done,
                flag: u32::from(periods.is_multiple_of(2)),
            });
        };
        for _ in 0..STREAMING_PERIODS {
            tick(&mut v, 0, 0);
        }
        for _ in 0..GROUPS {
            v.push(Window {
                kind: 1,
                done: 1,
                flag: 0,
            });
            tick(&mut v, 5, 1);
        }
        for _ in 0..GROUPS {
            tick(&mut v, 2, 0);
            for _ in 0..FULL_QUEUE {
                tick(&mut v, 2, 1);
            }
        }
        for _ in 0..GROUPS {
            tick(&mut v, 4, 0);
            tick(&mut v, 4, MIXED_SECOND);
            tick(&mut v, 4, 1);
        }
        v.push(Window {
            kind: 3,
            done: 0,
            flag: 1,
        });
        v
    }

    #[test]
    fn the_expected_records_pass() {
        let kinds = check(&good()).unwrap();
        assert_eq!(
            kinds.len(),
            STREAMING_PERIODS + 2 * GROUPS + (FULL_QUEUE + 1) * GROUPS + MIXED_PERIODS * GROUPS + 1
        );
        assert_eq!(kinds.last(), Some(&Kind::EncodeTelemetry));
    }

    #[test]
    fn a_refused_set_params_a_missing_sample_or_a_short_frame_fails() {
        let mut w = good();
        w[STREAMING_PERIODS].done = 0;
        assert!(check(&w).unwrap_err().contains("answers"));
        let mut w = good();
        w[1].flag = 0;
        assert!(check(&w).unwrap_err().contains("flag"));
        // A change answered in the period that took it (not built off the period).
        let full = STREAMING_PERIODS + 2 * GROUPS;
        let mut w = good();
        w[full].done = 1;
        assert!(check(&w).unwrap_err().contains("answers"));
        // Two changes answered in one period of the full queue (one period fewer).
        let mut w = good();
        w[full + 1].done = 2;
        assert!(check(&w).unwrap_err().contains("answers"));
        // The mixed queue's light requests answered before the change was swapped in.
        let mut w = good();
        let first_mixed = full + (FULL_QUEUE + 1) * GROUPS;
        w[first_mixed].done = MIXED_SECOND;
        assert!(check(&w).unwrap_err().contains("answers"));
        // A build that failed.
        let mut w = good();
        w[STREAMING_PERIODS].done = 0;
        assert!(check(&w).unwrap_err().contains("answers"));
        let mut w = good();
        if let Some(last) = w.last_mut() {
            last.flag = 0;
        }
        assert!(check(&w).is_err());
        let mut w = good();
        w.pop();
        assert!(check(&w).unwrap_err().contains("expected"));
    }

    #[test]
    fn records_parse_little_endian() {
        let bytes = [2, 0, 0, 0, 7, 0, 0, 0, 1, 0, 0, 0];
        assert_eq!(
            parse(&bytes),
            Ok(vec![Window {
                kind: 2,
                done: 7,
                flag: 1
            }])
        );
        assert!(parse(&bytes[..11]).is_err());
    }
}
