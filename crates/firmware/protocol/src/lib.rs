#![doc = include_str!("../README.md")]
#![no_std]

mod decoder;
mod error;
mod frame;
pub mod link;
mod message;
mod sequence;
mod stats;

pub use decoder::Decoder;
pub use error::{EncodeError, FrameError};
pub use frame::{CRC, CRC_LEN, Frame, MAX_ENCODED, MAX_PAYLOAD, MAX_WIRE, encode};
pub use message::{Command, Message};
pub use sequence::SequenceFilter;
pub use stats::LinkStats;
