//! The encoder group: one type for the board's speed measurement (`ndo_smc_app`
//! re-exports it) and the wire, so its fields are listed once. Postcard encodes it field
//! by field, so field order is part of the wire format ([`super::super::PROTOCOL_VERSION`]).

use ndo_smc::{EstimatorKind, EstimatorParams};
use serde::{Deserialize, Serialize};

/// The rate of the clock that times the encoder edges \[Hz\]: the board's microsecond
/// clock (`ndo_smc_app::Hardware::now_us`), whose timer also captures the edges
/// (`ndo_smc_app::Hardware::read_edge_times`).
pub const EDGE_TIMER_HZ: u32 = 1_000_000;

/// Incremental quadrature encoder on each wheel's drive, read through a 16-bit counter,
/// and the estimator that turns its counts into the wheel speed the drive runs on.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct EncoderParams {
    /// Counts per **wheel** revolution after quadrature decoding: 4 × lines × the gear
    /// ratio between the encoder's shaft and the wheel (an encoder on the motor shaft of
    /// an N : 1 gearbox gives 4 × lines × N) [1/rev], > 0.
    pub counts_per_rev: u32,
    /// `[right, left]`: `true` if the count decreases when the wheel turns forwards.
    pub invert: [bool; 2],
    /// How the speed is estimated from the counts (and the applied torque).
    pub estimator: EstimatorKind,
    /// The estimator's bandwidth ω₀ [rad/s]: > 0 and ω₀·T_s ≤
    /// [`ndo_smc::MAX_BANDWIDTH_PERIODS`]; not used by [`EstimatorKind::Difference`] and
    /// [`EstimatorKind::EdgeTiming`].
    pub bandwidth: f32,
    /// `true` once someone (commissioning, `ndo-smc-ctl commission`) saw that positive
    /// torque gives positive counts with these `invert` settings and `motor.invert`:
    /// closed-loop `Arm` is refused until then, since a wrong sign makes the loop push
    /// the wheel away from its reference. Appended in version 5.
    pub polarity_confirmed: bool,
}

impl EncoderParams {
    /// The core's recommended estimator (`EstimatorParams::recommended`) on an encoder
    /// of `counts_per_rev` counts per wheel revolution at control period `period_s` \[s\],
    /// not mirrored, polarity not confirmed.
    pub fn recommended(counts_per_rev: u32, period_s: f32) -> Self {
        let e = EstimatorParams::recommended(counts_per_rev, period_s);
        Self {
            counts_per_rev,
            invert: [false, false],
            estimator: e.kind,
            bandwidth: e.bandwidth,
            polarity_confirmed: false,
        }
    }

    /// The core estimator's parameters.
    pub const fn estimator_params(&self) -> EstimatorParams {
        EstimatorParams {
            kind: self.estimator,
            bandwidth: self.bandwidth,
            counts_per_rev: self.counts_per_rev,
            timer_hz: EDGE_TIMER_HZ,
        }
    }
}

impl Default for EncoderParams {
    /// 2048 lines on the motor shaft of the default 20 : 1 gearbox: 4 · 2048 · 20 =
    /// 163 840 counts per wheel revolution (one count per 1 ms period is 0.038 rad/s),
    /// left encoder mirrored, the recommended estimator at the default 1 kHz (500 rad/s),
    /// polarity confirmed: the simulated robots (the host's simulated board, the emulated
    /// board image) are built as these defaults say, so their wiring is known. A real
    /// board's compiled-in defaults clear it (`board-stm32f405/src/settings.rs`).
    fn default() -> Self {
        Self {
            invert: [false, true],
            polarity_confirmed: true,
            ..Self::recommended(163_840, ndo_smc::PAPER_PERIOD_S)
        }
    }
}

/// The encoder group's name on the wire ([`super::Params::Encoder`]).
pub type EncoderWire = EncoderParams;

#[cfg(test)]
#[allow(clippy::unwrap_used)] // a failed unwrap is a failed test
mod tests {
    use super::*;
    use crate::link::Params;

    /// One type for the drive and the wire: the group is still the count (varint), the
    /// two mirror flags, the estimator's variant index, ω₀ and the confirmation flag.
    #[test]
    fn the_encoder_group_keeps_its_wire_bytes() {
        let e = EncoderParams {
            counts_per_rev: 1440,
            invert: [true, false],
            estimator: EstimatorKind::Difference,
            bandwidth: 2.0,
            polarity_confirmed: true,
        };
        let mut buf = [0u8; 64];
        let bytes = postcard::to_slice(&Params::Encoder(e), &mut buf).unwrap();
        let [b0, b1, b2, b3] = 2.0f32.to_le_bytes();
        // Params::Encoder, 1440 as a varint, the flags, Difference's index, ω₀, the flag.
        let want = [2u8, 0xA0, 0x0B, 1, 0, 0, b0, b1, b2, b3, 1];
        assert_eq!(
            bytes,
            &want[..],
            "the encoder group's wire layout changed: bump PROTOCOL_VERSION and the store format"
        );
    }
}
