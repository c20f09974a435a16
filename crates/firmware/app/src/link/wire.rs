//! `AppParams` ↔ the protocol's parameter groups. The gains and the safety group are the
//! same types on both sides; the robot and observer convert through the protocol's
//! conversions of the core's types (`ndo_smc_protocol::link`, `params/convert.rs`); the
//! groups only the board has (motor, encoder) convert here, beside nothing else that
//! maps them.

use ndo_smc_protocol::link::{EncoderWire, MotorWire, ParamGroup, Params, TelemetryWire};

use super::Settings;
use crate::{EncoderParams, MotorParams};

/// Group `group` of `settings` as sent on the wire.
pub fn group_of(settings: &Settings, group: ParamGroup) -> Params {
    let p = &settings.params;
    match group {
        ParamGroup::Robot => Params::Robot(p.robot.into()),
        ParamGroup::Motor => Params::Motor(p.motor.into()),
        ParamGroup::Encoder => Params::Encoder(p.encoder.into()),
        ParamGroup::Gains => Params::Gains(p.gains),
        ParamGroup::Observer => Params::Observer(p.observer.into()),
        ParamGroup::Safety => Params::Safety(p.safety),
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
        Params::Safety(w) => p.safety = w,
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
