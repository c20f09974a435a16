//! The validated nominal wheel-space model: M_n, M_n⁻¹, T, T⁻¹.

use nalgebra::Matrix2;

use crate::error::{non_negative, positive};
use crate::{ConfigError, Field, RobotParams};

/// Nominal wheel-space model of a validated [`RobotParams`], computed in `f64`.
///
/// - Wheel map T = [[r/2, r/2], [r/b, −r/b]], so [v, ω] = T·[w_R, w_L]
///   (v [m/s], ω [rad/s], w [rad/s]).
/// - Inertia M_n = Tᵀ·diag(m, I)·T + I_w·I₂ [kg m²], with M_n·ẇ = τ − b_w·w + … .
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct NominalModel {
    params: RobotParams,
    pub(crate) inertia: [[f64; 2]; 2],
    pub(crate) inertia_inv: [[f64; 2]; 2],
    pub(crate) wheel_map: [[f64; 2]; 2],
    pub(crate) wheel_map_inv: [[f64; 2]; 2],
}

impl NominalModel {
    /// Validates `p` and derives the model.
    ///
    /// # Errors
    /// [`ConfigError`] naming the first offending field: non-finite values, non-positive
    /// m, I, r or b, negative I_w or b_w, `torque_min ≥ torque_max` on a wheel, or a
    /// derived matrix that is singular or does not fit in `f32`.
    pub fn new(p: &RobotParams) -> Result<Self, ConfigError> {
        let m = positive(p.mass, Field::Mass)?;
        let yaw = positive(p.yaw_inertia, Field::YawInertia)?;
        let r = positive(p.wheel_radius, Field::WheelRadius)?;
        let b = positive(p.track_width, Field::TrackWidth)?;
        let iw = non_negative(p.wheel_inertia, Field::WheelInertia)?;
        non_negative(p.viscous_friction, Field::ViscousFriction)?;
        check_limits(
            p.torque_min.right,
            p.torque_max.right,
            Field::TorqueMinRight,
            Field::TorqueMaxRight,
        )?;
        check_limits(
            p.torque_min.left,
            p.torque_max.left,
            Field::TorqueMinLeft,
            Field::TorqueMaxLeft,
        )?;

        let t = Matrix2::new(r / 2.0, r / 2.0, r / b, -r / b);
        // Static 2×2 f64 algebra: cannot panic; overflow shows as non-finite (checked below).
        #[allow(clippy::arithmetic_side_effects)]
        let inertia = t.transpose() * Matrix2::new(m, 0.0, 0.0, yaw) * t + Matrix2::identity() * iw;
        let inertia_inv = inertia
            .try_inverse()
            .ok_or(ConfigError::Singular(Field::Inertia))?;
        let t_inv = t
            .try_inverse()
            .ok_or(ConfigError::Singular(Field::WheelMap))?;
        Ok(Self {
            params: *p,
            inertia: fits_f32(inertia, Field::Inertia)?,
            inertia_inv: fits_f32(inertia_inv, Field::InertiaInverse)?,
            wheel_map: fits_f32(t, Field::WheelMap)?,
            wheel_map_inv: fits_f32(t_inv, Field::WheelMap)?,
        })
    }

    /// Nominal inertia M_n [kg m²], row-major, index 0 = right.
    pub fn inertia(&self) -> [[f32; 2]; 2] {
        to_f32(self.inertia)
    }

    /// M_n⁻¹ [1/(kg m²)].
    pub fn inertia_inv(&self) -> [[f32; 2]; 2] {
        to_f32(self.inertia_inv)
    }

    /// Wheel map T: [v, ω] = T·w (rows: v [m/s] per rad/s, ω [rad/s] per rad/s).
    pub fn wheel_map(&self) -> [[f32; 2]; 2] {
        to_f32(self.wheel_map)
    }

    /// T⁻¹: w = T⁻¹·[v, ω].
    pub fn wheel_map_inv(&self) -> [[f32; 2]; 2] {
        to_f32(self.wheel_map_inv)
    }

    /// M_n in the `f64` precision the builders use.
    pub fn inertia_f64(&self) -> [[f64; 2]; 2] {
        self.inertia
    }

    /// M_n⁻¹ in `f64`.
    pub fn inertia_inv_f64(&self) -> [[f64; 2]; 2] {
        self.inertia_inv
    }

    /// The parameters the model was built from.
    pub fn params(&self) -> &RobotParams {
        &self.params
    }
}

fn check_limits(lo: f32, hi: f32, lo_field: Field, hi_field: Field) -> Result<(), ConfigError> {
    if !lo.is_finite() {
        return Err(ConfigError::NonFinite(lo_field));
    }
    if !hi.is_finite() {
        return Err(ConfigError::NonFinite(hi_field));
    }
    if lo < hi {
        Ok(())
    } else {
        Err(ConfigError::InvertedLimits(lo_field))
    }
}

/// Row-major copy of `m`, rejecting entries that are not finite `f32`s.
fn fits_f32(m: Matrix2<f64>, field: Field) -> Result<[[f64; 2]; 2], ConfigError> {
    let rows = [[m.m11, m.m12], [m.m21, m.m22]];
    match rows
        .iter()
        .flatten()
        .find(|x| !(x.is_finite() && libm::fabs(**x) <= f64::from(f32::MAX)))
    {
        None => Ok(rows),
        Some(x) => Err(ConfigError::Unrepresentable(crate::Unrepresentable {
            field,
            value: *x,
            min: f64::from(f32::MIN),
            max: f64::from(f32::MAX),
            resolution: <f32 as crate::Scalar>::RESOLUTION,
        })),
    }
}

#[allow(clippy::cast_possible_truncation)] // round-to-nearest narrowing is the intent
fn to_f32(m: [[f64; 2]; 2]) -> [[f32; 2]; 2] {
    m.map(|row| row.map(|x| x as f32))
}
