#![doc = include_str!("../README.md")]
#![no_std]
// The control path must not be able to panic: no panicking macros, no unwrap/expect,
// no slice indexing. Tests may use all of them.
#![cfg_attr(
    not(test),
    deny(
        clippy::panic,
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::indexing_slicing,
        clippy::arithmetic_side_effects,
        clippy::unreachable,
        clippy::todo,
        clippy::unimplemented
    )
)]

mod actuator;
mod bounds;
mod cascade;
mod controller;
mod error;
mod estimator;
mod fault;
mod input;
mod kanayama;
mod limits;
mod matrix;
mod model;
mod observer;
mod params;
mod pi;
mod record;
mod scalar;
mod smc;
pub mod trig;
mod wheels;

pub use actuator::TorqueRange;
pub use bounds::LawBounds;
pub use cascade::{CASCADE_SIGNALS, Cascade, CascadeStep};
pub use controller::VelocityController;
pub use error::{ConfigError, Detailed, Field, Unrepresentable};
pub use estimator::{
    DEFAULT_TIMER_HZ, EdgeTimes, EncoderCounter, EncoderSpeed, EstimatorKind, EstimatorParams,
    EstimatorState, MAX_BANDWIDTH_PERIODS, MAX_RECOMMENDED_BANDWIDTH, MAX_TICKS_PER_PERIOD,
    MIN_RECOMMENDED_BANDWIDTH, STANDSTILL_PERIODS, SpeedEstimate, SpeedEstimator,
};
pub use fault::InputFault;
pub use input::VelocityInput;
pub use kanayama::{
    KanayamaGains, OuterLoop, Pose, PoseError, ReferenceState, WheelReference, wrap_angle,
};
pub use limits::{InputLimits, LimitError, LimitField, PoseLimits};
pub use model::NominalModel;
pub use observer::{Discretisation, NdoConfig, ObserverGains};
pub use params::RobotParams;
pub use pi::{InertiaMode, PiConfig, PiGains, PiState};
pub use record::StepRecord;
pub use scalar::Scalar;
pub use smc::{SmcConfig, SmcGains, SmcState, SwitchingLaw};
pub use wheels::Wheels;

/// The fixed-point scalar: signed Q16.16, range [−32768, 32768), resolution 2⁻¹⁶.
#[cfg(feature = "fixed-point")]
pub use ::fixed::types::I16F16;

/// The paper's control period T_s = 1 ms \[s\].
pub const PAPER_PERIOD_S: f32 = 1.0e-3;
