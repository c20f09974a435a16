//! One frame: postcard payload, CRC-32, COBS, delimiter.

use crate::{EncodeError, FrameError, Message};

/// Largest postcard encoding of a [`Message`] \[bytes\]: sequence number as a varint (≤ 5),
/// variant index (1), four `f32` (16).
pub const MAX_PAYLOAD: usize = 5 + 1 + 4 * 4;

/// Length of the checksum after the payload \[bytes\].
pub const CRC_LEN: usize = 4;

/// Largest COBS encoding of payload and checksum, without the delimiter \[bytes\].
pub const MAX_ENCODED: usize = cobs::max_encoding_length(MAX_PAYLOAD + CRC_LEN);

/// Largest frame on the wire, delimiter included \[bytes\].
pub const MAX_WIRE: usize = MAX_ENCODED + 1;

/// The checksum: CRC-32/ISO-HDLC (poly 0x04C11DB7 reflected, init and xorout
/// 0xFFFFFFFF), written little endian after the payload.
pub const CRC: crc::Crc<u32> = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC);

/// An encoded frame, delimiter included, ready to write to the UART.
pub type Frame = heapless::Vec<u8, MAX_WIRE>;

/// Encodes `message` as one frame (COBS bytes followed by the `0x00` delimiter).
///
/// # Errors
/// [`EncodeError::NonFinite`] if the reference carries NaN or infinity (the board
/// would drop it).
pub fn encode(message: &Message) -> Result<Frame, EncodeError> {
    if !message.is_finite() {
        return Err(EncodeError::NonFinite);
    }
    let mut raw = [0u8; MAX_PAYLOAD + CRC_LEN];
    let payload_len = postcard::to_slice(message, &mut raw)
        .map_err(|_| EncodeError::Serialize)?
        .len();
    let crc = CRC.checksum(raw.get(..payload_len).ok_or(EncodeError::Serialize)?);
    let body_len = payload_len + CRC_LEN;
    raw.get_mut(payload_len..body_len)
        .ok_or(EncodeError::Serialize)?
        .copy_from_slice(&crc.to_le_bytes());

    let mut wire = [0u8; MAX_WIRE];
    let encoded = cobs::try_encode(
        raw.get(..body_len).ok_or(EncodeError::Serialize)?,
        &mut wire,
    )
    .map_err(|_| EncodeError::Serialize)?;
    // `wire` is zero-initialised, so the byte after the COBS bytes is the delimiter.
    let mut frame = Frame::new();
    frame
        .extend_from_slice(wire.get(..=encoded).ok_or(EncodeError::Serialize)?)
        .map_err(|()| EncodeError::Serialize)?;
    Ok(frame)
}

/// Decodes the COBS bytes of one frame (delimiter removed) and checks its checksum,
/// payload and values. The sequence number is not checked here.
///
/// Through `cobs::decode` into a buffer of its own, not `decode_in_place`: the in-place
/// decoder indexes its buffer with a bounds check the optimiser cannot remove (cobs
/// 0.3.0 `src/dec.rs:287`; unreachable, but a panic path in the firmware), the streaming
/// one writes through `get_mut`. The two accept the same frames (`tests/properties.rs`).
pub(crate) fn decode(encoded: &[u8]) -> Result<Message, FrameError> {
    // A COBS decoding is never longer than its encoding; a longer frame cannot be ours.
    let mut decoded = [0u8; MAX_ENCODED];
    let len = cobs::decode(encoded, &mut decoded).map_err(|_| FrameError::Cobs)?;
    let body = decoded.get(..len).ok_or(FrameError::Cobs)?;
    if body.len() <= CRC_LEN {
        return Err(FrameError::Truncated);
    }
    let (payload, crc) = body
        .split_at_checked(body.len() - CRC_LEN)
        .ok_or(FrameError::Truncated)?;
    let crc = <[u8; CRC_LEN]>::try_from(crc).map_err(|_| FrameError::Truncated)?;
    if CRC.checksum(payload) != u32::from_le_bytes(crc) {
        return Err(FrameError::Checksum);
    }
    let (message, rest) =
        postcard::take_from_bytes::<Message>(payload).map_err(|_| FrameError::Payload)?;
    if !rest.is_empty() {
        return Err(FrameError::Payload);
    }
    if !message.is_finite() {
        return Err(FrameError::NonFinite);
    }
    Ok(message)
}
