//! Linear least squares y = A·θ by SVD, with standard errors, residual RMS and R².
//!
//! The columns are scaled to unit norm before the decomposition, so that the rank test
//! compares excitation, not units; θ and its covariance are scaled back.

use nalgebra::{DMatrix, DVector};

/// Smallest singular value of the column-scaled A, relative to the largest, that counts
/// as excited.
pub const MIN_RELATIVE_SINGULAR_VALUE: f64 = 1e-8;

/// Why the fit has no unique answer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// Fewer rows than parameters (no degrees of freedom left for the residual).
    #[error("{rows} rows for {parameters} parameters: the log is too short")]
    TooFewRows {
        /// Rows of A.
        rows: usize,
        /// Columns of A.
        parameters: usize,
    },
    /// The log does not excite a parameter (or a combination led by it).
    #[error(
        "the log does not excite `{parameter}`: record the excitation profile (`ndo-smc-sil excite`)"
    )]
    NotExcited {
        /// The parameter with the largest share of the unexcited direction.
        parameter: &'static str,
    },
}

/// The least-squares solution and its statistics.
#[derive(Debug, Clone)]
pub struct Fit {
    /// θ̂, in column order.
    pub theta: Vec<f64>,
    /// Covariance of θ̂, σ̂²·(AᵀA)⁻¹.
    pub covariance: DMatrix<f64>,
    /// Residuals y − A·θ̂, per row.
    pub residual: Vec<f64>,
    /// √(mean of the squared residuals) (units of y).
    pub residual_rms: f64,
    /// Coefficient of determination 1 − SS_res / SS_tot (about the mean of y).
    pub r_squared: f64,
}

impl Fit {
    /// Standard error of parameter `i`, √Cov_ii.
    pub fn std_error(&self, i: usize) -> f64 {
        self.covariance[(i, i)].max(0.0).sqrt()
    }
}

/// Solves y ≈ A·θ; `names` names A's columns for the errors.
///
/// # Errors
/// [`FitError`]: too few rows, or a column (or combination) that the data do not excite.
pub fn least_squares(
    a: &DMatrix<f64>,
    y: &DVector<f64>,
    names: &[&'static str],
) -> Result<Fit, FitError> {
    let (rows, p) = a.shape();
    if rows <= p {
        return Err(FitError::TooFewRows {
            rows,
            parameters: p,
        });
    }
    let scale: Vec<f64> = (0..p).map(|j| a.column(j).norm()).collect();
    let name = |j: usize| names.get(j).copied().unwrap_or("?");
    if let Some(j) = scale.iter().position(|&s| !(s.is_finite() && s > 0.0)) {
        return Err(FitError::NotExcited { parameter: name(j) });
    }
    let mut scaled = a.clone();
    for (j, s) in scale.iter().enumerate() {
        scaled.column_mut(j).scale_mut(1.0 / s);
    }
    let svd = scaled.svd(true, true);
    let (Some(u), Some(v_t)) = (&svd.u, &svd.v_t) else {
        unreachable!("svd(true, true) computes U and Vᵀ")
    };
    let sv = &svd.singular_values;
    let largest = sv.max();
    let (weakest, smallest) = sv.argmin();
    if smallest.partial_cmp(&(MIN_RELATIVE_SINGULAR_VALUE * largest))
        != Some(std::cmp::Ordering::Greater)
    {
        let direction = v_t.row(weakest);
        let (lead, _) = direction.abs().transpose().argmax();
        return Err(FitError::NotExcited {
            parameter: name(lead),
        });
    }
    // φ = V Σ⁻¹ Uᵀ y; θ_j = φ_j / s_j.
    let uty = u.transpose() * y;
    let v = v_t.transpose();
    let inv_sv = sv.map(|s| 1.0 / s);
    let phi = &v * uty.component_mul(&inv_sv);
    let theta: Vec<f64> = phi.iter().zip(&scale).map(|(f, s)| f / s).collect();
    let fitted = a * DVector::from_column_slice(&theta);
    let residual: Vec<f64> = (y - fitted).iter().copied().collect();
    let ss_res: f64 = residual.iter().map(|e| e * e).sum();
    #[allow(clippy::cast_precision_loss)] // row counts
    let sigma2 = ss_res / (rows - p) as f64;
    // Cov(φ) = σ² V Σ⁻² Vᵀ; Cov(θ)_ij = Cov(φ)_ij / (s_i s_j).
    let inv_sv2 = DMatrix::from_diagonal(&inv_sv.map(|s| s * s));
    let mut covariance = &v * inv_sv2 * v.transpose() * sigma2;
    for i in 0..p {
        for j in 0..p {
            covariance[(i, j)] /= scale[i] * scale[j];
        }
    }
    Ok(Fit::from_residual(y, residual, theta, covariance))
}

impl Fit {
    /// The fit `theta` with `covariance`, and its `residual` against `y`, with the
    /// residual's RMS and R².
    pub(crate) fn from_residual(
        y: &DVector<f64>,
        residual: Vec<f64>,
        theta: Vec<f64>,
        covariance: DMatrix<f64>,
    ) -> Self {
        let ss_res: f64 = residual.iter().map(|e| e * e).sum();
        let mean = y.mean();
        let ss_tot: f64 = y.iter().map(|v| (v - mean) * (v - mean)).sum();
        #[allow(clippy::cast_precision_loss)] // row counts
        let residual_rms = (ss_res / residual.len().max(1) as f64).sqrt();
        Self {
            theta,
            covariance,
            residual,
            residual_rms,
            r_squared: if ss_tot > 0.0 {
                1.0 - ss_res / ss_tot
            } else {
                0.0
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndo_smc_plant::SplitMix64;

    /// y = 2·x₀ − 3·x₁ + 0.5 + noise of σ 0.1, 2000 rows.
    fn line(noise: f64) -> (DMatrix<f64>, DVector<f64>) {
        let mut rng = SplitMix64::new(7);
        let n = 2000;
        let mut a = DMatrix::zeros(n, 3);
        let mut y = DVector::zeros(n);
        for i in 0..n {
            let [x0, x1] = [rng.uniform() * 10.0, rng.uniform() * 1e-3];
            a[(i, 0)] = x0;
            a[(i, 1)] = x1;
            a[(i, 2)] = 1.0;
            y[i] = 2.0 * x0 - 3000.0 * x1 + 0.5 + noise * rng.normal_pair()[0];
        }
        (a, y)
    }

    #[test]
    fn recovers_the_coefficients_within_their_standard_errors() {
        let (a, y) = line(0.1);
        let fit = least_squares(&a, &y, &["x0", "x1", "one"]).unwrap();
        for (i, truth) in [2.0, -3000.0, 0.5].into_iter().enumerate() {
            let z = (fit.theta[i] - truth) / fit.std_error(i);
            assert!(
                z.abs() < 4.0,
                "θ{i} = {} ± {}",
                fit.theta[i],
                fit.std_error(i)
            );
        }
        assert!(
            (fit.residual_rms - 0.1).abs() < 0.01,
            "{}",
            fit.residual_rms
        );
        assert!(fit.r_squared > 0.99 && fit.r_squared < 1.0);
        // The standard error of the slope, from its textbook formula σ/√(Σ(x − x̄)²)
        // (x₀ and x₁ are independent, so nearly so here).
        let x0 = a.column(0);
        let m = x0.mean();
        let sxx: f64 = x0.iter().map(|x| (x - m) * (x - m)).sum();
        let expected = 0.1 / sxx.sqrt();
        assert!((fit.std_error(0) / expected - 1.0).abs() < 0.1);
    }

    #[test]
    fn an_exact_fit_has_zero_residual_and_an_unexcited_column_is_named() {
        let (a, y) = line(0.0);
        let fit = least_squares(&a, &y, &["x0", "x1", "one"]).unwrap();
        assert!(fit.residual_rms < 1e-9);
        let mut dead = a.clone();
        dead.column_mut(1).fill(0.0);
        let e = least_squares(&dead, &y, &["x0", "x1", "one"]).unwrap_err();
        assert_eq!(e, FitError::NotExcited { parameter: "x1" });
        let mut twin = a.clone();
        let c0 = twin.column(0).clone_owned();
        twin.column_mut(2).copy_from(&(c0 * 2.0));
        assert!(matches!(
            least_squares(&twin, &y, &["x0", "x1", "one"]),
            Err(FitError::NotExcited { .. })
        ));
        let short = a.rows(0, 3).clone_owned();
        assert!(matches!(
            least_squares(&short, &y.rows(0, 3).clone_owned(), &["x0", "x1", "one"]),
            Err(FitError::TooFewRows { .. })
        ));
    }
}
