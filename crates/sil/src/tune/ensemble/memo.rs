//! Runs remembered: an evaluation is a pure function of the member and the gains, so a
//! set of members already run with the same controller, law and estimator is read back
//! instead of run again (the normaliser's gains that are also the scenario's, the
//! search's start, a vertex moved onto a bound where an earlier one was run, the winner).

use super::{Ensemble, Outcome};
use crate::controller::Controller;
use crate::scenario::LawConfig;
use crate::verdict::error::VerdictError;
use ndo_smc::EstimatorParams;
use std::cell::RefCell;
use std::collections::HashMap;
use std::ops::Range;

/// The outcomes of every set run through it, by what defines them.
#[derive(Debug, Default)]
pub struct Memo {
    /// The set, controller, law and estimator as written by `Debug` (every field, each
    /// float as its shortest round-trip decimal: equal keys are equal arguments), and the
    /// outcomes in index order.
    runs: RefCell<HashMap<String, Vec<Outcome>>>,
}

impl Memo {
    /// [`Ensemble::evaluate_set_with`], run only the first time these arguments are seen.
    ///
    /// # Errors
    /// As [`Ensemble::evaluate_set_with`] (an error is not remembered).
    pub fn evaluate_set_with(
        &self,
        ensemble: &Ensemble,
        set: Range<usize>,
        controller: Controller,
        law: &LawConfig,
        estimator: Option<&EstimatorParams>,
    ) -> Result<Vec<Outcome>, VerdictError> {
        let key = format!("{set:?} {controller:?} {law:?} {estimator:?}");
        if let Some(outcomes) = self.runs.borrow().get(&key) {
            return Ok(outcomes.clone());
        }
        let outcomes = ensemble.evaluate_set_with(set, controller, law, estimator)?;
        self.runs.borrow_mut().insert(key, outcomes.clone());
        Ok(outcomes)
    }

    /// How many distinct sets were run.
    pub fn len(&self) -> usize {
        self.runs.borrow().len()
    }

    /// `true` before the first run.
    pub fn is_empty(&self) -> bool {
        self.runs.borrow().is_empty()
    }
}
