//! `AppParams` ↔ the protocol's parameter groups. The robot, gains and observer convert
//! through the protocol's conversions of the core's types (`ndo_smc_protocol::link`,
//! `params/convert.rs`); the groups only the board has (motor, encoder, safety) convert
//! here, beside nothing else that maps them.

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

ndo_smc_protocol::from_both_ways!(MotorParams, MotorWire {
    torque_constant,
    back_emf_constant,
    resistance,
    gear_ratio,
    gear_efficiency,
    supply_voltage,
    max_duty,
} converted {
    invert,
});

ndo_smc_protocol::from_both_ways!(EncoderParams, EncoderWire {
    counts_per_rev,
    estimator,
    bandwidth,
    polarity_confirmed,
} converted {
    invert,
});

ndo_smc_protocol::from_both_ways!(SafetyParams, SafetyWire {
    command_timeout_s,
    timeout_decel,
    reference_limit,
    reference_rate_limit,
    over_speed,
    stale_duty,
    stale_time_s,
    period_tolerance,
    timing_fault_time_s,
} converted {
    safe_output,
    link_loss,
});

impl From<SafeOutput> for SafeOutputWire {
    fn from(s: SafeOutput) -> Self {
        match s {
            SafeOutput::Brake => Self::Brake,
            SafeOutput::Coast => Self::Coast,
        }
    }
}

impl From<SafeOutputWire> for SafeOutput {
    fn from(s: SafeOutputWire) -> Self {
        match s {
            SafeOutputWire::Brake => Self::Brake,
            SafeOutputWire::Coast => Self::Coast,
        }
    }
}

impl From<LinkLoss> for LinkLossWire {
    fn from(l: LinkLoss) -> Self {
        match l {
            LinkLoss::Coast => Self::Coast,
            LinkLoss::Brake => Self::Brake,
            LinkLoss::HoldZero => Self::HoldZero,
        }
    }
}

impl From<LinkLossWire> for LinkLoss {
    fn from(l: LinkLossWire) -> Self {
        match l {
            LinkLossWire::Coast => Self::Coast,
            LinkLossWire::Brake => Self::Brake,
            LinkLossWire::HoldZero => Self::HoldZero,
        }
    }
}
