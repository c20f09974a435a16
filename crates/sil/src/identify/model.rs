//! The fitted wheel-space model as robot parameters: estimates with standard errors, the
//! `[robots.NAME]` snippet the scenario format reads, the JSON and the summary table.
//!
//! The fit determines M's two entries d and k; m, I and I_w enter them as
//! d + k = m·r²/2 + I_w and d − k = 2·I·r²/b² + I_w, so only two of the three can be
//! told apart. With the geometry (r, b) and an assumed I_w (0: folded into m and I):
//! m = 2·(d + k − I_w)/r², I = b²·(d − k − I_w)/(2·r²). M_n, what the controller uses,
//! is the same whatever I_w is assumed.

use super::bounded::BoundedFit;
use super::fit::Fit;
use super::regress::PARAMETERS;
use serde::Serialize;
use std::fmt::Write;

/// Wheel radius and track width \[m\], both finite and > 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Geometry {
    /// Wheel radius r \[m\].
    pub wheel_radius: f64,
    /// Track width b \[m\].
    pub track_width: f64,
}

/// Why a geometry or a robot name is refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// `--geometry` is not two positive numbers.
    #[error("--geometry: expected r,b in metres, both > 0 (e.g. 0.05,0.3), got {0:?}")]
    Geometry(String),
    /// `--wheel-inertia` is negative or not finite.
    #[error("--wheel-inertia: must be finite and >= 0 kg m², got {0}")]
    WheelInertia(f64),
    /// The name is not a TOML bare key.
    #[error("--name: use letters, digits, `_` and `-` only (a TOML key), got {0:?}")]
    Name(String),
    /// An identified physical parameter is not positive: the snippet would not run.
    #[error(
        "identified {parameter} = {value:.6} is not positive: the log does not excite the robot enough (or --wheel-inertia is too large)"
    )]
    NotPhysical {
        /// The parameter.
        parameter: &'static str,
        /// Its estimate.
        value: f64,
    },
}

impl Geometry {
    /// Parses `r,b` \[m\].
    ///
    /// # Errors
    /// [`ModelError::Geometry`] unless it is two finite numbers > 0.
    pub fn parse(text: &str) -> Result<Self, ModelError> {
        let bad = || ModelError::Geometry(text.to_string());
        let parts: Vec<f64> = text
            .split(',')
            .map(|p| p.trim().parse::<f64>().map_err(|_| bad()))
            .collect::<Result<_, _>>()?;
        match parts[..] {
            [r, b] if r.is_finite() && r > 0.0 && b.is_finite() && b > 0.0 => Ok(Self {
                wheel_radius: r,
                track_width: b,
            }),
            _ => Err(bad()),
        }
    }
}

/// Checks that `name` can be a `[robots.NAME]` key.
///
/// # Errors
/// [`ModelError::Name`].
pub fn check_name(name: &str) -> Result<(), ModelError> {
    let ok = !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if ok {
        Ok(())
    } else {
        Err(ModelError::Name(name.to_string()))
    }
}

/// A value and its standard error (same unit).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimated {
    /// The estimate.
    pub value: f64,
    /// Its standard error.
    pub std_error: f64,
}

/// Physical parameters, when the geometry is known.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BodyEstimate {
    /// The geometry given.
    pub geometry: Geometry,
    /// The reflected wheel inertia assumed \[kg m²\].
    pub wheel_inertia_assumed: f64,
    /// Body mass m \[kg\].
    pub mass: Estimated,
    /// Yaw inertia I about the axle midpoint \[kg m²\].
    pub yaw_inertia: Estimated,
    /// Coulomb force at each wheel's contact, c_i / r \[N\] (μ_rr·N in the SIL's terrain).
    pub coulomb_force: [f64; 2],
}

/// Everything `identify` found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Estimate {
    /// M's diagonal d \[kg m²\].
    pub inertia_diagonal: Estimated,
    /// M's off-diagonal k \[kg m²\].
    pub inertia_coupling: Estimated,
    /// Viscous friction b per wheel \[N m s/rad\] (b_w, plus r²·c_v of the floor).
    pub viscous_friction: Estimated,
    /// Coulomb torque per wheel `[R, L]` \[N m\].
    pub coulomb_torque: [Estimated; 2],
    /// m, I and the Coulomb forces, when the geometry is given.
    pub body: Option<BodyEstimate>,
    /// Residual RMS of the filtered torques \[N m\].
    pub residual_rms: f64,
    /// R² of the filtered torques \[-\].
    pub r_squared: f64,
    /// Rows per wheel in the fit (after decimation).
    pub rows: usize,
    /// The filter's cutoff \[Hz\].
    pub cutoff_hz: f64,
    /// Largest |torque| in the log \[N m\].
    pub torque_max_abs: f64,
    /// Fraction of the samples at the largest |torque| (the larger wheel's) \[-\]: a drive
    /// at its limit logs the limit, not the torque the wheel needed.
    pub saturated_fraction: f64,
    /// The lag-1 autocorrelation ρ of the fit's residuals that the rows were whitened
    /// with (`whiten`) \[-\].
    pub residual_ar1: f64,
    /// The parameters the log could not pin down, and why.
    pub not_pinned: Vec<NotPinned>,
}

/// Above this fraction of the samples at the torque limit `identify` warns.
pub const SATURATION_WARNING: f64 = 0.01;

/// A parameter whose standard error exceeds this fraction of its value is not pinned down.
pub const LOOSE_RELATIVE_ERROR: f64 = 0.5;

/// A parameter the log could not pin down.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NotPinned {
    /// Its name (`regress::PARAMETERS`).
    pub parameter: &'static str,
    /// What the log alone says: the unconstrained fit's value and standard error.
    pub unconstrained: Estimated,
    /// Held at its physical bound (0) instead of the unconstrained value.
    pub held_at_bound: bool,
    /// Why, in a sentence.
    pub why: String,
}

/// The parameters of `bounded` held at a bound or loosely determined.
fn not_pinned(bounded: &BoundedFit) -> Vec<NotPinned> {
    let names = PARAMETERS.map(|p| p.0);
    let mut out = Vec::new();
    for (j, name) in names.iter().enumerate() {
        let unconstrained = Estimated {
            value: bounded.unconstrained.theta[j],
            std_error: bounded.unconstrained.std_error(j),
        };
        let held = bounded.held.contains(&j);
        let value = bounded.fit.theta[j];
        let se = bounded.fit.std_error(j);
        let why = if held {
            format!(
                "the unconstrained fit gives {:.3e} ± {:.1e}, below 0: torque the model does not \
                 have (a rough floor's slow contact force) correlates with this column, so it is \
                 held at 0 and the rest refitted",
                unconstrained.value, unconstrained.std_error
            )
        } else if se > LOOSE_RELATIVE_ERROR * value.abs() {
            format!(
                "its standard error {se:.1e} exceeds {:.0} % of the value {value:.3e}: the log \
                 hardly excites it",
                LOOSE_RELATIVE_ERROR * 100.0
            )
        } else {
            continue;
        };
        out.push(NotPinned {
            parameter: name,
            unconstrained,
            held_at_bound: held,
            why,
        });
    }
    out
}

fn est(fit: &Fit, i: usize) -> Estimated {
    Estimated {
        value: fit.theta[i],
        std_error: fit.std_error(i),
    }
}

/// What besides the fit goes into an [`Estimate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimateContext {
    /// The geometry, if known.
    pub geometry: Option<Geometry>,
    /// The reflected wheel inertia to assume \[kg m²\].
    pub wheel_inertia: f64,
    /// Rows per wheel in the fit.
    pub rows: usize,
    /// The filter's cutoff \[Hz\].
    pub cutoff_hz: f64,
    /// Largest |torque| in the log \[N m\].
    pub torque_max_abs: f64,
}

impl Estimate {
    /// The estimate from a fit with parameters in `regress::PARAMETERS` order.
    pub fn new(
        fit: &Fit,
        ctx: &EstimateContext,
        bounded: &BoundedFit,
        saturated_fraction: f64,
        residual_ar1: f64,
    ) -> Self {
        let body = ctx.geometry.map(|g| {
            let (r, b) = (g.wheel_radius, g.track_width);
            let c = &fit.covariance;
            let (vd, vk, cdk) = (c[(0, 0)], c[(1, 1)], c[(0, 1)]);
            let (d, k) = (fit.theta[0], fit.theta[1]);
            let mass_gain = 2.0 / (r * r);
            let yaw_gain = b * b / (2.0 * r * r);
            BodyEstimate {
                geometry: g,
                wheel_inertia_assumed: ctx.wheel_inertia,
                mass: Estimated {
                    value: mass_gain * (d + k - ctx.wheel_inertia),
                    std_error: mass_gain * (vd + vk + 2.0 * cdk).max(0.0).sqrt(),
                },
                yaw_inertia: Estimated {
                    value: yaw_gain * (d - k - ctx.wheel_inertia),
                    std_error: yaw_gain * (vd + vk - 2.0 * cdk).max(0.0).sqrt(),
                },
                coulomb_force: [fit.theta[3] / r, fit.theta[4] / r],
            }
        });
        Self {
            inertia_diagonal: est(fit, 0),
            inertia_coupling: est(fit, 1),
            viscous_friction: est(fit, 2),
            coulomb_torque: [est(fit, 3), est(fit, 4)],
            body,
            residual_rms: fit.residual_rms,
            r_squared: fit.r_squared,
            rows: ctx.rows,
            cutoff_hz: ctx.cutoff_hz,
            torque_max_abs: ctx.torque_max_abs,
            saturated_fraction,
            residual_ar1,
            not_pinned: not_pinned(bounded),
        }
    }

    /// Warnings for the user: a log at the torque limit, parameters not pinned down.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        if self.saturated_fraction > SATURATION_WARNING {
            w.push(format!(
                "{:.1} % of the samples sit at the largest |torque| ({:.3} N m): the drive was \
                 at its limit or the log is clipped; where the torque applied at the limit is \
                 not the one logged (a current limit, a clipped log) those samples bias the fit, \
                 and a saturated loop follows the profile less; record again with a smaller \
                 amplitude (`excite --amplitude`, or a slower profile on the board)",
                100.0 * self.saturated_fraction,
                self.torque_max_abs
            ));
        }
        for n in &self.not_pinned {
            w.push(format!(
                "{} is not pinned down by the log: {}",
                n.parameter, n.why
            ));
        }
        w
    }

    /// The `[robots.NAME]` table for a scenario; `None` without the geometry.
    ///
    /// # Errors
    /// [`ModelError::NotPhysical`] when m or I come out ≤ 0, or b below 0 by more than
    /// two standard errors (the snippet would be refused by the scenario's checks).
    pub fn robot_snippet(&self, name: &str, source: &str) -> Result<Option<String>, ModelError> {
        let Some(body) = &self.body else {
            return Ok(None);
        };
        for (parameter, value) in [
            ("mass", body.mass.value),
            ("yaw_inertia", body.yaw_inertia.value),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ModelError::NotPhysical { parameter, value });
            }
        }
        let viscous = self.viscous_friction_for_model()?;
        let mut t = String::new();
        let _ = writeln!(
            t,
            "# Identified by `ndo-smc-sil identify` from {source}: {} rows per wheel, \
             {:.1} Hz zero-phase low-pass, R² = {:.4}, residual RMS {:.4} N m.\n\
             # Coulomb friction torque (not a robot field; the SIL's terrain mu_rr): \
             right {:.4} N m, left {:.4} N m.",
            self.rows,
            self.cutoff_hz,
            self.r_squared,
            self.residual_rms,
            self.coulomb_torque[0].value,
            self.coulomb_torque[1].value,
        );
        let _ = writeln!(t, "[robots.{name}]");
        let _ = writeln!(
            t,
            "mass = {:.6}              # [kg] ± {:.2e}",
            body.mass.value, body.mass.std_error
        );
        let _ = writeln!(
            t,
            "yaw_inertia = {:.6}       # [kg m²] about the axle midpoint ± {:.2e}",
            body.yaw_inertia.value, body.yaw_inertia.std_error
        );
        let _ = writeln!(
            t,
            "wheel_radius = {}          # [m] (given)\ntrack_width = {}           # [m] (given)",
            body.geometry.wheel_radius, body.geometry.track_width
        );
        let _ = writeln!(
            t,
            "wheel_inertia = {}         # [kg m²] (assumed; the fit sees only m·r²/2 + I_w and 2·I·r²/b² + I_w)",
            body.wheel_inertia_assumed
        );
        let held = self
            .not_pinned
            .iter()
            .any(|n| n.held_at_bound && n.parameter == PARAMETERS[2].0);
        if held {
            let _ = writeln!(
                t,
                "viscous_friction = 0.0     # [N m s/rad] per wheel: held at 0 (unconstrained {:.6} ± {:.2e}; the floor's slow force hides b_w)",
                self.viscous_friction_unconstrained().value,
                self.viscous_friction_unconstrained().std_error
            );
        } else if viscous == self.viscous_friction.value {
            let _ = writeln!(
                t,
                "viscous_friction = {:.6}  # [N m s/rad] per wheel ± {:.2e}",
                self.viscous_friction.value, self.viscous_friction.std_error
            );
        } else {
            let _ = writeln!(
                t,
                "viscous_friction = 0.0     # [N m s/rad] per wheel: the fit's {:.6} ± {:.2e} is not told apart from 0",
                self.viscous_friction.value, self.viscous_friction.std_error
            );
        }
        let _ = writeln!(
            t,
            "torque_limit = {:.3}       # [N m] the largest |torque| in the log: set your drive's limit",
            self.torque_max_abs
        );
        t.push_str(
            "mass_factor = 1.0          # the simulated plant is the identified robot; raise to test a model error\n\
             inertia_factor = 1.0\n",
        );
        Ok(Some(t))
    }

    /// The viscous friction the snippet uses \[N m s/rad\]: the estimate when it is
    /// positive; 0 when it is not but lies within two standard errors of 0 (a floor whose
    /// slow contact force hides a small b_w: the model then has none, which the core and
    /// the plant accept).
    ///
    /// # Errors
    /// [`ModelError::NotPhysical`] when it is negative by more than two standard errors
    /// (or not finite): the log contradicts the model.
    pub fn viscous_friction_for_model(&self) -> Result<f64, ModelError> {
        let Estimated { value, std_error } = self.viscous_friction;
        if value.is_finite() && value > 0.0 {
            Ok(value)
        } else if value.is_finite() && std_error.is_finite() && value >= -2.0 * std_error {
            Ok(0.0)
        } else {
            Err(ModelError::NotPhysical {
                parameter: "viscous_friction",
                value,
            })
        }
    }

    /// b as the log alone gives it (the unconstrained fit), when it was held at its bound;
    /// else the estimate.
    fn viscous_friction_unconstrained(&self) -> Estimated {
        self.not_pinned
            .iter()
            .find(|n| n.parameter == PARAMETERS[2].0)
            .map_or(self.viscous_friction, |n| n.unconstrained)
    }

    /// The summary table printed by `identify` (plain text, one parameter a line).
    pub fn summary(&self) -> String {
        let mut t = String::new();
        let _ = writeln!(
            t,
            "{:<22} {:>14} {:>12}  unit",
            "parameter", "estimate", "std error"
        );
        let mut line = |name: &str, e: &Estimated, unit: &str| {
            let _ = writeln!(
                t,
                "{name:<22} {:>14.6} {:>12.2e}  {unit}",
                e.value, e.std_error
            );
        };
        line("inertia diagonal d", &self.inertia_diagonal, "kg m²");
        line("inertia coupling k", &self.inertia_coupling, "kg m²");
        line("viscous friction b_w", &self.viscous_friction, "N m s/rad");
        line("Coulomb torque right", &self.coulomb_torque[0], "N m");
        line("Coulomb torque left", &self.coulomb_torque[1], "N m");
        if let Some(b) = &self.body {
            line("mass m", &b.mass, "kg");
            line("yaw inertia I", &b.yaw_inertia, "kg m²");
        }
        let _ = writeln!(
            t,
            "fit: {} rows per wheel, R² = {:.5}, residual RMS {:.5} N m, cutoff {} Hz, \
             rows whitened with the residuals' AR(1) ρ = {:.3}",
            self.rows, self.r_squared, self.residual_rms, self.cutoff_hz, self.residual_ar1
        );
        t
    }
}

#[cfg(test)]
mod tests;
