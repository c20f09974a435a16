#![no_std]
//! What the PIL image and its host-side check share, compiled once for each side:
//! the replay file format (a [`Header`] carrying the controller's configuration, then
//! fixed-size [`Input`] / [`Output`] records) and the control step under test, the
//! `ndo-smc` outer loop and velocity law ([`Law`]); and the speed estimator's
//! measurement run ([`estimator`]).
//!
//! Both sides must produce bit-identical results, so nothing here uses std float
//! methods or `mul_add`; the core uses `libm` for its few transcendental calls.

pub mod calibration;
pub mod estimator;
pub mod flood;
pub mod header;
pub mod law;
pub mod record;
pub mod scalar;
mod wire;

pub use header::{HEADER_BYTES, Header, HeaderError, Probe, ScalarKind, VelocityKind};
pub use law::{BuildError, Law, Unmeasured, Visit, Window, WireScalar, build};
pub use record::{INPUT_BYTES, Input, OUTPUT_BYTES, OUTPUT_WORDS, Output, SIGNALS};
