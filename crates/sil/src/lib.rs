//! Software-in-the-loop harness for the `ndo-smc` wheel-velocity controllers.
//!
//! This crate holds everything that works on recorded runs: the [`trace::Trace`]
//! format, the metrics of the reference scenario ([`metrics`]), the paper's claims
//! ([`claims`]), golden-trace regression checks ([`golden`]), figures ([`plots`]),
//! the Markdown report ([`report`]) and atomic file output ([`output`]).
//! The closed loop (core controller against the plant) plugs in on top of these;
//! it is not wired yet, see [`run`].

pub mod agreement;
pub mod budget;
pub mod claims;
pub mod cli;
pub mod closed_loop;
pub mod controller;
pub mod golden;
mod job;
pub mod law;
pub mod metrics;
pub mod output;
pub mod plan;
pub mod plots;
pub mod progress;
pub mod replay;
pub mod report;
pub mod run;
pub mod scenario;
pub mod studies;
pub mod trace;

#[cfg(test)]
mod test_util;
