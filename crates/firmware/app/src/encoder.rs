//! Quadrature counts → wheel speed.

use ndo_smc::Wheels;

use crate::error::positive;
use crate::{AppError, AppField, EncoderParams};

/// Counts moved between two reads of a 16-bit counter, in −32768 ..= 32767.
///
/// The wrapping difference is exact as long as the true movement between the reads is
/// within that range (the configuration's over-speed limit guarantees half of it), in
/// either direction and across the 65535 → 0 wrap.
pub fn count_delta(now: u16, before: u16) -> i16 {
    now.wrapping_sub(before).cast_signed()
}

/// Wheel speed per count moved in one period, sign included for mirrored encoders.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct SpeedScale {
    per_count: Wheels<f32>,
}

impl SpeedScale {
    /// 2π / (counts_per_rev · N · T_s) [rad/s per count], negated where inverted.
    pub(crate) fn new(
        encoder: &EncoderParams,
        gear_ratio: f64,
        period_s: f64,
    ) -> Result<Self, AppError> {
        if encoder.counts_per_rev == 0 {
            return Err(AppError::NonPositive(AppField::CountsPerRev));
        }
        let per_count =
            core::f64::consts::TAU / (f64::from(encoder.counts_per_rev) * gear_ratio * period_s);
        #[allow(clippy::cast_possible_truncation)] // rounding to f32 is the intent
        let k = positive(per_count as f32, AppField::CountsPerRev)? as f32;
        let signed = |invert: bool| if invert { -k } else { k };
        Ok(Self {
            per_count: encoder.invert.map(signed),
        })
    }

    /// Wheel speeds [rad/s] from the counts each encoder moved during one period.
    pub fn speed(&self, delta: Wheels<i16>) -> Wheels<f32> {
        delta.zip_with(self.per_count, |d, k| f32::from(d) * k)
    }

    /// Speed resolution: one count per period [rad/s].
    pub fn resolution(&self) -> f32 {
        self.per_count.right.abs()
    }
}
