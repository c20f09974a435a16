#![no_std]
//! What the PIL image and its host-side check share, compiled once for each side:
//! the binary record format of the replay files and the step being replayed.
//!
//! Both sides must produce bit-identical results, so the step uses `libm` (never
//! std float methods) and no `mul_add`.

pub mod calibration;
pub mod record;
pub mod step;

pub use record::{INPUT_BYTES, Input, OUTPUT_BYTES, Output};
pub use step::placeholder_step;
