//! Wheel torque ↔ bridge duty through the DC motor model.
//!
//! With g_v = η·N·k_t/R [N m/V] and b_emf = η·N²·k_t·k_e/R [N m s/rad], the wheel torque
//! at bridge voltage V and wheel speed w is τ = g_v·V − b_emf·w; so the duty for a torque
//! is d = (τ + b_emf·w)/(g_v·V_s) = τ/(g_v·V_s) + (N·k_e/V_s)·w, and the torque the motor
//! actually delivers at a duty limit d_max is g_v·V_s·d_max − b_emf·w.

use crate::error::{in_unit_range, positive};
use crate::{AppError, AppField, MotorParams};

/// Validated motor coefficients (immutable in the loop).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct MotorMap {
    duty_per_torque: f32,
    duty_per_speed: f32,
    torque_per_duty: f32,
    emf_torque_per_speed: f32,
    max_duty: f32,
}

/// What one wheel's bridge is set to, and the torque that results.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Actuation {
    /// Duty in wheel coordinates (positive drives the wheel forwards) [–].
    pub duty: f32,
    /// Wheel torque this duty delivers at the current speed [N m]: the requested
    /// torque, or less when the duty saturated.
    pub torque: f32,
    /// `true` if the requested torque needed more than the duty limit.
    pub saturated: bool,
}

impl MotorMap {
    /// Validates `p` and derives the coefficients (in `f64`, rounded once to `f32`).
    ///
    /// # Errors
    /// The first non-finite or non-positive constant; efficiency or duty limit
    /// outside (0, 1]; a coefficient that `f32` cannot hold.
    pub fn new(p: &MotorParams) -> Result<Self, AppError> {
        let kt = positive(p.torque_constant, AppField::TorqueConstant)?;
        let ke = positive(p.back_emf_constant, AppField::BackEmfConstant)?;
        let r = positive(p.resistance, AppField::Resistance)?;
        let n = positive(p.gear_ratio, AppField::GearRatio)?;
        let eta = in_unit_range(p.gear_efficiency, 1.0, AppField::GearEfficiency)?;
        let vs = positive(p.supply_voltage, AppField::SupplyVoltage)?;
        let max_duty = in_unit_range(p.max_duty, 1.0, AppField::MaxDuty)?;
        let g_v = eta * n * kt / r;
        let b_emf = g_v * n * ke;
        Ok(Self {
            duty_per_torque: coefficient(1.0 / (g_v * vs), AppField::TorqueConstant)?,
            duty_per_speed: coefficient(n * ke / vs, AppField::BackEmfConstant)?,
            torque_per_duty: coefficient(g_v * vs, AppField::TorqueConstant)?,
            emf_torque_per_speed: coefficient(b_emf, AppField::BackEmfConstant)?,
            max_duty: coefficient(max_duty, AppField::MaxDuty)?,
        })
    }

    /// The duty for wheel torque `torque` [N m] at wheel speed `w` [rad/s], limited to
    /// ±`max_duty`, and the torque that duty delivers. Never fails for finite inputs.
    pub fn actuate(&self, torque: f32, w: f32) -> Actuation {
        let duty = self.duty_per_torque * torque + self.duty_per_speed * w;
        let limited = if duty > self.max_duty {
            self.max_duty
        } else if duty < -self.max_duty {
            -self.max_duty
        } else {
            return Actuation {
                duty,
                torque,
                saturated: false,
            };
        };
        Actuation {
            duty: limited,
            torque: self.torque_at(limited, w),
            saturated: true,
        }
    }

    /// Wheel torque [N m] at duty `duty` and wheel speed `w` [rad/s].
    pub fn torque_at(&self, duty: f32, w: f32) -> f32 {
        self.torque_per_duty * duty - self.emf_torque_per_speed * w
    }

    /// The torque range [N m] the bridge can deliver at wheel speed `w` [rad/s]:
    /// `(torque at −max_duty, torque at +max_duty)`, the first below the second.
    pub fn deliverable(&self, w: f32) -> (f32, f32) {
        (
            self.torque_at(-self.max_duty, w),
            self.torque_at(self.max_duty, w),
        )
    }

    /// The duty limit [–].
    pub fn max_duty(&self) -> f32 {
        self.max_duty
    }
}

/// Rounds a derived coefficient to `f32`, rejecting overflow and underflow to zero.
fn coefficient(x: f64, field: AppField) -> Result<f32, AppError> {
    #[allow(clippy::cast_possible_truncation)] // rounding to f32 is the intent
    let y = x as f32;
    if y.is_finite() && y > 0.0 {
        Ok(y)
    } else {
        Err(AppError::OutOfRange(field))
    }
}
