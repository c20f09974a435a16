//! Blocks of a known number of instructions, to calibrate the instruction counter
//! and to compare it with SysTick.

use crate::probe::measure;
use crate::semihost::Console;
use core::arch::asm;
use cortex_m::peripheral::{SYST, syst::SystClkSource};
use ndo_smc_pil_kernel::calibration::{NOP_BLOCKS, REPEATS};
use ufmt::uwriteln;

/// Exactly `N` `nop` instructions, in a function of its own: inlined, a block of a
/// thousand would push Thumb-1 literal pools out of reach. So every block also
/// carries the same call overhead, which the host removes with the `N = 0` block.
#[inline(never)]
fn nops<const N: usize>() {
    // SAFETY: `nop` has no effect; `.rept` makes the count exact and independent
    // of the optimiser.
    unsafe {
        asm!(".rept {n}", "nop", ".endr", n = const N, options(nomem, nostack, preserves_flags))
    };
}

/// Expands `$block::<N>($args)` for every `N` of `NOP_BLOCKS`, in order.
macro_rules! each_block {
    ($block:ident($($arg:expr),*)) => {
        const _: () = assert!(NOP_BLOCKS.len() == 6, "update each_block! to match NOP_BLOCKS");
        $block::<{ NOP_BLOCKS[0] as usize }>($($arg),*);
        $block::<{ NOP_BLOCKS[1] as usize }>($($arg),*);
        $block::<{ NOP_BLOCKS[2] as usize }>($($arg),*);
        $block::<{ NOP_BLOCKS[3] as usize }>($($arg),*);
        $block::<{ NOP_BLOCKS[4] as usize }>($($arg),*);
        $block::<{ NOP_BLOCKS[5] as usize }>($($arg),*);
    };
}

fn counted_block<const N: usize>() {
    for _ in 0..REPEATS {
        measure((), |()| nops::<N>());
    }
}

/// Between the probe markers, in the order the host expects: an empty window
/// `REPEATS` times (the markers' own overhead, subtracted from step counts), then
/// each block of `NOP_BLOCKS` `REPEATS` times.
pub fn nop_blocks() {
    for _ in 0..REPEATS {
        measure((), |()| ());
    }
    each_block!(counted_block());
}

fn timed_block<const N: usize>(console: &mut Console) {
    for _ in 0..REPEATS {
        let start = SYST::get_current();
        nops::<N>();
        let end = SYST::get_current();
        // The counter counts down and wraps at 24 bits.
        let ticks = start.wrapping_sub(end) & 0x00FF_FFFF;
        let _ = uwriteln!(console, "systick nops={} ticks={}", N, ticks);
    }
}

/// Times each block with SysTick on the processor clock and prints
/// `systick nops=<N> ticks=<T>` lines.
pub fn systick(console: &mut Console) {
    // SAFETY: nothing else in this program uses the core peripherals.
    let mut p = unsafe { cortex_m::Peripherals::steal() };
    p.SYST.set_clock_source(SystClkSource::Core);
    p.SYST.set_reload(0x00FF_FFFF);
    p.SYST.clear_current();
    p.SYST.enable_counter();
    each_block!(timed_block(console));
}
