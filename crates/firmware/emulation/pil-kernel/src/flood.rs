//! The flood run's files (`<image> flood`), shared by image and host.
//!
//! **Schedule** (host → image): one entry per control period, in order: a
//! little-endian `u32` byte count n ≤ [`MAX_PERIOD_BYTES`], then the n bytes the UART
//! received during that period. The file's end ends the run.
//!
//! **Output** (image → host): one record of [`PERIOD_WORDS`] little-endian words per
//! period (the tick's `TickRecord` as words, see [`word`]), then a trailer of
//! [`TRAILER_WORDS`] words: the decoder's `LinkStats` in declaration order (accepted,
//! oversize, line, cobs, truncated, checksum, payload, non_finite, replayed) and the
//! commands dropped because the queue was full. A record holds nothing the rejected
//! frames could change unless they were acted on, so a flood of invalid frames must
//! leave every record bit-identical.

/// Most bytes one period of a schedule may carry.
pub const MAX_PERIOD_BYTES: usize = 255;

/// Words per output record.
pub const PERIOD_WORDS: usize = 28;

/// Bytes per output record.
pub const PERIOD_BYTES: usize = 4 * PERIOD_WORDS;

/// Words of the output's trailer.
pub const TRAILER_WORDS: usize = 10;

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
    /// Frames the decoder accepted so far.
    pub const ACCEPTED: usize = 23;
    /// Accepted commands dropped so far because the command queue was full.
    pub const QUEUE_FULL: usize = 24;
    /// The simulated wheel speeds \[rad/s\] (words 25–26).
    pub const SIM_SPEED: usize = 25;
    /// Commands waiting in the queue after the tick (always 0: the tick drains it).
    pub const QUEUED: usize = 27;
}

/// Commands the board's queue holds between two ticks: its
/// `heapless::spsc::Queue<Command, COMMAND_QUEUE>` with `COMMAND_QUEUE = 8` keeps one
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
