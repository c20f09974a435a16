#![doc = include_str!("../README.md")]
#![no_std]

mod app;
mod bridge;
mod command;
mod encoder;
mod error;
mod hardware;
#[cfg(feature = "protocol")]
pub mod link;
pub mod mcu;
mod motor;
mod params;
mod record;
mod reference;
mod safety;

pub use app::{
    AppConfig, AppState, MAX_COMMAND_TIMEOUT_S, MAX_COUNTS_PER_PERIOD, MAX_PERIOD_S, MIN_PERIOD_S,
    OPEN_LOOP_MAX_S, OPEN_LOOP_TORQUE_MAX,
};
pub use bridge::{BridgeInputs, compare_value};
pub use command::{Command, Refusal};
pub use encoder::Encoder;
pub use error::{AppError, AppField};
pub use hardware::{DriveOutput, Hardware};
pub use motor::{Actuation, MotorMap};
pub use params::{
    AppParams, EDGE_TIMER_HZ, EncoderParams, LinkLoss, MotorParams, SafeOutput, SafetyParams,
};
pub use record::{Mode, TickRecord};
pub use reference::ReferenceState;
pub use safety::{Fault, Side};

pub use ndo_smc::Wheels;
