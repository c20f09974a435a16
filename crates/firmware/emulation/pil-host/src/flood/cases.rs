//! The flood check's cases, as the SIL report lists them (name, what is injected, the
//! criterion); `flood.rs` fills in what was measured.

use super::schedule;
use super::{CYCLES_PER_INSTRUCTION, FloodBudget, PERIOD_SHARE};
use crate::board::Board;
use crate::record::Cases;
use ndo_smc_pil_kernel::flood::{MAX_PERIOD_BYTES, QUEUE_CAPACITY};

/// The cases of the record, in order: name, what is injected, the criterion.
pub fn cases(board: Board, budget: &FloodBudget) -> Cases {
    let fit = budget.fit_clock_hz.map_or_else(
        || "no clock to fit (reported)".to_owned(),
        |hz| {
            format!(
                "line-rate worst case (control period + receiver) at {CYCLES_PER_INSTRUCTION} cycles/instruction \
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
                "{} junk bytes in each of {} periods without a valid request (the link carries \
                 {} bytes a period): corrupted, truncated, bad-COBS, oversize, other-version, \
                 NaN, bad-payload and noise frames",
                schedule::JUNK_BYTES_PER_PERIOD,
                schedule::PERIODS,
                schedule::JUNK_BYTES_PER_PERIOD
            ),
            "output records bit-identical to the quiet run, drive running in ≥ half the \
             periods; every valid request accepted, every junk frame dropped unread, drops by kind \
             as constructed"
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
                "nothing acted on (records identical); receiver ≤ {} instructions \
                 (budget.toml [flood.{board}] burst_link_max)",
                budget.burst_link_max
            ),
        ),
        (
            "command_burst",
            format!(
                "{} valid references in period {}; the request queue holds {QUEUE_CAPACITY}",
                schedule::COMMAND_BURST,
                schedule::COMMAND_BURST_PERIOD
            ),
            format!(
                "the overflow counted in both runs (by construction); control period ≤ {} and receiver ≤ {} \
                 instructions (budget.toml tick_max, burst_link_max)",
                budget.tick_max, budget.burst_link_max
            ),
        ),
        (
            "tick_timing",
            "the whole flood (all of the above)".to_owned(),
            format!(
                "control-period instruction count equal in every period with and without the \
                 flood; control period ≤ {}, receiver per period ≤ {} (budget.toml); {fit}",
                budget.tick_max, budget.link_max
            ),
        ),
    ])
}
