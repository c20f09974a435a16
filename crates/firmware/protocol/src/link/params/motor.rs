//! The motor group: one type for the board's drive (`ndo_smc_app` re-exports it) and the
//! wire, so its fields are listed once. Postcard encodes it field by field, so field
//! order is part of the wire format ([`super::super::PROTOCOL_VERSION`]).

use serde::{Deserialize, Serialize};

/// One brushed DC motor with gearbox per wheel, driven by an H-bridge from the supply.
///
/// Quasi-static armature (inductance neglected): i = (V − k_e·N·w)/R, wheel torque
/// τ = η·N·k_t·i, with w the wheel speed [rad/s] and V = duty·V_s the bridge voltage.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct MotorParams {
    /// Torque constant k_t [N m/A] (motor shaft), > 0.
    pub torque_constant: f32,
    /// Back-EMF constant k_e [V s/rad] (motor shaft), > 0.
    pub back_emf_constant: f32,
    /// Armature resistance R \[Ω\], > 0.
    pub resistance: f32,
    /// Gear ratio N = motor speed / wheel speed [–], > 0: the motor's torque and back-EMF
    /// at the wheel only (the encoder's resolution is stated per wheel revolution).
    pub gear_ratio: f32,
    /// Gearbox efficiency η [–], in (0, 1].
    pub gear_efficiency: f32,
    /// Bridge supply voltage V_s \[V\], > 0.
    pub supply_voltage: f32,
    /// Largest duty magnitude the bridge is driven with [–], in (0, 1].
    pub max_duty: f32,
    /// `[right, left]`: `true` if a positive duty turns the wheel backwards (mirrored
    /// mounting).
    pub invert: [bool; 2],
}

impl Default for MotorParams {
    /// The plant's default motor (`docs/plant.md`): R = 1 Ω, k_t = k_e = 0.05, N = 20,
    /// η = 1, V_s = 24 V, so 1 N m per volt and 1 N m s/rad of back-EMF damping at the
    /// wheel; full duty range; left motor mirrored.
    fn default() -> Self {
        Self {
            torque_constant: 0.05,
            back_emf_constant: 0.05,
            resistance: 1.0,
            gear_ratio: 20.0,
            gear_efficiency: 1.0,
            supply_voltage: 24.0,
            max_duty: 1.0,
            invert: [false, true],
        }
    }
}

/// The motor group's name on the wire ([`super::Params::Motor`]).
pub type MotorWire = MotorParams;

#[cfg(test)]
#[allow(clippy::unwrap_used)] // a failed unwrap is a failed test
mod tests {
    use super::*;
    use crate::link::Params;

    /// One type for the drive and the wire: the group is still seven `f32`s in field
    /// order, then the two mirror flags.
    #[test]
    fn the_motor_group_keeps_its_wire_bytes() {
        let m = MotorParams {
            supply_voltage: 2.0,
            max_duty: 0.5,
            invert: [true, false],
            ..MotorParams::default()
        };
        let mut buf = [0u8; 64];
        let bytes = postcard::to_slice(&Params::Motor(m), &mut buf).unwrap();
        let f = |x: f32| x.to_le_bytes();
        let want: [[u8; 4]; 7] = [f(0.05), f(0.05), f(1.0), f(20.0), f(1.0), f(2.0), f(0.5)];
        assert_eq!(bytes.first(), Some(&1), "Params::Motor");
        assert_eq!(bytes.get(1..29), Some(want.as_flattened()));
        assert_eq!(
            bytes.get(29..),
            Some(&[1, 0][..]),
            "the motor group's wire layout changed: bump PROTOCOL_VERSION and the store format"
        );
    }
}
