//! Stack-depth measurement by painting: fill the free stack below the current stack
//! pointer with a pattern, run the code, then find the lowest word that no longer
//! holds it.
//!
//! The depth is measured from the stack pointer inside [`paint`] (a few bytes below
//! its caller's), so it covers everything the caller runs afterwards at or below its
//! own frame: the code under test, and whatever else the caller's loop calls (the
//! semihosting reads and writes between steps; see docs/firmware.md, "Stack depth").
//! A word the code wrote with the pattern's own value would be missed (one in 2³²).

use crate::semihost::Console;
use core::ptr::{read_volatile, write_volatile};
use ufmt::uwriteln;

/// The paint.
const PATTERN: u32 = 0x5AC3_A53C;
/// Bytes left unpainted just below the stack pointer read in [`paint`]: its own
/// return address and saved registers go there after the read (the compiler may push
/// them after the body's first instructions). Depths below this read as this.
const GUARD: u32 = 64;
/// Most bytes painted: well above any depth measured here, and below the microbit's
/// 16 KiB of RAM less the image's static data and the replay buffers.
const WINDOW: u32 = 8 * 1024;

unsafe extern "C" {
    /// The lowest address the stack may grow to (cortex-m-rt's link.x: the end of the
    /// static data).
    static _stack_end: u32;
}

/// A painted stack region `[bottom, sp − GUARD)`, with `sp` the stack pointer [`paint`]
/// read (its caller's).
#[derive(Clone, Copy)]
pub struct Painted {
    bottom: u32,
    sp: u32,
}

/// Paints the free stack below the current stack pointer (at most [`WINDOW`] bytes).
#[inline(never)]
pub fn paint() -> Painted {
    let sp = cortex_m::register::msp::read() & !3;
    let top = sp.saturating_sub(GUARD);
    let end = &raw const _stack_end as u32;
    let bottom = top.saturating_sub(WINDOW).max(end);
    let mut a = bottom;
    while a < top {
        // SAFETY: `[bottom, top)` lies between the end of the static data and
        // `GUARD` bytes below the stack pointer, i.e. in stack memory no live frame
        // uses (this function's own frame fits in `GUARD`); words are aligned.
        unsafe { write_volatile(a as *mut u32, PATTERN) };
        a += 4;
    }
    Painted { bottom, sp }
}

/// The deepest stack use since [`paint`], in bytes below its stack pointer; `None` if
/// the use reached the bottom of the painted window (the depth is at least the window,
/// so not measured). Inlined, so that it adds no frame of its own.
#[inline(always)]
pub fn used(p: Painted) -> Option<u32> {
    let mut a = p.bottom;
    while a < p.sp.saturating_sub(GUARD) {
        // SAFETY: reads an aligned word of the region `paint` wrote, which is stack
        // memory below every live frame of the caller or free.
        if unsafe { read_volatile(a as *const u32) } != PATTERN {
            break;
        }
        a += 4;
    }
    (a > p.bottom).then_some(p.sp - a)
}

/// Prints `ndo-smc-pil: stack <what>: <n> bytes` (what the host parses), or that the
/// window was exhausted.
pub fn report(console: &mut Console, what: &str, used: Option<u32>) {
    let _ = match used {
        Some(n) => uwriteln!(console, "ndo-smc-pil: stack {}: {} bytes", what, n),
        None => uwriteln!(
            console,
            "ndo-smc-pil: stack {}: more than the {}-byte painted window",
            what,
            WINDOW
        ),
    };
}
