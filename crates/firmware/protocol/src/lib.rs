#![doc = include_str!("../README.md")]
#![no_std]

mod error;
mod frame;
pub mod link;
mod sequence;

pub use error::EncodeError;
pub use frame::{CRC, CRC_LEN};
pub use sequence::SequenceFilter;
