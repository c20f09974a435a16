//! The flood run's files (`<image> flood`), shared by image and host.
//!
//! **Schedule** (host → image): one entry per control period, in order: a
//! little-endian `u32` byte count n ≤ [`MAX_PERIOD_BYTES`], then the n bytes the UART
//! received during that period. The file's end ends the run.
//!
//! **Output** (image → host): one record of [`PERIOD_WORDS`] little-endian words per
//! period (the tick's `TickRecord` as words, see [`word`]), then a trailer of
//! [`TRAILER_WORDS`] words (see [`trailer`]): the board receiver's accepted, dropped and
//! refused counts, the requests dropped because the queue was full, the `Done` answers,
//! and the dropped frames by `link::LinkError` kind. A record holds nothing the dropped
//! frames could change unless they were acted on, so a flood of malformed frames must
//! leave every record bit-identical.

/// Most bytes one period of a schedule may carry.
pub const MAX_PERIOD_BYTES: usize = 255;

/// Words per output record.
pub const PERIOD_WORDS: usize = 28;

/// Bytes per output record.
pub const PERIOD_BYTES: usize = 4 * PERIOD_WORDS;

/// Words of the output's trailer.
pub const TRAILER_WORDS: usize = trailer::DROPS + trailer::DROP_KINDS;

/// Word indices of the output's trailer.
pub mod trailer {
    /// Requests the receiver accepted.
    pub const ACCEPTED: usize = 0;
    /// Frames it dropped unread.
    pub const DROPPED: usize = 1;
    /// Requests the session rule refused (each answered).
    pub const REFUSED: usize = 2;
    /// Requests lost because the request queue was full.
    pub const QUEUE_FULL: usize = 3;
    /// `Done` answers the control periods queued.
    pub const DONE: usize = 4;
    /// First of the dropped frames by kind, in `link::LinkError`'s declaration order:
    /// oversize, line, COBS, truncated, checksum, version, payload, non-finite.
    pub const DROPS: usize = 5;
    /// Kinds of drop.
    pub const DROP_KINDS: usize = 8;
}

/// Word indices of an output record (`f32` as IEEE bits, pairs `[right, left]`).
pub mod word {
    /// Mode: 0 disarmed, 1 running, 2/3 over-speed right/left, 4/5 encoder stale right/left,
    /// 6 timing, 7/8 direction right/left, 9 open loop.
    pub const MODE: usize = 0;
    /// `period_us` \[µs\].
    pub const PERIOD_US: usize = 1;
    /// First of the eight signal pairs w, w_ref, w_ref_dot, s, d̂, τ, τ_applied, duty
    /// (words 2–17).
    pub const SIGNALS: usize = 2;
    /// Bit 0/1: duty saturated right/left; bit 8: command timed out.
    pub const FLAGS: usize = 18;
    /// Output: 0 run, 1 brake, 2 coast.
    pub const OUTPUT: usize = 19;
    /// The bridge duties written when running (words 20–21).
    pub const OUTPUT_DUTY: usize = 20;
    /// References the application refused so far.
    pub const REJECTED: usize = 22;
    /// Requests the receiver accepted so far.
    pub const ACCEPTED: usize = 23;
    /// Accepted requests dropped so far because the request queue was full.
    pub const QUEUE_FULL: usize = 24;
    /// The simulated wheel speeds \[rad/s\] (words 25–26).
    pub const SIM_SPEED: usize = 25;
    /// Requests waiting in the queue after the control period.
    pub const QUEUED: usize = 27;
}

/// Requests the board's queue holds between two control periods: its
/// `heapless::spsc::Queue<Incoming, REQUEST_QUEUE>` with `REQUEST_QUEUE = 8` keeps one
/// slot free.
pub const QUEUE_CAPACITY: usize = 7;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn record_words_fit_and_do_not_overlap() {
        let mut used = [false; PERIOD_WORDS];
        let fields = [
            (word::MODE, 1),
            (word::PERIOD_US, 1),
            (word::SIGNALS, 16),
            (word::FLAGS, 1),
            (word::OUTPUT, 1),
            (word::OUTPUT_DUTY, 2),
            (word::REJECTED, 1),
            (word::ACCEPTED, 1),
            (word::QUEUE_FULL, 1),
            (word::SIM_SPEED, 2),
            (word::QUEUED, 1),
        ];
        for (start, len) in fields {
            for slot in used.iter_mut().skip(start).take(len) {
                assert!(!*slot, "word {start} overlaps");
                *slot = true;
            }
        }
        assert!(used.iter().all(|u| *u), "every word is assigned");
        assert_eq!(PERIOD_BYTES, 112);
    }
}
