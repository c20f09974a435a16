//! The instruction-count calibration schedule, shared so that the host knows, by
//! construction, how many instructions each measured block holds.

/// Numbers of `nop` instructions in the calibration blocks, in run order.
pub const NOP_BLOCKS: [u32; 6] = [0, 1, 2, 10, 100, 1000];

/// How many times each block runs (consecutively) between the probe markers. The
/// run order is: an empty window `REPEATS` times, then each block of [`NOP_BLOCKS`]
/// `REPEATS` times.
pub const REPEATS: usize = 3;
