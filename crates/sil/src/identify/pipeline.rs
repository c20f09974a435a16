//! From a log to an estimate: regression, least squares, robot parameters.

use super::fit::{Fit, FitError, least_squares};
use super::log::Log;
use super::model::{Estimate, EstimateContext, Geometry, ModelError};
use super::regress::{
    CONTACT_SMOOTHING_SPEED, PARAMETERS, RegressError, Regression, RegressionConfig, regression,
};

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
    let fit = least_squares(&regression.a, &regression.y, &names)?;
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
    );
    Ok(Identified {
        estimate,
        regression,
        fit,
    })
}
