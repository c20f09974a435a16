//! The two-way link (protocol version [`PROTOCOL_VERSION`]): requests from the host,
//! acknowledgements, rejections and telemetry from the board.
//!
//! One frame on the wire, in either direction:
//!
//! ```text
//! COBS( version ‖ postcard(body) ‖ CRC-32(version ‖ postcard bytes), little endian ) ‖ 0x00
//! ```
//!
//! The version byte comes first and is the one thing every future version keeps, so a
//! receiver names the other side's version instead of failing on its payload
//! ([`LinkError::Version`]). The host's body is a [`HostMessage`] (session, sequence
//! number, [`Request`]); the board's is a [`BoardMessage`] (telemetry, or the typed
//! answer to one request). Session and sequence rules: [`Session`].

mod budget;
mod codec;
mod error;
mod faults;
mod params;
mod reader;
mod reply;
mod request;
mod session;
mod telemetry;

pub use budget::{
    LINK_BAUD, MAX_TELEMETRY_HZ, MIN_TELEMETRY_HZ, TELEMETRY_LINE_SHARE_MAX, TELEMETRY_WIRE_MAX,
    bytes_per_second, line_share,
};
pub use codec::{
    BOARD_PAYLOAD_MAX, BoardFrame, HOST_PAYLOAD_MAX, HostFrame, encode_board, encode_host,
};
pub use error::{LinkError, Rejection};
pub use faults::{FaultReport, FirstFault, LATCHING, LATCHING_MASK, ResetCause};
pub use params::{
    EDGE_TIMER_HZ, EncoderParams, EncoderWire, EstimatorWire, GainsWire, LawWire, LinkLoss,
    LinkLossWire, MotorParams, MotorWire, ObserverWire, ParamGroup, Params, RobotWire, SafeOutput,
    SafeOutputWire, SafetyParams, SafetyWire, TelemetryWire,
};
pub use reader::{BoardReader, HostReader};
pub use reply::{Ack, BoardMessage, Identity, ParamsSource, Reason};
pub use request::{HostMessage, Request};
pub use session::{Incoming, Receiver, Session};
pub use telemetry::{DriveState, FaultFlags, LinkCounters, Telemetry};

/// Version of this wire format: the first byte of every frame. Version 1 was the
/// one-way reference link without a version byte (retired); version 2 counted
/// the encoder per motor revolution and had no speed estimator; version 3 had no fault
/// register and armed over a latched fault; version 4's [`LinkCounters`] ended at
/// `telemetry_dropped` (no UART error or DMA lap counters), and it had no open-loop test
/// (`Request::OpenLoop`, `DriveState::OpenLoop`) and no confirmed polarity
/// (`EncoderWire::polarity_confirmed`), and armed a board whose polarity nobody checked.
pub const PROTOCOL_VERSION: u8 = 5;
