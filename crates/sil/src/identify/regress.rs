//! The wheel-space dynamics as a linear regression y = A·θ.
//!
//! The plant (crates/plant, `dynamics.rs`) integrates, per wheel i ∈ {R, L},
//!
//!   M·ẇ = τ − b_w·w − r·F,   F_i = μ_rr·N·tanh(r·w_i / 0.01) + c_v·r·w_i + σ_f·n_i,
//!
//! with M = [[d, k], [k, d]] = Tᵀ·diag(m, I)·T + I_w·I₂ (no centre-of-mass offset). With
//! the torque held over each sample interval (zero-order hold), the interval's mean of
//! the equation is exact for the forward difference:
//!
//!   τ_R,k = d·Δw_R/Δt + k·Δw_L/Δt + b·w̄_R + c_R·tanh(w̄_R / w_c)
//!   τ_L,k = k·Δw_R/Δt + d·Δw_L/Δt + b·w̄_L + c_L·tanh(w̄_L / w_c)
//!
//! with w̄ the interval's mean speed (trapezoid), b = b_w + r²·c_v the viscous damping
//! and c_i = r·μ_rr·N the Coulomb torque per wheel. Every column and the torques go
//! through the same [`ZeroPhaseLowPass`], then every `decimation`-th row is kept, so
//! that the residuals are roughly uncorrelated from row to row and the standard errors
//! mean what they say.

use super::filter::{FilterError, ZeroPhaseLowPass};
use super::log::{Log, MIN_ROWS};
use nalgebra::{DMatrix, DVector};

/// The parameters θ in column order, with their units.
pub const PARAMETERS: [(&str, &str); 5] = [
    ("inertia_diagonal", "kg m²"),
    ("inertia_coupling", "kg m²"),
    ("viscous_friction", "N m s/rad"),
    ("coulomb_right", "N m"),
    ("coulomb_left", "N m"),
];

/// The plant's Coulomb smoothing speed at the contact, 0.01 m/s \[m/s\].
pub const CONTACT_SMOOTHING_SPEED: f64 = ndo_smc_plant::COULOMB_SMOOTHING_SPEED;

/// How the regression is built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RegressionConfig {
    /// Cutoff of the zero-phase low-pass \[Hz\].
    pub cutoff_hz: f64,
    /// Wheel speed w_c at which the Coulomb term reaches tanh(1) \[rad/s\]: the plant's
    /// 0.01 m/s over the wheel radius.
    pub coulomb_speed: f64,
}

/// The filtered, decimated regression: `rows` rows per wheel, the right wheel's first.
#[derive(Debug, Clone)]
pub struct Regression {
    /// Regressor matrix A (2·rows × 5), columns as [`PARAMETERS`].
    pub a: DMatrix<f64>,
    /// Filtered torques y \[N m\].
    pub y: DVector<f64>,
    /// Time of each row (per wheel) \[s\].
    pub t: Vec<f64>,
    /// The log's sample rate, from the median interval \[Hz\].
    pub sample_hz: f64,
    /// Rows kept per wheel: every `decimation`-th filtered sample.
    pub decimation: usize,
}

impl Regression {
    /// Rows per wheel.
    pub fn rows(&self) -> usize {
        self.t.len()
    }
}

/// Median of the sample intervals \[s\] (`t` has at least two samples).
fn median_interval(t: &[f64]) -> f64 {
    let mut dt: Vec<f64> = t.windows(2).map(|p| p[1] - p[0]).collect();
    dt.sort_by(f64::total_cmp);
    dt[dt.len() / 2]
}

/// Why a log cannot be turned into a regression.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum RegressError {
    /// The cutoff does not suit the log's sample rate.
    #[error(transparent)]
    Filter(#[from] FilterError),
    /// Too few samples.
    #[error("the log has {rows} rows; identification needs at least {needed}")]
    TooShort {
        /// Rows in the log.
        rows: usize,
        /// Rows needed.
        needed: usize,
    },
}

/// The regression of `log` (time increasing, as [`Log::read`] checks).
///
/// # Errors
/// [`RegressError`]: a log shorter than [`MIN_ROWS`], or a cutoff that does not suit the
/// log's sample rate.
pub fn regression(log: &Log, config: &RegressionConfig) -> Result<Regression, RegressError> {
    if log.len() < MIN_ROWS {
        return Err(RegressError::TooShort {
            rows: log.len(),
            needed: MIN_ROWS,
        });
    }
    let sample_hz = 1.0 / median_interval(&log.t);
    let lp = ZeroPhaseLowPass::new(config.cutoff_hz, sample_hz)?;
    let n = log.len() - 1;
    // Raw columns, per interval k: [τ, Δw/Δt, w̄, tanh(w̄/w_c)] per wheel.
    let mut raw: Vec<Vec<f64>> = (0..8).map(|_| Vec::with_capacity(n)).collect();
    for k in 0..n {
        let dt = log.t[k + 1] - log.t[k];
        for i in 0..2 {
            let mean = 0.5 * (log.w[k][i] + log.w[k + 1][i]);
            raw[i].push(log.torque[k][i]);
            raw[2 + i].push((log.w[k + 1][i] - log.w[k][i]) / dt);
            raw[4 + i].push(mean);
            raw[6 + i].push((mean / config.coulomb_speed).tanh());
        }
    }
    let f: Vec<Vec<f64>> = raw.iter().map(|c| lp.apply(c)).collect();
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // a small positive ratio
    let decimation = ((sample_hz / (4.0 * config.cutoff_hz)).floor() as usize).max(1);
    let keep: Vec<usize> = (0..n).step_by(decimation).collect();
    let rows = keep.len();
    let mut a = DMatrix::zeros(2 * rows, PARAMETERS.len());
    let mut y = DVector::zeros(2 * rows);
    for (j, &k) in keep.iter().enumerate() {
        for i in 0..2 {
            let row = i * rows + j;
            y[row] = f[i][k];
            a[(row, 0)] = f[2 + i][k];
            a[(row, 1)] = f[3 - i][k];
            a[(row, 2)] = f[4 + i][k];
            a[(row, 3 + i)] = f[6 + i][k];
        }
    }
    Ok(Regression {
        a,
        y,
        t: keep.iter().map(|&k| log.t[k]).collect(),
        sample_hz,
        decimation,
    })
}
