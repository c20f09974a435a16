//! `AppParams` ↔ the protocol's parameter groups. The gains, motor, encoder and safety
//! groups are the same types on both sides; the robot and observer convert through the
//! protocol's conversions of the core's types (`ndo_smc_protocol::link`,
//! `params/convert.rs`).

use ndo_smc_protocol::link::{ParamGroup, Params, TelemetryWire};

use super::Settings;

/// Group `group` of `settings` as sent on the wire.
pub fn group_of(settings: &Settings, group: ParamGroup) -> Params {
    let p = &settings.params;
    match group {
        ParamGroup::Robot => Params::Robot(p.robot.into()),
        ParamGroup::Motor => Params::Motor(p.motor),
        ParamGroup::Encoder => Params::Encoder(p.encoder),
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
        Params::Motor(m) => p.motor = m,
        Params::Encoder(e) => p.encoder = e,
        Params::Gains(g) => p.gains = g,
        Params::Observer(o) => p.observer = o.into(),
        Params::Safety(w) => p.safety = w,
        Params::Telemetry(t) => s.telemetry_hz = t.rate_hz,
    }
    s
}
