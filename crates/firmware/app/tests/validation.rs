//! Every bad parameter is rejected at construction with an error naming its field.

// Tests index, unwrap and panic freely: a panic is a test failure.
#![allow(
    clippy::indexing_slicing,
    clippy::needless_range_loop,
    clippy::panic,
    clippy::unwrap_used
)]

use ndo_smc::{ConfigError, Field};
use ndo_smc_app::{AppConfig, AppError, AppField, AppParams};

fn check(edit: impl Fn(&mut AppParams), expected: AppError) {
    let mut p = AppParams::default();
    edit(&mut p);
    assert_eq!(AppConfig::<f32>::new(&p).err(), Some(expected));
}

#[test]
fn the_defaults_are_valid_at_1_and_10_khz_and_in_fixed_point() {
    assert!(AppConfig::<f32>::new(&AppParams::default()).is_ok());
    let fast = AppParams {
        period_s: 1.0e-4,
        ..AppParams::default()
    };
    assert!(AppConfig::<f32>::new(&fast).is_ok());
    assert!(AppConfig::<ndo_smc::I16F16>::new(&AppParams::default()).is_ok());
}

#[test]
fn period_outside_100_us_to_100_ms_is_rejected() {
    use AppError::*;
    check(|p| p.period_s = 0.5e-4, OutOfRange(AppField::Period));
    check(|p| p.period_s = 0.2, OutOfRange(AppField::Period));
    check(|p| p.period_s = 0.0, NonPositive(AppField::Period));
    check(|p| p.period_s = f32::NAN, NonFinite(AppField::Period));
}

#[test]
fn motor_constants_are_checked() {
    use AppError::*;
    check(
        |p| p.motor.torque_constant = 0.0,
        NonPositive(AppField::TorqueConstant),
    );
    check(
        |p| p.motor.back_emf_constant = -0.1,
        NonPositive(AppField::BackEmfConstant),
    );
    check(
        |p| p.motor.resistance = f32::INFINITY,
        NonFinite(AppField::Resistance),
    );
    check(
        |p| p.motor.gear_ratio = 0.0,
        NonPositive(AppField::GearRatio),
    );
    check(
        |p| p.motor.gear_efficiency = 1.5,
        OutOfRange(AppField::GearEfficiency),
    );
    check(
        |p| p.motor.supply_voltage = -24.0,
        NonPositive(AppField::SupplyVoltage),
    );
    check(|p| p.motor.max_duty = 1.01, OutOfRange(AppField::MaxDuty));
    check(|p| p.motor.max_duty = 0.0, NonPositive(AppField::MaxDuty));
    // 1/(g_v·V_s) overflows f32 for absurdly small constants.
    check(
        |p| {
            p.motor.torque_constant = 1e-30;
            p.motor.gear_ratio = 1e-10;
        },
        OutOfRange(AppField::TorqueConstant),
    );
}

/// The estimator's bandwidth is named `encoder.bandwidth`: not finite, not positive, or
/// ω₀·T_s above 2 (2001 rad/s at 1 kHz); the difference kind has none to check. A
/// resolution so coarse that over-speed would be under one count per period is refused
/// on the over-speed limit, as before.
#[test]
fn estimator_fields_are_checked_by_name() {
    use AppError::*;
    use ndo_smc::EstimatorKind;
    check(
        |p| p.encoder.bandwidth = 0.0,
        NonPositive(AppField::EstimatorBandwidth),
    );
    check(
        |p| p.encoder.bandwidth = f32::NAN,
        NonFinite(AppField::EstimatorBandwidth),
    );
    check(
        |p| p.encoder.bandwidth = 2001.0,
        OutOfRange(AppField::EstimatorBandwidth),
    );
    check(
        |p| {
            p.encoder.estimator = EstimatorKind::Pll;
            p.encoder.bandwidth = -1.0;
        },
        NonPositive(AppField::EstimatorBandwidth),
    );
    assert_eq!(AppField::EstimatorBandwidth.name(), "encoder.bandwidth");
    let mut p = AppParams::default();
    p.encoder.estimator = EstimatorKind::Difference;
    p.encoder.bandwidth = f32::NAN;
    assert!(AppConfig::<f32>::new(&p).is_ok());
    p.encoder.bandwidth = 1999.0;
    p.encoder.estimator = EstimatorKind::Observer;
    assert_eq!(AppConfig::<f32>::new(&p).err(), None);
    assert!(AppConfig::<ndo_smc::I16F16>::new(&p).is_ok());
}

#[test]
fn encoder_and_safety_fields_are_checked() {
    use AppError::*;
    check(
        |p| p.encoder.counts_per_rev = 0,
        NonPositive(AppField::CountsPerRev),
    );
    check(
        |p| p.safety.command_timeout_s = 0.0,
        NonPositive(AppField::CommandTimeout),
    );
    // Shorter than two periods, or beyond the clock's half range.
    check(
        |p| p.safety.command_timeout_s = 0.0015,
        OutOfRange(AppField::CommandTimeout),
    );
    check(
        |p| p.safety.command_timeout_s = 5000.0,
        OutOfRange(AppField::CommandTimeout),
    );
    check(
        |p| p.safety.timeout_decel = f32::NAN,
        NonFinite(AppField::TimeoutDecel),
    );
    check(
        |p| p.safety.reference_limit = 0.0,
        NonPositive(AppField::ReferenceLimit),
    );
    check(
        |p| p.safety.reference_rate_limit = -1.0,
        NonPositive(AppField::ReferenceRateLimit),
    );
    // Over-speed must exceed the reference limit…
    check(
        |p| p.safety.over_speed = 25.0,
        OutOfRange(AppField::OverSpeed),
    );
    // …and stay below 16384 counts per period: 16384·0.0383495 = 628.3 rad/s at 1 kHz.
    check(
        |p| {
            p.safety.reference_limit = 600.0;
            p.safety.over_speed = 630.0;
        },
        OutOfRange(AppField::OverSpeed),
    );
    let mut ok = AppParams::default();
    ok.safety.reference_limit = 600.0;
    ok.safety.over_speed = 628.0;
    assert!(AppConfig::<f32>::new(&ok).is_ok());
    check(
        |p| p.safety.stale_duty = 0.0,
        NonPositive(AppField::StaleDuty),
    );
    check(
        |p| {
            p.motor.max_duty = 0.5;
            p.safety.stale_duty = 0.6;
        },
        OutOfRange(AppField::StaleDuty),
    );
    check(
        |p| p.safety.stale_time_s = 0.0015,
        OutOfRange(AppField::StaleTime),
    );
    check(
        |p| p.safety.stale_time_s = -1.0,
        NonPositive(AppField::StaleTime),
    );
    check(
        |p| p.safety.period_tolerance = 1.0,
        OutOfRange(AppField::PeriodTolerance),
    );
    check(
        |p| p.safety.period_tolerance = f32::NAN,
        NonFinite(AppField::PeriodTolerance),
    );
    check(
        |p| p.safety.timing_fault_time_s = 0.0015,
        OutOfRange(AppField::TimingFaultTime),
    );
    check(
        |p| p.safety.timing_fault_time_s = 0.0,
        NonPositive(AppField::TimingFaultTime),
    );
}

#[test]
fn the_velocity_laws_own_errors_pass_through() {
    check(
        |p| p.robot.mass = 0.0,
        AppError::Controller(ConfigError::NonPositive(Field::Mass)),
    );
    check(
        |p| p.gains.boundary_layer = 0.0,
        AppError::Controller(ConfigError::NonPositive(Field::BoundaryLayer)),
    );
    check(
        |p| {
            p.observer = Some(ndo_smc::ObserverGains {
                gain: -1.0,
                ..ndo_smc::ObserverGains::paper()
            })
        },
        AppError::Controller(ConfigError::NonPositive(Field::ObserverGain)),
    );
}

#[test]
fn errors_say_which_field() {
    let text = AppError::OutOfRange(AppField::OverSpeed).to_string();
    assert_eq!(text, "safety.over_speed: out of range");
    let text = AppError::Controller(ConfigError::NonPositive(Field::Mass)).to_string();
    assert_eq!(text, "controller: mass: must be greater than zero");
}
