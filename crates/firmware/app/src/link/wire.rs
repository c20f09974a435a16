//! `AppParams` ↔ the protocol's parameter groups. The robot, gains and observer convert
//! through the protocol's conversions of the core's types (`ndo_smc_protocol::link`,
//! `params/convert.rs`); the groups only the board has (motor, encoder, safety) convert
//! here, beside nothing else that maps them.

use ndo_smc::Wheels;
use ndo_smc_protocol::link::{
    EncoderWire, LinkLossWire, MotorWire, ParamGroup, Params, SafeOutputWire, SafetyWire,
    TelemetryWire,
};

use super::Settings;
use crate::{EncoderParams, LinkLoss, MotorParams, SafeOutput, SafetyParams};

/// Group `group` of `settings` as sent on the wire.
pub fn group_of(settings: &Settings, group: ParamGroup) -> Params {
    let p = &settings.params;
    match group {
        ParamGroup::Robot => Params::Robot(p.robot.into()),
        ParamGroup::Motor => Params::Motor(p.motor.into()),
        ParamGroup::Encoder => Params::Encoder(p.encoder.into()),
        ParamGroup::Gains => Params::Gains(p.gains),
        ParamGroup::Observer => Params::Observer(p.observer.into()),
        ParamGroup::Safety => Params::Safety(p.safety.into()),
        ParamGroup::Telemetry => Params::Telemetry(TelemetryWire {
            rate_hz: settings.telemetry_hz,
        }),
    }
}

/// `settings` with one group replaced (not validated here).
pub fn apply_group(settings: &Settings, params: &Params) -> Settings {
    let mut s = *settings;
    let p = &mut s.params;
    match *params {
        Params::Robot(r) => p.robot = r.into(),
        Params::Motor(m) => p.motor = m.into(),
        Params::Encoder(e) => p.encoder = e.into(),
        Params::Gains(g) => p.gains = g,
        Params::Observer(o) => p.observer = o.into(),
        Params::Safety(w) => p.safety = w.into(),
        Params::Telemetry(t) => s.telemetry_hz = t.rate_hz,
    }
    s
}

impl From<MotorParams> for MotorWire {
    fn from(m: MotorParams) -> Self {
        Self {
            torque_constant: m.torque_constant,
            back_emf_constant: m.back_emf_constant,
            resistance: m.resistance,
            gear_ratio: m.gear_ratio,
            gear_efficiency: m.gear_efficiency,
            supply_voltage: m.supply_voltage,
            max_duty: m.max_duty,
            invert: m.invert.into(),
        }
    }
}

impl From<MotorWire> for MotorParams {
    fn from(m: MotorWire) -> Self {
        Self {
            torque_constant: m.torque_constant,
            back_emf_constant: m.back_emf_constant,
            resistance: m.resistance,
            gear_ratio: m.gear_ratio,
            gear_efficiency: m.gear_efficiency,
            supply_voltage: m.supply_voltage,
            max_duty: m.max_duty,
            invert: Wheels::from(m.invert),
        }
    }
}

impl From<EncoderParams> for EncoderWire {
    fn from(e: EncoderParams) -> Self {
        Self {
            counts_per_rev: e.counts_per_rev,
            invert: e.invert.into(),
            estimator: e.estimator,
            bandwidth: e.bandwidth,
            polarity_confirmed: e.polarity_confirmed,
        }
    }
}

impl From<EncoderWire> for EncoderParams {
    fn from(e: EncoderWire) -> Self {
        Self {
            counts_per_rev: e.counts_per_rev,
            invert: Wheels::from(e.invert),
            estimator: e.estimator,
            bandwidth: e.bandwidth,
            polarity_confirmed: e.polarity_confirmed,
        }
    }
}

impl From<SafetyParams> for SafetyWire {
    fn from(s: SafetyParams) -> Self {
        Self {
            command_timeout_s: s.command_timeout_s,
            timeout_decel: s.timeout_decel,
            reference_limit: s.reference_limit,
            reference_rate_limit: s.reference_rate_limit,
            over_speed: s.over_speed,
            stale_duty: s.stale_duty,
            stale_time_s: s.stale_time_s,
            period_tolerance: s.period_tolerance,
            timing_fault_time_s: s.timing_fault_time_s,
            safe_output: match s.safe_output {
                SafeOutput::Brake => SafeOutputWire::Brake,
                SafeOutput::Coast => SafeOutputWire::Coast,
            },
            link_loss: match s.link_loss {
                LinkLoss::Coast => LinkLossWire::Coast,
                LinkLoss::Brake => LinkLossWire::Brake,
                LinkLoss::HoldZero => LinkLossWire::HoldZero,
            },
        }
    }
}

impl From<SafetyWire> for SafetyParams {
    fn from(w: SafetyWire) -> Self {
        Self {
            command_timeout_s: w.command_timeout_s,
            timeout_decel: w.timeout_decel,
            reference_limit: w.reference_limit,
            reference_rate_limit: w.reference_rate_limit,
            over_speed: w.over_speed,
            stale_duty: w.stale_duty,
            stale_time_s: w.stale_time_s,
            period_tolerance: w.period_tolerance,
            timing_fault_time_s: w.timing_fault_time_s,
            safe_output: match w.safe_output {
                SafeOutputWire::Brake => SafeOutput::Brake,
                SafeOutputWire::Coast => SafeOutput::Coast,
            },
            link_loss: match w.link_loss {
                LinkLossWire::Coast => LinkLoss::Coast,
                LinkLossWire::Brake => LinkLoss::Brake,
                LinkLossWire::HoldZero => LinkLoss::HoldZero,
            },
        }
    }
}
