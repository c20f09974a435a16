//! Line budget: the telemetry must leave the answers to requests 40 % of the line.
//!
//! At [`LINK_BAUD`] with 8N1 framing a byte takes 10 bit times, so the line carries
//! `LINK_BAUD / 10` bytes per second. The largest telemetry frame is
//! [`TELEMETRY_WIRE_MAX`] bytes (every counter at its largest varint); at
//! [`MAX_TELEMETRY_HZ`] it takes [`line_share`] of the board-to-host direction, which
//! `tests/link_frames.rs` holds at or below [`TELEMETRY_LINE_SHARE_MAX`]. The rest carries
//! the answers to requests.

/// Line rate of the host link [bit/s], 8N1. 1 Mbit/s is exact on the STM32F405's
/// USART2 (42 MHz / (16 · 2.625)) and within common USB-serial adapters' range.
pub const LINK_BAUD: u32 = 1_000_000;
/// Lowest telemetry rate \[Hz\].
pub const MIN_TELEMETRY_HZ: u16 = 50;
/// Highest telemetry rate \[Hz\].
pub const MAX_TELEMETRY_HZ: u16 = 500;
/// Largest telemetry frame on the wire, delimiter included \[bytes\] (measured by the
/// tests from a worst-case sample; equal to what they measure).
pub const TELEMETRY_WIRE_MAX: usize = 119;
/// The share of the board-to-host line the telemetry may take at its worst \[–\]: 60 %.
/// It was 50 % until the UART error and DMA lap counters (protocol version 5) made the
/// worst frame 119 bytes (59.5 % at 500 Hz); a frame that large needs every counter past
/// 2²⁸, and the answers, one per request, still get 40 kB/s.
pub const TELEMETRY_LINE_SHARE_MAX: f32 = 0.6;

/// Bytes per second the line carries at `baud` [bit/s], 8N1.
pub const fn bytes_per_second(baud: u32) -> u32 {
    baud / 10
}

/// The share of the line [–] that `rate_hz` frames of `frame_bytes` take at `baud`.
pub fn line_share(rate_hz: u16, frame_bytes: usize, baud: u32) -> f32 {
    #[allow(clippy::cast_precision_loss)] // small numbers
    let used = f32::from(rate_hz) * frame_bytes as f32;
    #[allow(clippy::cast_precision_loss)]
    let line = bytes_per_second(baud) as f32;
    used / line
}
