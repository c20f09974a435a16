//! The core's parameter types ↔ the wire groups that have a layout of their own, written
//! once: the board (`ndo_smc_app`), the SIL's `board.toml` export and the host's `load`
//! all convert through these. Both directions are total (every field is copied, nothing
//! is checked): the board validates a received group with the core's builders
//! (`AppConfig::new`), whose errors name the field.

use ndo_smc::{Discretisation, ObserverGains, RobotParams};

use super::{ObserverWire, RobotWire};

/// `From` both ways between a parameter type and its wire group: the fields listed first
/// are copied, those after `converted` go through their own `From` (`Wheels` ↔
/// `[right, left]`, an enum ↔ its wire enum). Each field is named once, so a pair of
/// conversions cannot drift apart; a field missing from the list fails to compile.
#[macro_export]
macro_rules! from_both_ways {
    ($a:ty, $b:ty { $($same:ident),* $(,)? } $(converted { $($conv:ident),* $(,)? })?) => {
        impl ::core::convert::From<$a> for $b {
            fn from(v: $a) -> Self {
                Self { $($same: v.$same,)* $($($conv: v.$conv.into(),)*)? }
            }
        }
        impl ::core::convert::From<$b> for $a {
            fn from(v: $b) -> Self {
                Self { $($same: v.$same,)* $($($conv: v.$conv.into(),)*)? }
            }
        }
    };
}

from_both_ways!(RobotParams, RobotWire {
    mass,
    yaw_inertia,
    wheel_radius,
    track_width,
    wheel_inertia,
    viscous_friction,
} converted {
    torque_min,
    torque_max,
});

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
    use ndo_smc::{SmcGains, SwitchingLaw, Wheels};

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
