//! `AppParams` ↔ the protocol's parameter groups, field for field.

use ndo_smc::{
    Discretisation, EstimatorKind, ObserverGains, RobotParams, SmcGains, SwitchingLaw, Wheels,
};
use ndo_smc_protocol::link::{
    EncoderWire, EstimatorWire, GainsWire, LawWire, LinkLossWire, MotorWire, ObserverWire,
    ParamGroup, Params, RobotWire, SafeOutputWire, SafetyWire, TelemetryWire,
};

use super::Settings;
use crate::{EncoderParams, LinkLoss, MotorParams, SafeOutput, SafetyParams};

/// Group `group` of `settings` as sent on the wire.
pub fn group_of(settings: &Settings, group: ParamGroup) -> Params {
    let p = &settings.params;
    match group {
        ParamGroup::Robot => Params::Robot(robot_to_wire(&p.robot)),
        ParamGroup::Motor => Params::Motor(MotorWire {
            torque_constant: p.motor.torque_constant,
            back_emf_constant: p.motor.back_emf_constant,
            resistance: p.motor.resistance,
            gear_ratio: p.motor.gear_ratio,
            gear_efficiency: p.motor.gear_efficiency,
            supply_voltage: p.motor.supply_voltage,
            max_duty: p.motor.max_duty,
            invert: p.motor.invert.into(),
        }),
        ParamGroup::Encoder => Params::Encoder(EncoderWire {
            counts_per_rev: p.encoder.counts_per_rev,
            invert: p.encoder.invert.into(),
            estimator: match p.encoder.estimator {
                EstimatorKind::Difference => EstimatorWire::Difference,
                EstimatorKind::Pll => EstimatorWire::Pll,
                EstimatorKind::Observer => EstimatorWire::Observer,
                EstimatorKind::EdgeTiming => EstimatorWire::EdgeTiming,
            },
            bandwidth: p.encoder.bandwidth,
            polarity_confirmed: p.encoder.polarity_confirmed,
        }),
        ParamGroup::Gains => Params::Gains(GainsWire {
            lambda: p.gains.lambda,
            switching_gain: p.gains.switching_gain,
            boundary_layer: p.gains.boundary_layer,
            law: match p.gains.law {
                SwitchingLaw::BoundaryLayer => LawWire::BoundaryLayer,
                SwitchingLaw::Sign => LawWire::Sign,
            },
        }),
        ParamGroup::Observer => Params::Observer(match p.observer {
            Some(o) => ObserverWire {
                enabled: true,
                gain: o.gain,
                forward_euler: o.discretisation == Discretisation::ForwardEuler,
            },
            None => ObserverWire {
                enabled: false,
                gain: ObserverGains::paper().gain,
                forward_euler: false,
            },
        }),
        ParamGroup::Safety => Params::Safety(safety_to_wire(&p.safety)),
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
        Params::Robot(r) => {
            p.robot = RobotParams {
                mass: r.mass,
                yaw_inertia: r.yaw_inertia,
                wheel_radius: r.wheel_radius,
                track_width: r.track_width,
                wheel_inertia: r.wheel_inertia,
                viscous_friction: r.viscous_friction,
                torque_min: Wheels::from(r.torque_min),
                torque_max: Wheels::from(r.torque_max),
            }
        }
        Params::Motor(m) => {
            p.motor = MotorParams {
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
        Params::Encoder(e) => {
            p.encoder = EncoderParams {
                counts_per_rev: e.counts_per_rev,
                invert: Wheels::from(e.invert),
                estimator: match e.estimator {
                    EstimatorWire::Difference => EstimatorKind::Difference,
                    EstimatorWire::Pll => EstimatorKind::Pll,
                    EstimatorWire::Observer => EstimatorKind::Observer,
                    EstimatorWire::EdgeTiming => EstimatorKind::EdgeTiming,
                },
                bandwidth: e.bandwidth,
                polarity_confirmed: e.polarity_confirmed,
            }
        }
        Params::Gains(g) => {
            p.gains = SmcGains {
                lambda: g.lambda,
                switching_gain: g.switching_gain,
                boundary_layer: g.boundary_layer,
                law: match g.law {
                    LawWire::BoundaryLayer => SwitchingLaw::BoundaryLayer,
                    LawWire::Sign => SwitchingLaw::Sign,
                },
            }
        }
        Params::Observer(o) => {
            p.observer = o.enabled.then_some(ObserverGains {
                gain: o.gain,
                discretisation: if o.forward_euler {
                    Discretisation::ForwardEuler
                } else {
                    Discretisation::Exact
                },
            })
        }
        Params::Safety(w) => p.safety = safety_from_wire(&w),
        Params::Telemetry(t) => s.telemetry_hz = t.rate_hz,
    }
    s
}

fn robot_to_wire(r: &RobotParams) -> RobotWire {
    RobotWire {
        mass: r.mass,
        yaw_inertia: r.yaw_inertia,
        wheel_radius: r.wheel_radius,
        track_width: r.track_width,
        wheel_inertia: r.wheel_inertia,
        viscous_friction: r.viscous_friction,
        torque_min: r.torque_min.into(),
        torque_max: r.torque_max.into(),
    }
}

fn safety_to_wire(s: &SafetyParams) -> SafetyWire {
    SafetyWire {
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

fn safety_from_wire(w: &SafetyWire) -> SafetyParams {
    SafetyParams {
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
