//! A parameter change validated and built away from the control task: the slow half of a
//! `SetParams` (`AppConfig::new`, tens of thousands of instructions of f64 soft-float on
//! the M4F), which the board's idle task runs and the control task swaps in with
//! [`super::Service::adopt_prepared`].

use core::fmt::Write as _;

use ndo_smc_protocol::link::{MAX_TELEMETRY_HZ, MIN_TELEMETRY_HZ, Reason};

use super::Settings;
use crate::AppConfig;

/// A candidate that passed every check the start-up builder makes, with its built
/// configuration and telemetry decimation.
#[derive(Clone, Debug)]
pub struct Prepared {
    pub(super) settings: Settings,
    pub(super) config: AppConfig<f32>,
    pub(super) every: u32,
}

impl Prepared {
    /// Validates `candidate` for a board whose control rate is `control_hz` \[Hz\]: the
    /// telemetry rule, then `AppConfig::new`. Touches no register and no shared state, so
    /// any context may run it.
    ///
    /// # Errors
    /// The reason text (naming the field) if either check refuses the candidate.
    pub fn build(candidate: &Settings, control_hz: u32) -> Result<Self, Reason> {
        let every = telemetry_every(control_hz, candidate.telemetry_hz)?;
        let config = AppConfig::new(&candidate.params).map_err(|e| reason(&e))?;
        Ok(Self {
            settings: *candidate,
            config,
            every,
        })
    }

    /// The settings this was built from.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }
}

/// A build's result on its way back to the control task: the `SetParams` request's
/// sequence number and what [`Prepared::build`] returned.
#[derive(Clone, Debug)]
pub struct Built {
    /// The `SetParams` request's sequence number.
    pub seq: u32,
    /// The prepared change, or why the candidate was refused.
    pub result: Result<Prepared, Reason>,
}

impl Built {
    /// Builds `candidate` for request `seq` (what the board's idle task does with an
    /// `Deferred::Apply`).
    pub fn new(seq: u32, candidate: &Settings, control_hz: u32) -> Self {
        Self {
            seq,
            result: Prepared::build(candidate, control_hz),
        }
    }
}

/// Control ticks per telemetry sample.
pub(super) fn telemetry_every(control_hz: u32, rate_hz: u16) -> Result<u32, Reason> {
    let rate = u32::from(rate_hz);
    if !(MIN_TELEMETRY_HZ..=MAX_TELEMETRY_HZ).contains(&rate_hz) || rate > control_hz {
        return Err(reason(&format_args!(
            "telemetry.rate_hz: {rate_hz} not in {MIN_TELEMETRY_HZ}..={MAX_TELEMETRY_HZ} \
             or above control rate"
        )));
    }
    if !control_hz.is_multiple_of(rate) {
        return Err(reason(&format_args!(
            "telemetry.rate_hz: {rate_hz} does not divide the control rate {control_hz}"
        )));
    }
    Ok(control_hz / rate)
}

/// A reason text (cut at 64 bytes).
pub(super) fn reason(text: &dyn core::fmt::Display) -> Reason {
    let mut r = Reason::new();
    let _ = write!(r, "{text}");
    r
}
