//! Verdicts: everything the harness judges, each returning its data plus [`Finding`]s.
//!
//! Reading order (each module imports only from those before it and from the layers
//! below): [`finding`] (the one verdict type) → [`metrics`] (spec §5) → [`error`] →
//! [`score`] (runs scored, once per trace) → [`rejected`] (periods the controller could
//! not use) → [`claims`] (the paper's claims, spec §6) → [`criteria`] (the scenario's own) →
//! [`golden`] (committed traces) → [`agreement`] (f32 vs Q16.16, golden) → [`faults`]
//! (fault cases, judged) → [`soak`] (an hour, first vs last
//! window) → [`studies`] (noise, equal accuracy, sweep) → [`budget`] (host step timing,
//! Cortex-M counts) → [`firmware`] (the PIL fault records) → [`known`] (the scenario's
//! `known_deviations` against the ids declared here).

pub mod agreement;
pub mod budget;
pub mod claims;
pub mod criteria;
pub mod error;
pub mod faults;
pub mod finding;
pub mod firmware;
pub mod golden;
pub mod known;
pub mod metrics;
pub mod rejected;
pub mod score;
pub mod soak;
pub mod studies;

pub use finding::{Finding, Verdict, unexpected};
