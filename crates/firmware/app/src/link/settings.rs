//! Everything the host may set: the drive's parameters and the telemetry rate.

use crate::AppParams;

/// The run-time settings (validated by [`super::Service`] with `AppConfig::new` and the
/// telemetry rule before they are used).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Settings {
    /// The drive. Its `period_s` is the board's control period and is never taken from
    /// the link or the store.
    pub params: AppParams,
    /// Telemetry rate \[Hz\]: 50 ..= 500 and a divisor of the control rate.
    pub telemetry_hz: u16,
}

impl Settings {
    /// The default parameters at control period `period_s` \[s\], telemetry at 50 Hz.
    pub fn defaults(period_s: f32) -> Self {
        Self {
            params: AppParams {
                period_s,
                ..AppParams::default()
            },
            telemetry_hz: 50,
        }
    }
}
