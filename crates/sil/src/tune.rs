//! `ndo-smc-sil tune`: the velocity loop's gains tuned offline on an ensemble of
//! simulated runs, and checked on held-out runs (`docs/tune.md`).
//!
//! Bottom up: [`space`] (gains, and on encoder counts the speed estimator's bandwidth,
//! ↔ a vector of logarithms within bounds), [`ensemble`]
//! (indexed members and the evaluation of one member with one set of gains),
//! [`optimise`] (Nelder–Mead within an evaluation budget), [`cost`] (the cost and its
//! constraints), [`figure`] (the Pareto plot), [`record`] (what `tune.json` holds),
//! [`summary`] (the figure's series and the terminal summary), [`job`] (the command:
//! every weight's search, the held-out scores and the output files).

pub mod cost;
pub mod ensemble;
pub mod figure;
pub mod job;
pub mod optimise;
pub mod record;
pub mod space;
pub mod summary;

#[cfg(test)]
pub(crate) mod fixtures;
#[cfg(test)]
mod tests;
