//! Least squares with lower bounds on some parameters: friction cannot be negative.
//!
//! On a rough floor the terrain's slow random force correlates with the speeds, and the
//! unconstrained fit trades it for a negative viscous friction. The bounded problem
//! min ‖y − A·θ‖² subject to θ_j ≥ l_j is convex; its optimum is the unconstrained
//! optimum of one face (a set of parameters held at their bounds). With at most a few
//! bounded parameters every face is solved and the feasible one with the least residual
//! kept, which is the exact optimum (no iteration to converge).

use super::fit::{Fit, FitError, least_squares};
use nalgebra::{DMatrix, DVector};

/// Most bounded parameters (2ⁿ faces are solved).
pub const MAX_BOUNDED: usize = 6;

/// A bounded fit: the fit, with the parameters held at their bound.
#[derive(Debug, Clone)]
pub struct BoundedFit {
    /// θ̂ (held parameters at their bound, with zero variance) and its statistics.
    pub fit: Fit,
    /// Indices of the parameters held at their bound, ascending.
    pub held: Vec<usize>,
    /// The unconstrained fit's θ̂ and standard errors (what the log alone says).
    pub unconstrained: Fit,
}

/// Solves y ≈ A·θ with θ_j ≥ `lower[j]` where it is `Some`.
///
/// # Errors
/// [`FitError`] as [`least_squares`]; the unconstrained problem must be well posed.
///
/// # Panics
/// If more than [`MAX_BOUNDED`] parameters are bounded or `lower` is not one per column.
pub fn bounded_least_squares(
    a: &DMatrix<f64>,
    y: &DVector<f64>,
    names: &[&'static str],
    lower: &[Option<f64>],
) -> Result<BoundedFit, FitError> {
    let p = a.ncols();
    assert_eq!(lower.len(), p, "one bound (or None) per column");
    let bounded: Vec<usize> = (0..p).filter(|&j| lower[j].is_some()).collect();
    assert!(bounded.len() <= MAX_BOUNDED, "too many bounded parameters");
    let unconstrained = least_squares(a, y, names)?;
    let feasible = |theta: &[f64]| {
        bounded
            .iter()
            .all(|&j| lower[j].is_none_or(|l| theta[j] >= l))
    };
    if feasible(&unconstrained.theta) {
        return Ok(BoundedFit {
            fit: unconstrained.clone(),
            held: Vec::new(),
            unconstrained,
        });
    }
    let mut best: Option<(f64, Fit, Vec<usize>)> = None;
    for mask in 1..(1_usize << bounded.len()) {
        let held: Vec<usize> = bounded
            .iter()
            .enumerate()
            .filter(|(bit, _)| mask & (1 << bit) != 0)
            .map(|(_, &j)| j)
            .collect();
        let Some(fit) = face(a, y, names, lower, &held)? else {
            continue;
        };
        if !feasible(&fit.theta) {
            continue;
        }
        let ss: f64 = fit.residual.iter().map(|e| e * e).sum();
        if best.as_ref().is_none_or(|(b, _, _)| ss < *b) {
            best = Some((ss, fit, held));
        }
    }
    let Some((_, fit, held)) = best else {
        unreachable!("the face with every bounded parameter held is feasible and solvable")
    };
    Ok(BoundedFit {
        fit,
        held,
        unconstrained,
    })
}

/// The fit with the parameters `held` at their bounds and the rest free; `None` when
/// the free columns cannot be solved for (not excited on their own).
fn face(
    a: &DMatrix<f64>,
    y: &DVector<f64>,
    names: &[&'static str],
    lower: &[Option<f64>],
    held: &[usize],
) -> Result<Option<Fit>, FitError> {
    let p = a.ncols();
    let free: Vec<usize> = (0..p).filter(|j| !held.contains(j)).collect();
    let mut target = y.clone();
    let mut theta = vec![0.0; p];
    for &j in held {
        let l = lower[j].unwrap_or(0.0);
        theta[j] = l;
        target -= a.column(j) * l;
    }
    let mut covariance = DMatrix::zeros(p, p);
    if free.is_empty() {
        let residual: Vec<f64> = target.iter().copied().collect();
        return Ok(Some(Fit::from_residual(y, residual, theta, covariance)));
    }
    let sub = a.select_columns(&free);
    let sub_names: Vec<&'static str> = free
        .iter()
        .map(|&j| names.get(j).copied().unwrap_or("?"))
        .collect();
    let fit = match least_squares(&sub, &target, &sub_names) {
        Ok(f) => f,
        Err(FitError::NotExcited { .. }) => return Ok(None),
        Err(e) => return Err(e),
    };
    for (i, &j) in free.iter().enumerate() {
        theta[j] = fit.theta[i];
        for (k, &l) in free.iter().enumerate() {
            covariance[(j, l)] = fit.covariance[(i, k)];
        }
    }
    Ok(Some(Fit::from_residual(y, fit.residual, theta, covariance)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndo_smc_plant::SplitMix64;

    /// y = 2·x₀ + β·x₁ + noise, x₁ correlated with x₀.
    fn data(beta: f64) -> (DMatrix<f64>, DVector<f64>) {
        let mut rng = SplitMix64::new(3);
        let n = 500;
        let mut a = DMatrix::zeros(n, 2);
        let mut y = DVector::zeros(n);
        for i in 0..n {
            let x0 = rng.uniform();
            let x1 = 0.5 * x0 + rng.uniform();
            a[(i, 0)] = x0;
            a[(i, 1)] = x1;
            y[i] = 2.0 * x0 + beta * x1 + 0.01 * rng.normal_pair()[0];
        }
        (a, y)
    }

    #[test]
    fn an_inactive_bound_changes_nothing() {
        let (a, y) = data(1.0);
        let f = bounded_least_squares(&a, &y, &["x0", "x1"], &[None, Some(0.0)]).unwrap();
        assert!(f.held.is_empty());
        assert_eq!(f.fit.theta, f.unconstrained.theta);
        assert!((f.fit.theta[1] - 1.0).abs() < 0.01, "{:?}", f.fit.theta);
    }

    #[test]
    fn a_violated_bound_holds_the_parameter_and_refits_the_rest() {
        let (a, y) = data(-0.3);
        let f = bounded_least_squares(&a, &y, &["x0", "x1"], &[None, Some(0.0)]).unwrap();
        assert!(
            f.unconstrained.theta[1] < -0.25,
            "{:?}",
            f.unconstrained.theta
        );
        assert_eq!(f.held, [1]);
        assert_eq!(f.fit.theta[1], 0.0);
        assert_eq!(f.fit.std_error(1), 0.0);
        // x₀ alone: the least-squares slope Σx₀y / Σx₀², not the unconstrained 2.
        let x0 = a.column(0);
        let expected = x0.dot(&y) / x0.dot(&x0);
        assert!((f.fit.theta[0] - expected).abs() < 1e-9);
        assert!(f.fit.residual_rms > f.unconstrained.residual_rms);
    }
}
