//! Software-in-the-loop harness for the `ndo-smc` wheel-velocity controllers.
//!
//! Read bottom up: names and files, the parts of a [`batch`], [`scenario`], [`sim`],
//! [`plan`], [`verdict`], the batch job, [`report`], then the tools on top ([`sweep`], [`export`], [`identify`],
//! [`tune`], [`evaluate`]) and [`cli`] / [`run`]. A module imports only from the layers
//! below it; the layer table is in `docs/design.md` ("Layers"), which the xtask test
//! `the_sil_harness_keeps_to_its_layers` reads and checks the sources against.
//!
//! `docs/sil.md` describes every format; `docs/design.md` has the code map.

pub mod controller;
pub mod format;
pub mod output;
pub mod progress;

pub mod batch;

pub mod scenario;

pub mod sim;

pub mod plan;

pub mod verdict;

pub mod report;

pub mod export;
pub mod sweep;

pub mod identify;
pub mod tune;

pub mod evaluate;

pub mod cli;
pub mod run;

#[cfg(test)]
mod test_util;
