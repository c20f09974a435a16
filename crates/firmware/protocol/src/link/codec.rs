//! Frames of the two-way link: version byte, postcard body, CRC-32, COBS, delimiter.

use serde::Serialize;
use serde::de::DeserializeOwned;

use super::{BoardMessage, HostMessage, LinkError, PROTOCOL_VERSION};
use crate::{CRC, CRC_LEN, EncodeError};

/// Largest postcard body of a [`HostMessage`] \[bytes\] (`tests/link_frames.rs` checks
/// every request's worst case against it).
pub const HOST_PAYLOAD_MAX: usize = 64;
/// Largest postcard body of a [`BoardMessage`] \[bytes\].
pub const BOARD_PAYLOAD_MAX: usize = 112;

const fn wire_max(payload: usize) -> usize {
    // version byte, body, CRC; COBS overhead; the delimiter.
    cobs::max_encoding_length(1 + payload + CRC_LEN) + 1
}

/// Largest host frame on the wire, delimiter included \[bytes\].
pub const HOST_WIRE_MAX: usize = wire_max(HOST_PAYLOAD_MAX);
/// Largest board frame on the wire, delimiter included \[bytes\].
pub const BOARD_WIRE_MAX: usize = wire_max(BOARD_PAYLOAD_MAX);

/// An encoded host frame, delimiter included.
pub type HostFrame = heapless::Vec<u8, HOST_WIRE_MAX>;
/// An encoded board frame, delimiter included.
pub type BoardFrame = heapless::Vec<u8, BOARD_WIRE_MAX>;

/// Encodes a host message as one frame.
///
/// # Errors
/// [`EncodeError::NonFinite`] if a reference or parameter is NaN or infinite;
/// [`EncodeError::Serialize`] if the body is longer than [`HOST_PAYLOAD_MAX`].
pub fn encode_host(message: &HostMessage) -> Result<HostFrame, EncodeError> {
    if !message.request.is_finite() {
        return Err(EncodeError::NonFinite);
    }
    let mut raw = [0u8; 1 + HOST_PAYLOAD_MAX + CRC_LEN];
    let mut wire = [0u8; HOST_WIRE_MAX];
    let n = encode_into(message, &mut raw, &mut wire)?;
    let mut frame = HostFrame::new();
    frame
        .extend_from_slice(wire.get(..n).ok_or(EncodeError::Serialize)?)
        .map_err(|()| EncodeError::Serialize)?;
    Ok(frame)
}

/// Encodes a board message as one frame.
///
/// # Errors
/// [`EncodeError::Serialize`] if the body is longer than [`BOARD_PAYLOAD_MAX`] (no
/// message the board builds is: see the tests).
pub fn encode_board(message: &BoardMessage) -> Result<BoardFrame, EncodeError> {
    let mut raw = [0u8; 1 + BOARD_PAYLOAD_MAX + CRC_LEN];
    let mut wire = [0u8; BOARD_WIRE_MAX];
    let n = encode_into(message, &mut raw, &mut wire)?;
    let mut frame = BoardFrame::new();
    frame
        .extend_from_slice(wire.get(..n).ok_or(EncodeError::Serialize)?)
        .map_err(|()| EncodeError::Serialize)?;
    Ok(frame)
}

/// Writes the frame of `body` into `wire` (zeroed, one byte longer than COBS needs)
/// using `raw` as scratch; returns the frame length with its delimiter.
fn encode_into<T: Serialize>(
    body: &T,
    raw: &mut [u8],
    wire: &mut [u8],
) -> Result<usize, EncodeError> {
    let (version, rest) = raw.split_first_mut().ok_or(EncodeError::Serialize)?;
    *version = PROTOCOL_VERSION;
    let room = rest.len().saturating_sub(CRC_LEN);
    let body_len = postcard::to_slice(body, rest.get_mut(..room).ok_or(EncodeError::Serialize)?)
        .map_err(|_| EncodeError::Serialize)?
        .len();
    let signed = 1 + body_len;
    let crc = CRC.checksum(raw.get(..signed).ok_or(EncodeError::Serialize)?);
    raw.get_mut(signed..signed + CRC_LEN)
        .ok_or(EncodeError::Serialize)?
        .copy_from_slice(&crc.to_le_bytes());
    let encoded = cobs::try_encode(
        raw.get(..signed + CRC_LEN).ok_or(EncodeError::Serialize)?,
        wire,
    )
    .map_err(|_| EncodeError::Serialize)?;
    // The delimiter: `wire` is zeroed and one byte longer than the encoding.
    *wire.get_mut(encoded).ok_or(EncodeError::Serialize)? = 0;
    Ok(encoded + 1)
}

/// Checks the COBS-decoded bytes of one frame (`body`: version ‖ postcard ‖ CRC) and
/// reads the message.
pub(crate) fn decode_body<T: DeserializeOwned>(body: &[u8]) -> Result<T, LinkError> {
    if body.len() <= 1 + CRC_LEN {
        return Err(LinkError::Truncated);
    }
    let (signed, crc) = body
        .split_at_checked(body.len() - CRC_LEN)
        .ok_or(LinkError::Truncated)?;
    let crc = <[u8; CRC_LEN]>::try_from(crc).map_err(|_| LinkError::Truncated)?;
    if CRC.checksum(signed) != u32::from_le_bytes(crc) {
        return Err(LinkError::Checksum);
    }
    let (&version, payload) = signed.split_first().ok_or(LinkError::Truncated)?;
    if version != PROTOCOL_VERSION {
        return Err(LinkError::Version { got: version });
    }
    let (message, rest) =
        postcard::take_from_bytes::<T>(payload).map_err(|_| LinkError::Payload)?;
    if !rest.is_empty() {
        return Err(LinkError::Payload);
    }
    Ok(message)
}
