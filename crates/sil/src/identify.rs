//! System identification of the robot's wheel-space model from a log, and the excitation
//! that records such a log.
//!
//! Reading order: [`log`] (the CSV) → [`filter`] (the zero-phase low-pass) → [`regress`]
//! (the plant's dynamics as y = A·θ) → [`fit`] (least squares) → [`bounded`]
//! (friction held ≥ 0) → [`whiten`] (the floor's slow force) → [`model`] (θ as robot
//! parameters, the `[robots.NAME]` snippet) → [`pipeline`] (log to estimate) →
//! [`excite`] (the profile) → [`figure`] (residuals) → [`record`] (a SIL log of a
//! profile) → [`accuracy`] (drawn robots) → [`command`] (`identify`, `excite`).
//! `docs/identify.md` describes the method and its accuracy.

pub mod accuracy;
pub mod bounded;
pub mod command;
pub mod excite;
pub mod figure;
pub mod filter;
pub mod fit;
pub mod log;
pub mod model;
pub mod pipeline;
pub mod record;
pub mod regress;
pub mod whiten;

#[cfg(test)]
mod tests;
