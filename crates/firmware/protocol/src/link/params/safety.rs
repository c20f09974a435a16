//! The safety group: one type for the board's drive (`ndo_smc_app` re-exports it) and the
//! wire, so its fields are listed once. Postcard encodes the struct field by field and
//! the enums by variant index, so field or variant order is part of the wire format
//! ([`super::super::PROTOCOL_VERSION`]). The enums' TOML and `ndo-smc-ctl set` names are
//! kebab-case, as the scenarios name their values (`hold-zero`).

use serde::{Deserialize, Serialize};

/// What the bridges do while the drive is not running.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum SafeOutput {
    /// Both low sides on: the motor is shorted and brakes dynamically.
    #[default]
    Brake,
    /// All switches off: the motor coasts.
    Coast,
}

/// What the drive does once the reference has ramped to zero after a command timeout.
/// Whichever it is, the drive has stopped (`ndo_smc_app::TickRecord::link_lost`) and drives again
/// only after an `Arm`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum LinkLoss {
    /// Bridges off: the robot rolls to a stop.
    Coast,
    /// Both low sides on: dynamic braking.
    #[default]
    Brake,
    /// The velocity loop keeps running at zero reference (holds the wheels against a
    /// slope; needs working encoders, and stops on any fault like a running drive).
    HoldZero,
}

/// Command timeout and fault detection.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct SafetyParams {
    /// No valid reference for this long starts the ramp to zero \[s\], > 0.
    pub command_timeout_s: f32,
    /// Deceleration of the reference ramp to zero after a timeout [rad/s²], > 0.
    pub timeout_decel: f32,
    /// Commanded wheel speeds are clamped to ± this [rad/s], > 0.
    pub reference_limit: f32,
    /// Commanded ẇ_d is clamped to ± this [rad/s²], > 0.
    pub reference_rate_limit: f32,
    /// An estimated wheel speed above this, or a count change in one period of twice
    /// its counts, latches an over-speed fault [rad/s]; above `reference_limit`, and low
    /// enough that one period's counts fit half the 16-bit counter range (so a fast
    /// wheel cannot alias to a slow one before it trips).
    pub over_speed: f32,
    /// Duty magnitude at or above which an unchanged encoder count is suspicious [–],
    /// in (0, `motor.max_duty`].
    pub stale_duty: f32,
    /// The encoder count unchanged for this long at `stale_duty` or more latches an
    /// encoder-stale fault \[s\]; at least two periods.
    pub stale_time_s: f32,
    /// Largest deviation of a measured control period from `period_s`, as a fraction
    /// of it [–], in (0, 1). The speed estimator assumes the nominal period, so a tick
    /// at the wrong rate misreads every speed, and the over-speed check with them.
    pub period_tolerance: f32,
    /// Consecutive periods off by more than `period_tolerance` for this long latch a
    /// timing fault \[s\]; at least two periods, so one late tick (a skipped interrupt)
    /// does not.
    pub timing_fault_time_s: f32,
    /// What the bridges do while not running (disarmed or faulted).
    pub safe_output: SafeOutput,
    /// What the drive does after a command timeout, once the reference is at zero.
    pub link_loss: LinkLoss,
}

impl Default for SafetyParams {
    /// 100 ms timeout, 20 rad/s² ramp (16 rad/s stops in 0.8 s), 25 rad/s reference
    /// limit, 200 rad/s² rate limit, 40 rad/s over-speed, stale after 50 ms at ≥ 10 %
    /// duty, timing fault after 10 ms of periods more than 25 % off, brake when safe
    /// and after a link loss.
    /// (With the default motor the 3 N m torque limit at
    /// standstill needs 3 V = 12.5 % duty, so a blocked wheel or a dead encoder under
    /// full torque trips; a wheel starting from rest moves a count within ~2 ms.)
    fn default() -> Self {
        Self {
            command_timeout_s: 0.1,
            timeout_decel: 20.0,
            reference_limit: 25.0,
            reference_rate_limit: 200.0,
            over_speed: 40.0,
            stale_duty: 0.1,
            stale_time_s: 0.05,
            period_tolerance: 0.25,
            timing_fault_time_s: 0.01,
            safe_output: SafeOutput::Brake,
            link_loss: LinkLoss::Brake,
        }
    }
}

/// The safety group's name on the wire ([`super::Params::Safety`]).
pub type SafetyWire = SafetyParams;
/// [`SafeOutput`]'s name on the wire.
pub type SafeOutputWire = SafeOutput;
/// [`LinkLoss`]'s name on the wire.
pub type LinkLossWire = LinkLoss;

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)] // a failed test panics
mod tests {
    use super::*;
    use crate::link::Params;

    /// One type for the drive and the wire: the group is still nine `f32`s in field
    /// order, then the two variant indices.
    #[test]
    fn the_safety_group_keeps_its_wire_bytes() {
        let s = SafetyParams {
            command_timeout_s: 1.0,
            timeout_decel: 2.0,
            reference_limit: 0.5,
            reference_rate_limit: -1.0,
            over_speed: 1.0,
            stale_duty: 2.0,
            stale_time_s: 0.5,
            period_tolerance: -1.0,
            timing_fault_time_s: 1.0,
            safe_output: SafeOutput::Coast,
            link_loss: LinkLoss::HoldZero,
        };
        let mut buf = [0u8; 64];
        let bytes = postcard::to_slice(&Params::Safety(s), &mut buf).unwrap();
        let floats: [[u8; 4]; 4] = [
            [0, 0, 128, 63],
            [0, 0, 0, 64],
            [0, 0, 0, 63],
            [0, 0, 128, 191],
        ];
        let mut want = [0u8; 1 + 9 * 4 + 2];
        want[0] = 5; // Params::Safety
        for (i, chunk) in want[1..37].chunks_mut(4).enumerate() {
            chunk.copy_from_slice(&floats[i % 4]);
        }
        want[37..].copy_from_slice(&[1, 2]); // Coast, HoldZero
        assert_eq!(
            bytes, want,
            "the safety group's wire layout changed: bump PROTOCOL_VERSION and the store format"
        );
        let back: Params = postcard::from_bytes(bytes).unwrap();
        assert_eq!(back, Params::Safety(s));
    }
}
