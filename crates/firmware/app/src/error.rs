//! Construction errors, each naming the offending field.

use core::fmt;

use ndo_smc::ConfigError;

/// A field of [`crate::AppParams`] outside the velocity law's own parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum AppField {
    /// `period_s`.
    Period,
    /// `motor.torque_constant`.
    TorqueConstant,
    /// `motor.back_emf_constant`.
    BackEmfConstant,
    /// `motor.resistance`.
    Resistance,
    /// `motor.gear_ratio`.
    GearRatio,
    /// `motor.gear_efficiency`.
    GearEfficiency,
    /// `motor.supply_voltage`.
    SupplyVoltage,
    /// `motor.max_duty`.
    MaxDuty,
    /// `encoder.counts_per_rev`.
    CountsPerRev,
    /// `encoder.bandwidth`.
    EstimatorBandwidth,
    /// `safety.command_timeout_s`.
    CommandTimeout,
    /// `safety.timeout_decel`.
    TimeoutDecel,
    /// `safety.reference_limit`.
    ReferenceLimit,
    /// `safety.reference_rate_limit`.
    ReferenceRateLimit,
    /// `safety.over_speed`.
    OverSpeed,
    /// `safety.stale_duty`.
    StaleDuty,
    /// `safety.stale_time_s`.
    StaleTime,
    /// `safety.period_tolerance`.
    PeriodTolerance,
    /// `safety.timing_fault_time_s`.
    TimingFaultTime,
}

impl AppField {
    /// The field's path in [`crate::AppParams`].
    pub const fn name(self) -> &'static str {
        match self {
            AppField::Period => "period_s",
            AppField::TorqueConstant => "motor.torque_constant",
            AppField::BackEmfConstant => "motor.back_emf_constant",
            AppField::Resistance => "motor.resistance",
            AppField::GearRatio => "motor.gear_ratio",
            AppField::GearEfficiency => "motor.gear_efficiency",
            AppField::SupplyVoltage => "motor.supply_voltage",
            AppField::MaxDuty => "motor.max_duty",
            AppField::CountsPerRev => "encoder.counts_per_rev",
            AppField::EstimatorBandwidth => "encoder.bandwidth",
            AppField::CommandTimeout => "safety.command_timeout_s",
            AppField::TimeoutDecel => "safety.timeout_decel",
            AppField::ReferenceLimit => "safety.reference_limit",
            AppField::ReferenceRateLimit => "safety.reference_rate_limit",
            AppField::OverSpeed => "safety.over_speed",
            AppField::StaleDuty => "safety.stale_duty",
            AppField::StaleTime => "safety.stale_time_s",
            AppField::PeriodTolerance => "safety.period_tolerance",
            AppField::TimingFaultTime => "safety.timing_fault_time_s",
        }
    }
}

impl fmt::Display for AppField {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why [`crate::AppConfig::new`] rejected its parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum AppError {
    /// The velocity law rejected the robot, gains, observer or period (the core's
    /// error names its field: `robot.*`, `gains.*`, `observer.*`, `period_s`).
    Controller(ConfigError),
    /// NaN or infinite.
    NonFinite(AppField),
    /// Must be > 0.
    NonPositive(AppField),
    /// Outside its documented range (see the field's doc).
    OutOfRange(AppField),
}

impl fmt::Display for AppError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AppError::Controller(e) => write!(f, "controller: {e}"),
            AppError::NonFinite(field) => write!(f, "{field}: must be finite"),
            AppError::NonPositive(field) => write!(f, "{field}: must be greater than zero"),
            AppError::OutOfRange(field) => write!(f, "{field}: out of range"),
        }
    }
}

impl core::error::Error for AppError {}

impl From<ConfigError> for AppError {
    fn from(e: ConfigError) -> Self {
        AppError::Controller(e)
    }
}

/// Checks that `x` is finite and > 0, returning it as `f64`.
pub(crate) fn positive(x: f32, field: AppField) -> Result<f64, AppError> {
    if !x.is_finite() {
        Err(AppError::NonFinite(field))
    } else if x > 0.0 {
        Ok(f64::from(x))
    } else {
        Err(AppError::NonPositive(field))
    }
}

/// Checks that `x` is finite and in `(0, hi]`.
pub(crate) fn in_unit_range(x: f32, hi: f32, field: AppField) -> Result<f64, AppError> {
    let x = positive(x, field)?;
    if x <= f64::from(hi) {
        Ok(x)
    } else {
        Err(AppError::OutOfRange(field))
    }
}
