//! Software-in-the-loop harness for the `ndo-smc` wheel-velocity controllers.
//!
//! Layers, bottom up; a module imports only from the layers below it (and, within a
//! layer, from the modules before it), checked by `cargo xtask test` (the xtask test
//! `the_sil_harness_keeps_to_its_layers`):
//!
//! 0. [`controller`], [`format`], [`output`], [`progress`]: names, number formatting,
//!    atomic files, progress bars; `batch::{shard, fingerprint, part, merge}`: shards of
//!    a batch, their part files and the merge (generic over the item).
//! 1. [`scenario`]: what a run simulates, as data with range checks (gains, reference,
//!    faults, soak, known deviations).
//! 2. [`sim`]: controllers behind one trait, the closed loop, fault injection, traces.
//! 3. [`plan`]: a scenario as validated jobs (every controller built once by the core's
//!    builders, their errors mapped to scenario paths), run in parallel.
//! 4. [`verdict`]: metrics, claims, agreement, golden traces, faults, soak, studies,
//!    budget: each returns its data plus [`verdict::Finding`]s. Then [`batch`]'s
//!    `error` and `job`: one batch job (the [`batch::Items`] sequence on the rayon pool,
//!    the [`batch::Job`] trait, its whole run, shard and merge) and its one error.
//! 5. [`report`]: report.md and its sections, JSON files, figures, replay files;
//!    [`export`]: a scenario's robot and gains as the board's parameter file;
//!    [`sweep`]: the robustness sweep alone, whole or one shard, and the merge.
//! 6. The tools on top of the harness: [`identify`] (the wheel-space model from a log by
//!    filtered least squares, the excitation profile and its SIL recording), then
//!    [`tune`] (gains tuned offline on an ensemble of runs, checked on held-out runs),
//!    then [`evaluate`] (one set of gains scored on ensemble members, whole or one shard).
//! 7. [`cli`] (the arguments) and [`run`] (the job, one step after another; the merge
//!    of any batch's parts).
//!
//! `docs/sil.md` describes every format; `docs/design.md` has the code map.

pub mod controller;
pub mod format;
pub mod output;
pub mod progress;

pub mod scenario;

pub mod sim;

pub mod plan;

pub mod verdict;

pub mod batch;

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
