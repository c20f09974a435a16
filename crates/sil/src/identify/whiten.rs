//! Generalised least squares for a floor's slow random force: the residuals' first-order
//! autoregression taken out of every row (iterated Cochrane–Orcutt).
//!
//! On a rough floor the model misses the terrain's random force σ_f·n(t), a slow
//! process (its pole is at 8 rad/s) that the robot also accelerates under. Ordinary
//! least squares weighs its low-frequency residuals like independent ones and m and I
//! scatter by 10 % and more on a light robot. With the residuals e_k ≈ ρ·e_{k−1} + ε_k,
//! the rows y_k − ρ·y_{k−1} = (A_k − ρ·A_{k−1})·θ + ε_k have nearly independent
//! errors: the same linear equation, weighted toward the frequencies where the
//! robot's inertia and not the floor sets the torque. ρ comes from the previous fit's
//! residuals; a few rounds settle it.

use nalgebra::{DMatrix, DVector};

/// Rounds of estimating ρ and refitting.
pub const ROUNDS: usize = 3;

/// |ρ| is held below this, so that the transformed rows never vanish.
const RHO_LIMIT: f64 = 0.999;

/// The lag-1 autocorrelation of `residual`, `blocks` equal blocks (one per wheel) laid
/// end to end, pooled over the blocks and held within ±[`RHO_LIMIT`]; 0 when the
/// residuals are all zero.
pub fn ar1_coefficient(residual: &[f64], blocks: usize) -> f64 {
    let n = residual.len() / blocks.max(1);
    let (mut lagged, mut power) = (0.0, 0.0);
    for block in residual.chunks(n.max(1)).take(blocks) {
        for pair in block.windows(2) {
            lagged += pair[1] * pair[0];
            power += pair[0] * pair[0];
        }
    }
    if power > 0.0 {
        (lagged / power).clamp(-RHO_LIMIT, RHO_LIMIT)
    } else {
        0.0
    }
}

/// Rows k ≥ 1 of each of the `blocks` blocks of (A, y) as x_k − ρ·x_{k−1}; each block
/// loses its first row.
pub fn whiten(
    a: &DMatrix<f64>,
    y: &DVector<f64>,
    blocks: usize,
    rho: f64,
) -> (DMatrix<f64>, DVector<f64>) {
    let (rows, p) = a.shape();
    let n = rows / blocks.max(1);
    let kept = blocks * n.saturating_sub(1);
    let mut aw = DMatrix::zeros(kept, p);
    let mut yw = DVector::zeros(kept);
    let mut out = 0;
    for b in 0..blocks {
        for k in 1..n {
            let (row, prev) = (b * n + k, b * n + k - 1);
            for j in 0..p {
                aw[(out, j)] = a[(row, j)] - rho * a[(prev, j)];
            }
            yw[out] = y[row] - rho * y[prev];
            out += 1;
        }
    }
    (aw, yw)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identify::fit::least_squares;
    use ndo_smc_plant::SplitMix64;

    /// y = 2·x + e with e an AR(1) process of coefficient 0.9 that x partly follows (x
    /// is correlated with e's slow part, as the robot's acceleration is with the floor's
    /// force), two blocks.
    fn data() -> (DMatrix<f64>, DVector<f64>) {
        let mut rng = SplitMix64::new(11);
        let n = 4000;
        let mut a = DMatrix::zeros(2 * n, 1);
        let mut y = DVector::zeros(2 * n);
        for b in 0..2 {
            let mut e = 0.0;
            for k in 0..n {
                e = 0.9 * e + 0.3 * rng.normal_pair()[0];
                let x = rng.normal_pair()[0] + 0.5 * e;
                a[(b * n + k, 0)] = x;
                y[b * n + k] = 2.0 * x + e;
            }
        }
        (a, y)
    }

    #[test]
    fn the_coefficient_is_found_and_whitening_removes_most_of_the_bias() {
        let (a, y) = data();
        let ordinary = least_squares(&a, &y, &["x"]).unwrap();
        let rho = ar1_coefficient(&ordinary.residual, 2);
        assert!(rho > 0.5 && rho < 0.95, "{rho}");
        let (aw, yw) = whiten(&a, &y, 2, rho);
        assert_eq!(aw.nrows(), a.nrows() - 2);
        let gls = least_squares(&aw, &yw, &["x"]).unwrap();
        let (bias_ols, bias_gls) = ((ordinary.theta[0] - 2.0).abs(), (gls.theta[0] - 2.0).abs());
        assert!(bias_gls < 0.5 * bias_ols, "OLS {bias_ols}, GLS {bias_gls}");
    }

    #[test]
    fn white_residuals_give_a_small_coefficient_and_zero_gives_zero() {
        let mut rng = SplitMix64::new(5);
        let e: Vec<f64> = (0..5000).map(|_| rng.normal_pair()[0]).collect();
        assert!(ar1_coefficient(&e, 2).abs() < 0.05);
        assert_eq!(ar1_coefficient(&[0.0; 10], 2), 0.0);
    }
}
