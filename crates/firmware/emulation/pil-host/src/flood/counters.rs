//! The receiver's counters from the image's trailer, and their check against what the
//! schedule promises.

use super::schedule::Expected;
use ndo_smc_pil_kernel::flood::{TRAILER_WORDS, trailer};

/// The trailer by name, in `ndo_smc_pil_kernel::flood::trailer` order.
pub struct Counters {
    pub accepted: u32,
    pub dropped: u32,
    pub refused: u32,
    pub queue_full: u32,
    pub done: u32,
    pub oversize: u32,
    pub line: u32,
    pub cobs: u32,
    pub truncated: u32,
    pub checksum: u32,
    pub version: u32,
    pub payload: u32,
    pub non_finite: u32,
}

impl Counters {
    pub fn of(t: &[u32; TRAILER_WORDS]) -> Self {
        let w = |i: usize| t.get(i).copied().unwrap_or_default();
        let drop = |k: usize| w(trailer::DROPS + k);
        Self {
            accepted: w(trailer::ACCEPTED),
            dropped: w(trailer::DROPPED),
            refused: w(trailer::REFUSED),
            queue_full: w(trailer::QUEUE_FULL),
            done: w(trailer::DONE),
            oversize: drop(0),
            line: drop(1),
            cobs: drop(2),
            truncated: drop(3),
            checksum: drop(4),
            version: drop(5),
            payload: drop(6),
            non_finite: drop(7),
        }
    }

    /// The drops by kind, summed (must equal the receiver's own `dropped`).
    fn by_kind(&self) -> u32 {
        self.oversize
            + self.line
            + self.cobs
            + self.truncated
            + self.checksum
            + self.version
            + self.payload
            + self.non_finite
    }
}

/// The receiver's counters in words.
pub fn counters_line(t: &[u32; TRAILER_WORDS]) -> String {
    let c = Counters::of(t);
    format!(
        "accepted {}, dropped {} (checksum {}, truncated {}, COBS {}, oversize {}, version {}, \
         non-finite {}, payload {}, line {}), refused {}, queue overflows {}, done {}",
        c.accepted,
        c.dropped,
        c.checksum,
        c.truncated,
        c.cobs,
        c.oversize,
        c.version,
        c.non_finite,
        c.payload,
        c.line,
        c.refused,
        c.queue_full,
        c.done
    )
}

/// Checks the receiver's counters (and queue overflows, `Done` answers) against the
/// schedule; the counters in words when they match.
pub fn check_counters(
    name: &str,
    t: &[u32; TRAILER_WORDS],
    e: &Expected,
) -> Result<String, String> {
    let c = Counters::of(t);
    let checks = [
        ("accepted = valid requests sent", c.accepted == e.accepted),
        ("queue overflows", c.queue_full == e.queue_full),
        ("done answers", c.done == e.done),
        ("refused = 0", c.refused == 0),
        ("dropped = junk frames sent", c.dropped == e.junk),
        ("dropped = the sum by kind", c.dropped == c.by_kind()),
        ("oversize", c.oversize == e.oversize),
        ("version", c.version == e.version),
        ("non-finite", c.non_finite == e.non_finite),
        ("payload", c.payload == e.payload),
        ("line errors", c.line == 0),
        ("checksum ≥ corrupted frames", c.checksum >= e.checksum),
        ("truncated ≥ short frames", c.truncated >= e.truncated),
        ("COBS ≥ bad COBS frames", c.cobs >= e.cobs),
    ];
    if let Some((what, _)) = checks.iter().find(|(_, ok)| !ok) {
        return Err(format!(
            "{name}: receiver counters wrong ({what}): got {}, expected {e:?}",
            counters_line(t)
        ));
    }
    Ok(counters_line(t))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn expected() -> Expected {
        Expected {
            accepted: 10,
            queue_full: 2,
            done: 3,
            junk: 8,
            oversize: 1,
            version: 1,
            non_finite: 1,
            payload: 1,
            checksum: 1,
            truncated: 1,
            cobs: 1,
            noise: 1,
        }
    }

    /// accepted, dropped, refused, queue_full, done, then oversize, line, COBS,
    /// truncated, checksum, version, payload, non-finite: the noise frame counted as a
    /// COBS error.
    const GOOD: [u32; TRAILER_WORDS] = [10, 8, 0, 2, 3, 1, 0, 2, 1, 1, 1, 1, 1];

    #[test]
    fn counters_by_construction_pass() {
        let line = check_counters("t", &GOOD, &expected()).unwrap();
        assert!(
            line.starts_with("accepted 10, dropped 8 (checksum 1"),
            "{line}"
        );
        assert!(line.ends_with("queue overflows 2, done 3"), "{line}");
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
}
