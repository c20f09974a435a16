//! `cargo xtask budget`: builds the PIL images and the instruction-counting plugin,
//! then measures the per-call instruction counts of the control steps on QEMU over
//! the reference-run inputs, writes `target/budget/counts.json` and fails if a count
//! exceeds `crates/firmware/budget.toml`.

use crate::firmware;
use crate::plan;
use crate::preflight;

/// Makes sure QEMU is there, then builds and measures.
pub fn run() -> u8 {
    if let Err(status) = preflight::qemu("budget") {
        return status;
    }
    let mut steps = firmware::build_images();
    steps.push(firmware::budget_step());
    plan::run("budget", &steps)
}
