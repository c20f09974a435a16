//! DC motor + gearbox per wheel, driven by an H-bridge (voltage input).
//!
//! Quasi-static armature (inductance neglected: L/R is short next to the mechanical
//! time constants here): i = (V − k_e·N·w)/R, wheel torque τ = η·N·k_t·i, clamped to
//! the robot's torque limit (the driver's current limit). In the torque-input model this
//! is τ = g_v·V − b_emf·w with g_v = η N k_t / R [N m/V] and b_emf = η N² k_t k_e / R
//! [N m s/rad]; the rotor inertia J_m N² belongs in `RobotConfig::wheel_inertia`.

use crate::error::{ConfigError, positive};
use serde::{Deserialize, Serialize};

/// Motor, gearbox and H-bridge parameters (per wheel, both wheels alike).
///
/// The default is an illustrative 24 V drive (not from the paper) that can reach the
/// ±3 N m torque limit at every speed of the reference run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MotorConfig {
    /// Winding resistance R [Ω].
    pub resistance: f64,
    /// Torque constant k_t [N m/A].
    pub torque_constant: f64,
    /// Back-EMF constant k_e [V s/rad] (equal to k_t in consistent SI units).
    pub back_emf_constant: f64,
    /// Gear ratio N = motor speed / wheel speed [-].
    pub gear_ratio: f64,
    /// Gearbox efficiency η in (0, 1], applied to torque in both directions [-].
    pub gear_efficiency: f64,
    /// H-bridge supply voltage: the applied voltage is clamped to ±this [V].
    pub supply_voltage: f64,
}

impl Default for MotorConfig {
    fn default() -> Self {
        Self {
            resistance: 1.0,
            torque_constant: 0.05,
            back_emf_constant: 0.05,
            gear_ratio: 20.0,
            gear_efficiency: 1.0,
            supply_voltage: 24.0,
        }
    }
}

impl MotorConfig {
    /// Wheel torque per volt at standstill, g_v = η N k_t / R [N m/V].
    pub fn torque_per_volt(&self) -> f64 {
        self.gear_efficiency * self.gear_ratio * self.torque_constant / self.resistance
    }

    /// Back-EMF damping seen at the wheel, b_emf = η N² k_t k_e / R [N m s/rad].
    pub fn back_emf_damping(&self) -> f64 {
        self.torque_per_volt() * self.gear_ratio * self.back_emf_constant
    }

    /// Checks every field; `path` is the table's own path (e.g. `motor`).
    pub fn validate_at(&self, path: &str) -> Result<(), ConfigError> {
        positive(path, "resistance", self.resistance)?;
        positive(path, "torque_constant", self.torque_constant)?;
        crate::error::non_negative(path, "back_emf_constant", self.back_emf_constant)?;
        positive(path, "gear_ratio", self.gear_ratio)?;
        positive(path, "gear_efficiency", self.gear_efficiency)?;
        if self.gear_efficiency > 1.0 {
            return Err(ConfigError::new(
                crate::error::join(path, "gear_efficiency"),
                "must be <= 1",
            ));
        }
        positive(path, "supply_voltage", self.supply_voltage)?;
        Ok(())
    }
}

/// Precomputed motor coefficients for the integration loop.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Motor {
    torque_per_volt: f64,
    back_emf_damping: f64,
    supply_voltage: f64,
}

impl Motor {
    pub(crate) fn new(config: &MotorConfig) -> Self {
        Self {
            torque_per_volt: config.torque_per_volt(),
            back_emf_damping: config.back_emf_damping(),
            supply_voltage: config.supply_voltage,
        }
    }

    /// H-bridge output for a requested voltage [V]: clamped to the supply, NaN → 0.
    pub(crate) fn bridge(&self, voltage: f64) -> f64 {
        if voltage.is_nan() {
            0.0
        } else {
            voltage.clamp(-self.supply_voltage, self.supply_voltage)
        }
    }

    /// The voltage that yields `torque` [N m] at wheel speed `speed` [rad/s], before the bridge.
    pub(crate) fn voltage_for(&self, torque: f64, speed: f64) -> f64 {
        (torque + self.back_emf_damping * speed) / self.torque_per_volt
    }

    /// Wheel torque for bridge voltage `voltage` [V] at wheel speed `speed` [rad/s], unclamped.
    pub(crate) fn torque(&self, voltage: f64, speed: f64) -> f64 {
        self.torque_per_volt * voltage - self.back_emf_damping * speed
    }
}
