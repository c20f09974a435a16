//! The core's parameter types ↔ the wire groups that have a layout of their own, written
//! once: the board (`ndo_smc_app`), the SIL's `board.toml` export and the host's `load`
//! all convert through these. Both directions are total (every field is copied, nothing
//! is checked): the board validates a received group with the core's builders
//! (`AppConfig::new`), whose errors name the field.

use ndo_smc::{Discretisation, ObserverGains, RobotParams, Wheels};

use super::{ObserverWire, RobotWire};

impl From<RobotParams> for RobotWire {
    fn from(r: RobotParams) -> Self {
        Self {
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
}

impl From<RobotWire> for RobotParams {
    fn from(r: RobotWire) -> Self {
        Self {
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
}

/// `None` (plain SMC, d̂ ≡ 0) goes out as `enabled: false` with the paper's gain, so a
/// later `enabled = true` alone switches a sensible observer on.
impl From<Option<ObserverGains>> for ObserverWire {
    fn from(o: Option<ObserverGains>) -> Self {
        match o {
            Some(o) => Self {
                enabled: true,
                gain: o.gain,
                forward_euler: o.discretisation == Discretisation::ForwardEuler,
            },
            None => Self {
                enabled: false,
                gain: ObserverGains::paper().gain,
                forward_euler: false,
            },
        }
    }
}

impl From<ObserverWire> for Option<ObserverGains> {
    fn from(o: ObserverWire) -> Self {
        o.enabled.then_some(ObserverGains {
            gain: o.gain,
            discretisation: if o.forward_euler {
                Discretisation::ForwardEuler
            } else {
                Discretisation::Exact
            },
        })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // a failed unwrap is a failed test
mod tests {
    use ndo_smc::{SmcGains, SwitchingLaw};

    use super::*;
    use crate::link::{GainsWire, Params};

    #[test]
    fn robot_and_observer_come_back_as_they_went() {
        let r = RobotParams {
            torque_min: Wheels::new(-2.5, -3.5),
            torque_max: Wheels::new(2.0, 4.0),
            ..RobotParams::paper_table()
        };
        assert_eq!(RobotParams::from(RobotWire::from(r)), r);
        let o = ObserverGains {
            gain: 80.0,
            discretisation: Discretisation::ForwardEuler,
        };
        for o in [Some(o), Some(ObserverGains::paper()), None] {
            assert_eq!(Option::<ObserverGains>::from(ObserverWire::from(o)), o);
        }
    }

    /// The gains group is the core's type: a field added to `SmcGains` changes these
    /// bytes, and the link's version (`PROTOCOL_VERSION`) and the board's store format
    /// with them.
    #[test]
    fn the_gains_group_keeps_its_wire_bytes() {
        let g: GainsWire = SmcGains {
            lambda: 1.0,
            switching_gain: 2.0,
            boundary_layer: 0.5,
            law: SwitchingLaw::Sign,
        };
        let mut buf = [0u8; 32];
        let bytes = postcard::to_slice(&Params::Gains(g), &mut buf).unwrap();
        assert_eq!(
            bytes,
            [3, 0, 0, 128, 63, 0, 0, 0, 64, 0, 0, 0, 63, 1],
            "the gains group's wire layout changed: bump PROTOCOL_VERSION and the store format"
        );
    }
}
