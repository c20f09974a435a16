//! Software-in-the-loop harness for the `ndo-smc` wheel-velocity controllers.
//!
//! A [`scenario::Scenario`] (TOML, validated up front) becomes a [`plan::Plan`] of
//! closed-loop runs ([`closed_loop`]) of controllers behind the [`law::ControlLaw`] trait
//! against the plant. Each run is a [`trace::Trace`], scored with the metrics of the
//! reference scenario ([`metrics`]) and the paper's claims ([`claims`]), checked against
//! the other implementations and golden traces ([`agreement`], [`golden`]), extended by
//! [`studies`] and a cycle-time [`budget`], and written as figures ([`plots`]), replay
//! files for the firmware ([`replay`]) and a Markdown report ([`report`]), atomically
//! ([`output`]). [`run::run`] does all of it; `docs/sil.md` describes every format.

pub mod agreement;
pub mod budget;
pub mod claims;
pub mod cli;
pub mod closed_loop;
pub mod controller;
pub mod fault;
pub mod fault_run;
pub mod firmware_faults;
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
pub mod soak;
pub mod studies;
pub mod trace;

#[cfg(test)]
mod test_util;
