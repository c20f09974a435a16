//! Marker functions for the instruction-counting QEMU plugin
//! (`qemu-plugin/insncount.c`): it counts the instructions executed from the entry
//! of [`pil_probe_begin`] to the entry of [`pil_probe_end`], once per pair.
//!
//! The count includes a fixed overhead (the two calls, the marker bodies and
//! `black_box`), which the host removes by measuring an empty body first
//! (`calibrate`). The bodies differ so that LLVM's function merging cannot fold the
//! two markers into one address.

use core::arch::asm;
use core::hint::black_box;

/// Start marker. Must stay a real, exported, never-inlined function: the plugin
/// finds it by its symbol name.
#[unsafe(no_mangle)]
#[inline(never)]
pub extern "C" fn pil_probe_begin() {
    // SAFETY: a no-op instruction; it only makes the body differ from the end marker's.
    unsafe { asm!("nop", options(nomem, nostack, preserves_flags)) };
}

/// End marker (see [`pil_probe_begin`]).
#[unsafe(no_mangle)]
#[inline(never)]
pub extern "C" fn pil_probe_end() {
    // SAFETY: two no-op instructions, see `pil_probe_begin`.
    unsafe { asm!("nop", "nop", options(nomem, nostack, preserves_flags)) };
}

/// Runs `f(input)` between the two markers and returns its result.
///
/// `black_box` on the input after the start marker and on the output before the
/// end marker keeps the optimiser from hoisting the work out of the window. The
/// empty `asm!` after the end marker keeps its call out of tail position: a tail
/// call would put the caller's epilogue (`pop`) inside the window.
#[inline(always)]
pub fn measure<T, U>(input: T, f: impl FnOnce(T) -> U) -> U {
    pil_probe_begin();
    let y = black_box(f(black_box(input)));
    pil_probe_end();
    // SAFETY: emits no instruction; only orders code after the end marker's call.
    unsafe { asm!("", options(nomem, nostack, preserves_flags)) };
    y
}
