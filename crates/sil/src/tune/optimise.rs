//! The derivative-free search: argmin's Nelder–Mead simplex within a budget of cost
//! evaluations. It draws no random numbers, so the same start and cost give the same
//! evaluations in the same order, bit for bit.

use argmin::core::{
    CostFunction, Error, Executor, IterState, KV, Problem, Solver, TerminationReason,
    TerminationStatus,
};
use argmin::solver::neldermead::NelderMead;
use std::cell::RefCell;

/// How the simplex starts and when it stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Stop at the end of the first iteration after this many cost evaluations (the
    /// start simplex alone takes n + 1; a shrink step n more, so a run can end up to n
    /// past the budget).
    pub evaluations: usize,
    /// Edge of the start simplex along every axis (ln units: 0.7 ≈ a factor of 2).
    pub step: f64,
    /// Stop earlier when the simplex's costs differ by less than this (standard deviation).
    pub tolerance: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            evaluations: 300,
            step: 0.7,
            tolerance: 1e-6,
        }
    }
}

/// Why the search could not run.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum OptimiseError {
    /// The start has no coordinates.
    #[error("the search space has no dimensions")]
    NoDimensions,
    /// argmin stopped with an error.
    #[error("Nelder-Mead: {0}")]
    Solver(String),
}

/// Every evaluation of a search, in order: the point and its cost.
pub type History = Vec<(Vec<f64>, f64)>;

struct Objective<'a> {
    cost: &'a dyn Fn(&[f64]) -> f64,
    history: &'a RefCell<History>,
}

impl CostFunction for Objective<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
        let c = (self.cost)(x);
        // NaN would break the simplex's ordering: treat it as the worst cost.
        let c = if c.is_nan() { f64::MAX } else { c };
        self.history.borrow_mut().push((x.clone(), c));
        Ok(c)
    }
}

type State = IterState<Vec<f64>, (), (), (), (), f64>;

/// Nelder–Mead that also stops when the evaluation budget is spent.
struct Budgeted<'a> {
    inner: NelderMead<Vec<f64>, f64>,
    evaluations: usize,
    history: &'a RefCell<History>,
}

impl<'a> Solver<Objective<'a>, State> for Budgeted<'a> {
    fn name(&self) -> &str {
        "Nelder-Mead within an evaluation budget"
    }

    fn init(
        &mut self,
        problem: &mut Problem<Objective<'a>>,
        state: State,
    ) -> Result<(State, Option<KV>), Error> {
        Solver::<Objective<'a>, State>::init(&mut self.inner, problem, state)
    }

    fn next_iter(
        &mut self,
        problem: &mut Problem<Objective<'a>>,
        state: State,
    ) -> Result<(State, Option<KV>), Error> {
        Solver::<Objective<'a>, State>::next_iter(&mut self.inner, problem, state)
    }

    fn terminate(&mut self, state: &State) -> TerminationStatus {
        let inner = Solver::<Objective<'a>, State>::terminate(&mut self.inner, state);
        if inner.terminated() {
            return inner;
        }
        if self.history.borrow().len() >= self.evaluations {
            TerminationStatus::Terminated(TerminationReason::SolverExit(
                "evaluation budget spent".into(),
            ))
        } else {
            TerminationStatus::NotTerminated
        }
    }
}

/// Minimises `cost` from `start` (the first simplex vertex; vertex i + 1 is `start` moved
/// by `settings.step` along axis i) and returns every evaluation in order.
///
/// # Errors
/// An empty `start`, or an error inside argmin.
pub fn minimise(
    start: &[f64],
    settings: &Settings,
    cost: &dyn Fn(&[f64]) -> f64,
) -> Result<History, OptimiseError> {
    if start.is_empty() {
        return Err(OptimiseError::NoDimensions);
    }
    let mut simplex = vec![start.to_vec()];
    for i in 0..start.len() {
        let mut v = start.to_vec();
        v[i] += settings.step;
        simplex.push(v);
    }
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(settings.tolerance)
        .map_err(|e| OptimiseError::Solver(e.to_string()))?;
    let history = RefCell::new(Vec::new());
    let objective = Objective {
        cost,
        history: &history,
    };
    let budgeted = Budgeted {
        inner: solver,
        evaluations: settings.evaluations,
        history: &history,
    };
    Executor::new(objective, budgeted)
        .timer(false)
        .run()
        .map_err(|e| OptimiseError::Solver(e.to_string()))?;
    Ok(history.into_inner())
}

/// The index of the lowest cost in `history` (the first one on a tie).
pub fn best(history: &History) -> Option<usize> {
    history
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.1.total_cmp(&b.1.1))
        .map(|(i, _)| i)
}
