//! From a log to an estimate: regression, least squares, robot parameters.

use super::bounded::bounded_least_squares;
use super::fit::{Fit, FitError};
use super::log::Log;
use super::model::{Estimate, EstimateContext, Geometry, ModelError};
use super::regress::{
    CONTACT_SMOOTHING_SPEED, PARAMETERS, RegressError, Regression, RegressionConfig, regression,
};
use super::whiten::{ROUNDS, ar1_coefficient, whiten};
use nalgebra::DVector;

/// Default cutoff of the zero-phase low-pass \[Hz\].
pub const DEFAULT_CUTOFF_HZ: f64 = 5.0;

/// Coulomb smoothing speed when the wheel radius is not known \[rad/s\] (the plant's
/// 0.01 m/s at r = 0.05 m).
pub const DEFAULT_COULOMB_SPEED: f64 = 0.2;

/// How to identify.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdentifyOptions {
    /// Wheel radius and track width, if known (needed for m, I and the robot snippet).
    pub geometry: Option<Geometry>,
    /// Reflected wheel inertia to assume \[kg m²\] (≥ 0).
    pub wheel_inertia: f64,
    /// Cutoff of the zero-phase low-pass \[Hz\].
    pub cutoff_hz: f64,
}

impl Default for IdentifyOptions {
    fn default() -> Self {
        Self {
            geometry: None,
            wheel_inertia: 0.0,
            cutoff_hz: DEFAULT_CUTOFF_HZ,
        }
    }
}

/// Why a log cannot be identified.
#[derive(Debug, thiserror::Error)]
pub enum IdentifyError {
    /// The log is too short or the cutoff does not suit it.
    #[error(transparent)]
    Regress(#[from] RegressError),
    /// The fit has no unique answer.
    #[error(transparent)]
    Fit(#[from] FitError),
    /// An option is refused.
    #[error(transparent)]
    Model(#[from] ModelError),
}

/// The estimate with the regression and fit it came from (for the figure).
#[derive(Debug, Clone)]
pub struct Identified {
    /// The parameters.
    pub estimate: Estimate,
    /// The filtered regression.
    pub regression: Regression,
    /// The least-squares fit.
    pub fit: Fit,
}

/// The residuals y − A·θ of the (unwhitened) regression.
fn residual_of(regression: &Regression, theta: &[f64]) -> Vec<f64> {
    let fitted = &regression.a * DVector::from_column_slice(theta);
    (&regression.y - fitted).iter().copied().collect()
}

/// `fit`'s θ and covariance (from the whitened rows, whose errors are nearly
/// independent) with the residuals, their RMS and R² of the filtered torques, which
/// the figure and the summary show.
fn on_filtered_torques(regression: &Regression, fit: &Fit) -> Fit {
    let residual = residual_of(regression, &fit.theta);
    Fit::from_residual(
        &regression.y,
        residual,
        fit.theta.clone(),
        fit.covariance.clone(),
    )
}

/// A torque within this fraction of the log's largest |torque| counts as at the limit.
const AT_LIMIT: f64 = 1e-3;

/// Fraction of the samples (per wheel, the larger) whose |torque| sits at the log's
/// largest: a drive at its limit, where the torque logged is not what the wheel needed.
fn saturation(log: &Log, torque_max_abs: f64) -> f64 {
    if log.is_empty() || torque_max_abs <= 0.0 {
        return 0.0;
    }
    let at = |i: usize| {
        log.torque
            .iter()
            .filter(|t| t[i].abs() >= (1.0 - AT_LIMIT) * torque_max_abs)
            .count()
    };
    #[allow(clippy::cast_precision_loss)] // sample counts
    let share = at(0).max(at(1)) as f64 / log.len() as f64;
    share
}

/// Identifies the wheel-space model from `log`.
///
/// # Errors
/// [`IdentifyError`].
pub fn identify(log: &Log, options: &IdentifyOptions) -> Result<Identified, IdentifyError> {
    let iw = options.wheel_inertia;
    if !(iw.is_finite() && iw >= 0.0) {
        return Err(ModelError::WheelInertia(iw).into());
    }
    let coulomb_speed = options.geometry.map_or(DEFAULT_COULOMB_SPEED, |g| {
        CONTACT_SMOOTHING_SPEED / g.wheel_radius
    });
    let regression = regression(
        log,
        &RegressionConfig {
            cutoff_hz: options.cutoff_hz,
            coulomb_speed,
        },
    )?;
    let names = PARAMETERS.map(|p| p.0);
    // Friction is never negative: b ≥ 0, c_R ≥ 0, c_L ≥ 0 (a rough floor's slow random
    // force otherwise buys a negative b and the snippet would be refused).
    let lower = [None, None, Some(0.0), Some(0.0), Some(0.0)];
    let mut bounded = bounded_least_squares(&regression.a, &regression.y, &names, &lower)?;
    // The floor's slow force leaves correlated residuals: refit on rows with their
    // AR(1) part taken out (`whiten`), ρ from the previous round.
    let mut rho = 0.0;
    for _ in 0..ROUNDS {
        let residual = residual_of(&regression, &bounded.fit.theta);
        rho = ar1_coefficient(&residual, 2);
        let (a, y) = whiten(&regression.a, &regression.y, 2, rho);
        bounded = bounded_least_squares(&a, &y, &names, &lower)?;
    }
    let fit = on_filtered_torques(&regression, &bounded.fit);
    let torque_max_abs = log
        .torque
        .iter()
        .flatten()
        .fold(0.0_f64, |m, t| m.max(t.abs()));
    let estimate = Estimate::new(
        &fit,
        &EstimateContext {
            geometry: options.geometry,
            wheel_inertia: iw,
            rows: regression.rows(),
            cutoff_hz: options.cutoff_hz,
            torque_max_abs,
        },
        &bounded,
        saturation(log, torque_max_abs),
        rho,
    );
    Ok(Identified {
        estimate,
        regression,
        fit,
    })
}
