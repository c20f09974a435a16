//! Run-time parameters on the wire, in groups small enough for one frame each.
//!
//! Where a group has a layout of its own (the robot's `[right, left]` arrays, the
//! observer's on/off flag), the wire type is the protocol's and its conversion to and
//! from the core's type is written once, in `params/convert.rs`. The sliding-mode gains,
//! their switching law and the speed estimator's kind *are* the core's types
//! ([`GainsWire`] = `ndo_smc::SmcGains`): postcard encodes them field by field, so a gain
//! added to the core is carried by the link, the store, `board.toml` and `ndo-smc-ctl
//! load` without a second list, and the byte-exact test in `params/convert.rs` fails
//! until [`super::PROTOCOL_VERSION`] is bumped. The motor, encoder and safety groups
//! are one type each for the board and the wire ([`MotorParams`], [`EncoderParams`],
//! [`SafetyParams`], in `params/motor.rs`, `params/encoder.rs` and `params/safety.rs`,
//! which the app re-exports). The telemetry group is the board's alone (`ndo_smc_app`);
//! its conversion lives beside the app's type. Units as in
//! `ndo_smc_app::AppParams`.

use serde::{Deserialize, Serialize};

mod convert;
mod encoder;
mod finite;
mod motor;
mod safety;

pub use encoder::{EDGE_TIMER_HZ, EncoderParams, EncoderWire};
pub use motor::{MotorParams, MotorWire};
pub use safety::{LinkLoss, LinkLossWire, SafeOutput, SafeOutputWire, SafetyParams, SafetyWire};

/// Which group `GetParams` asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum ParamGroup {
    /// [`RobotWire`].
    Robot,
    /// [`MotorWire`].
    Motor,
    /// [`EncoderWire`].
    Encoder,
    /// [`GainsWire`].
    Gains,
    /// [`ObserverWire`].
    Observer,
    /// [`SafetyWire`].
    Safety,
    /// [`TelemetryWire`].
    Telemetry,
}

impl ParamGroup {
    /// Every group, in the order a full configuration is sent.
    pub const ALL: [ParamGroup; 7] = [
        ParamGroup::Robot,
        ParamGroup::Motor,
        ParamGroup::Encoder,
        ParamGroup::Gains,
        ParamGroup::Observer,
        ParamGroup::Safety,
        ParamGroup::Telemetry,
    ];
}

/// One parameter group with its values.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Params {
    /// The robot model.
    Robot(RobotWire),
    /// Motors, gearboxes and bridges.
    Motor(MotorWire),
    /// Encoders.
    Encoder(EncoderWire),
    /// Sliding-mode gains.
    Gains(GainsWire),
    /// Disturbance observer.
    Observer(ObserverWire),
    /// Limits, command timeout and the safe outputs.
    Safety(SafetyWire),
    /// Telemetry.
    Telemetry(TelemetryWire),
}

impl Params {
    /// The group this is.
    pub fn group(&self) -> ParamGroup {
        match self {
            Params::Robot(_) => ParamGroup::Robot,
            Params::Motor(_) => ParamGroup::Motor,
            Params::Encoder(_) => ParamGroup::Encoder,
            Params::Gains(_) => ParamGroup::Gains,
            Params::Observer(_) => ParamGroup::Observer,
            Params::Safety(_) => ParamGroup::Safety,
            Params::Telemetry(_) => ParamGroup::Telemetry,
        }
    }

    /// `true` if every float is finite (the receiver drops the frame otherwise). Read
    /// through the groups' serde form (`params/finite.rs`), so no field is listed here.
    pub fn is_finite(&self) -> bool {
        finite::all_finite(self)
    }
}

/// The robot as the controller's nominal model sees it: `ndo_smc::RobotParams` field for
/// field (units and ranges there), with the torque limits as `[right, left]` arrays.
///
/// Not the core's type itself, as the gains group is: `Wheels` serialises as a
/// `{ right, left }` table, while this group's TOML (`board.toml`, `ndo-smc-ctl get` /
/// `set`) and the host's and the ROS node's readers use the arrays. The conversions both
/// ways come from one field list (`params/convert.rs`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct RobotWire {
    /// `RobotParams::mass` \[kg\].
    pub mass: f32,
    /// `RobotParams::yaw_inertia` [kg m²].
    pub yaw_inertia: f32,
    /// `RobotParams::wheel_radius` \[m\].
    pub wheel_radius: f32,
    /// `RobotParams::track_width` \[m\].
    pub track_width: f32,
    /// `RobotParams::wheel_inertia` [kg m²].
    pub wheel_inertia: f32,
    /// `RobotParams::viscous_friction` [N m s/rad].
    pub viscous_friction: f32,
    /// `RobotParams::torque_min`, `[right, left]` [N m].
    pub torque_min: [f32; 2],
    /// `RobotParams::torque_max`, `[right, left]` [N m].
    pub torque_max: [f32; 2],
}

/// The wheel-speed estimator: the core's kind (named as `[speed_estimator] kind` names
/// them, `pll`; postcard encodes the variant index, appended variants keep the others').
pub type EstimatorWire = ndo_smc::EstimatorKind;

/// The switching term of the sliding-mode law: the core's (`boundary-layer`, `sign`;
/// postcard encodes the variant index).
pub type LawWire = ndo_smc::SwitchingLaw;

/// Sliding-mode gains: the core's type, λ [1/s], K [rad/s²], Φ [rad/s] and the law, in
/// that order on the wire.
pub type GainsWire = ndo_smc::SmcGains;

/// Disturbance observer.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ObserverWire {
    /// `false` runs plain SMC (d̂ ≡ 0).
    pub enabled: bool,
    /// l [1/s].
    pub gain: f32,
    /// `true`: β = 1 − l·T_s (forward Euler); `false`: exact.
    pub forward_euler: bool,
}

/// Telemetry settings.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct TelemetryWire {
    /// Samples per second, in [`super::MIN_TELEMETRY_HZ`] ..= [`super::MAX_TELEMETRY_HZ`]
    /// and a divisor of the control rate.
    pub rate_hz: u16,
}
