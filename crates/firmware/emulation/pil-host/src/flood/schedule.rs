//! The received bytes of each control period: the host's valid commands (the same in
//! the quiet and the flood schedule) and, in the flood, a stream of frames the decoder
//! must drop, at or above the UART's byte rate.
//!
//! Every junk frame is built so that its fate follows from the frame format alone
//! (docs/firmware.md, "Flood"): a copy of a frame already accepted (replayed); a fresh
//! sequence number with one data byte changed (checksum: CRC-32 detects every
//! single-byte error); a COBS group of at most four bytes (truncated); a COBS code
//! that promises more bytes than the frame has (COBS); more than `MAX_ENCODED` bytes
//! (oversize); a checked frame carrying NaN (non-finite); a checked frame with an
//! unknown command index (payload); random bytes (noise: dropped, for whichever
//! reason). Junk frames are never cut by a valid one: a period that carries a valid
//! frame first completes the junk frame in progress.

use ndo_smc_pil_kernel::flood::{MAX_PERIOD_BYTES, QUEUE_CAPACITY};
use ndo_smc_plant::SplitMix64;
use ndo_smc_protocol::{CRC, Command, MAX_ENCODED, Message, encode};

/// Control periods per schedule (2 s at 1 kHz).
pub const PERIODS: usize = 2000;
/// The UART's byte rate per 1 ms period at 115 200 bit/s, 8N1: 11.52 bytes; the
/// flood sends 12 junk bytes in every period, on top of the valid frames.
pub const JUNK_BYTES_PER_PERIOD: usize = 12;
/// A reference every this many periods (≈ 9 bytes per period).
const REFERENCE_EVERY: usize = 3;
/// The period in which the host sends more references than the queue holds.
pub const COMMAND_BURST_PERIOD: usize = 900;
/// References in that burst: two more than the queue's capacity.
pub const COMMAND_BURST: usize = QUEUE_CAPACITY + 2;
/// The period in which the flood delivers a whole buffer of junk at once
/// ([`MAX_PERIOD_BYTES`], 22 periods' worth of line time).
pub const JUNK_BURST_PERIOD: usize = 1201;
/// Disarm and re-arm: references in between are refused by the application.
const DISARM_PERIOD: usize = 1500;
const REARM_PERIOD: usize = 1530;

/// What the decoder must report at the end, by construction.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Expected {
    /// Valid frames sent (all must be accepted).
    pub accepted: u32,
    /// Accepted commands that find the queue full.
    pub queue_full: u32,
    /// Junk frames delivered whole (all must be dropped).
    pub junk: u32,
    /// Exact counts: replayed, oversize, non-finite.
    pub replayed: u32,
    /// See [`Expected::replayed`].
    pub oversize: u32,
    /// See [`Expected::replayed`].
    pub non_finite: u32,
    /// Lower bounds (noise adds to them): checksum, truncated, COBS, payload.
    pub checksum: u32,
    /// See [`Expected::checksum`].
    pub truncated: u32,
    /// See [`Expected::checksum`].
    pub cobs: u32,
    /// See [`Expected::checksum`].
    pub payload: u32,
    /// Noise frames (dropped for any reason).
    pub noise: u32,
}

/// A schedule: the bytes of each period and the outcome it must produce.
pub struct Schedule {
    /// Received bytes per period.
    pub periods: Vec<Vec<u8>>,
    /// What the decoder must count.
    pub expected: Expected,
}

impl Schedule {
    /// The file the image reads (`ndo_smc_pil_kernel::flood`).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::new();
        for p in &self.periods {
            out.extend_from_slice(&(p.len() as u32).to_le_bytes());
            out.extend_from_slice(p);
        }
        out
    }
}

/// The host's valid commands by period, with increasing sequence numbers.
fn valid_commands(period: usize) -> Vec<Command> {
    let reference = |k: usize| {
        let k = k as f32;
        Command::Reference {
            w_ref: [6.0 + (k % 40.0) * 0.1, 5.0 + (k % 30.0) * 0.1],
            w_ref_dot: [0.0, 0.0],
        }
    };
    match period {
        0 | REARM_PERIOD => vec![Command::Arm],
        DISARM_PERIOD => vec![Command::Disarm],
        COMMAND_BURST_PERIOD => (0..COMMAND_BURST).map(|k| reference(period + k)).collect(),
        p if p % REFERENCE_EVERY == 0 => vec![reference(p)],
        _ => Vec::new(),
    }
}

/// Junk bytes from the plant's SplitMix64.
trait JunkBytes {
    /// A byte in 1..=255 (never the delimiter).
    fn nonzero(&mut self) -> u8;
}

impl JunkBytes for SplitMix64 {
    fn nonzero(&mut self) -> u8 {
        (self.next_u64() % 255) as u8 + 1
    }
}

/// LEB128, as postcard writes a `u32`.
fn varint(mut v: u32, out: &mut Vec<u8>) {
    loop {
        let b = (v & 0x7F) as u8;
        v >>= 7;
        if v == 0 {
            out.push(b);
            return;
        }
        out.push(b | 0x80);
    }
}

/// `payload` + CRC-32 (little endian), COBS-encoded, delimiter: a frame with a
/// correct checksum around whatever payload.
fn checked_frame(payload: &[u8]) -> Vec<u8> {
    let mut body = payload.to_vec();
    body.extend_from_slice(&CRC.checksum(payload).to_le_bytes());
    let mut out = vec![0u8; cobs::max_encoding_length(body.len())];
    let n = cobs::encode(&body, &mut out);
    out.truncate(n);
    out.push(0);
    out
}

/// The index of the last COBS data byte (not a code byte) before the delimiter.
fn last_data_byte(frame: &[u8]) -> Option<usize> {
    let body = frame.len().checked_sub(1)?;
    let mut codes = vec![false; body];
    let mut i = 0;
    while i < body {
        codes[i] = true;
        i += usize::from(frame[i].max(1));
    }
    (0..body).rev().find(|&k| !codes[k])
}

/// The junk kinds, in the order the stream cycles through them.
#[derive(Clone, Copy)]
enum Junk {
    Replayed,
    Checksum,
    Truncated,
    Cobs,
    Oversize,
    NonFinite,
    Payload,
    Noise,
}

const CYCLE: [Junk; 8] = [
    Junk::Replayed,
    Junk::Checksum,
    Junk::Truncated,
    Junk::Cobs,
    Junk::Oversize,
    Junk::NonFinite,
    Junk::Payload,
    Junk::Noise,
];

/// Builds the junk frames on demand, from what the host has sent so far.
struct JunkStream {
    k: usize,
    rng: SplitMix64,
    /// The junk frame being delivered and how much of it is out.
    current: Vec<u8>,
    current_kind: Option<Junk>,
    sent: usize,
}

impl JunkStream {
    fn new() -> Self {
        Self {
            k: 0,
            rng: SplitMix64::new(0x5EED_F100D),
            current: Vec::new(),
            current_kind: None,
            sent: 0,
        }
    }

    fn frame(&mut self, kind: Junk, last_valid: &[u8], last_seq: u32) -> Vec<u8> {
        match kind {
            Junk::Replayed => last_valid.to_vec(),
            Junk::Checksum => {
                let fresh = Message {
                    seq: last_seq.wrapping_add(1000),
                    command: Command::Reference {
                        w_ref: [1.0, -1.0],
                        w_ref_dot: [0.0, 0.0],
                    },
                };
                let mut f = encode(&fresh).map(|f| f.to_vec()).unwrap_or_default();
                if let Some(i) = last_data_byte(&f) {
                    f[i] = if f[i] == 1 { 2 } else { f[i] ^ 1 };
                }
                f
            }
            Junk::Truncated => {
                let n = 1 + self.k % 4;
                let mut f = vec![n as u8 + 1];
                f.extend((0..n).map(|_| self.rng.nonzero()));
                f.push(0);
                f
            }
            Junk::Cobs => vec![0x10, 0x01, 0x02, 0x00],
            Junk::Oversize => {
                let mut f: Vec<u8> = (0..=MAX_ENCODED).map(|_| self.rng.nonzero()).collect();
                f.push(0);
                f
            }
            Junk::NonFinite => {
                let mut p = Vec::new();
                varint(last_seq.wrapping_add(2000), &mut p);
                p.push(0); // Reference
                for x in [f32::NAN, 1.0, 0.0, 0.0] {
                    p.extend_from_slice(&x.to_le_bytes());
                }
                checked_frame(&p)
            }
            Junk::Payload => {
                let mut p = Vec::new();
                varint(last_seq.wrapping_add(3000), &mut p);
                p.push(7); // no such command
                checked_frame(&p)
            }
            Junk::Noise => {
                let n = 1 + (self.rng.next_u64() % 20) as usize;
                let mut f: Vec<u8> = (0..n).map(|_| self.rng.nonzero()).collect();
                f.push(0);
                f
            }
        }
    }

    /// Counts the frame just completed.
    fn complete(&mut self, e: &mut Expected) {
        let Some(kind) = self.current_kind.take() else {
            return;
        };
        e.junk += 1;
        match kind {
            Junk::Replayed => e.replayed += 1,
            Junk::Checksum => e.checksum += 1,
            Junk::Truncated => e.truncated += 1,
            Junk::Cobs => e.cobs += 1,
            Junk::Oversize => e.oversize += 1,
            Junk::NonFinite => e.non_finite += 1,
            Junk::Payload => e.payload += 1,
            Junk::Noise => e.noise += 1,
        }
    }

    /// Up to `limit` bytes; with `whole`, stops after the first delimiter at or past
    /// `limit` instead (so that no junk frame is left open).
    fn take(
        &mut self,
        limit: usize,
        whole: bool,
        last_valid: &[u8],
        last_seq: u32,
        e: &mut Expected,
    ) -> Vec<u8> {
        let mut out = Vec::new();
        loop {
            if self.current_kind.is_none() {
                if whole && out.len() >= limit {
                    return out;
                }
                let kind = CYCLE[self.k % CYCLE.len()];
                self.current = self.frame(kind, last_valid, last_seq);
                self.current_kind = Some(kind);
                self.sent = 0;
                self.k += 1;
            }
            while self.sent < self.current.len() {
                if !whole && out.len() >= limit {
                    return out;
                }
                out.push(self.current[self.sent]);
                self.sent += 1;
            }
            self.complete(e);
            if !whole && out.len() >= limit {
                return out;
            }
        }
    }
}

/// The quiet schedule (valid commands only) or the flood (the same plus junk).
pub fn build(flood: bool) -> Schedule {
    let mut expected = Expected::default();
    let mut junk = JunkStream::new();
    let mut seq = 0u32;
    let mut last_valid: Vec<u8> = Vec::new();
    let mut periods = Vec::with_capacity(PERIODS);
    for p in 0..PERIODS {
        let commands = valid_commands(p);
        let mut bytes = Vec::new();
        if flood && p > 0 {
            let (limit, whole) = match p {
                JUNK_BURST_PERIOD => (MAX_PERIOD_BYTES - MAX_ENCODED - 2, true),
                _ if commands.is_empty() => (JUNK_BYTES_PER_PERIOD, false),
                // Finish the junk frame in progress before the valid frames.
                _ => (0, true),
            };
            bytes = junk.take(limit, whole, &last_valid, seq, &mut expected);
        }
        let mut queued = 0;
        for command in commands {
            seq += 1;
            let frame = encode(&Message { seq, command })
                .map(|f| f.to_vec())
                .unwrap_or_default();
            bytes.extend_from_slice(&frame);
            last_valid = frame;
            expected.accepted += 1;
            queued += 1;
            if queued > QUEUE_CAPACITY {
                expected.queue_full += 1;
            }
        }
        periods.push(bytes);
    }
    Schedule { periods, expected }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::indexing_slicing)]
    use super::*;

    #[test]
    fn quiet_and_flood_carry_the_same_valid_frames_in_the_same_periods() {
        let (q, f) = (build(false), build(true));
        assert_eq!(q.periods.len(), PERIODS);
        assert_eq!(f.periods.len(), PERIODS);
        assert_eq!(q.expected.accepted, f.expected.accepted);
        assert_eq!(q.expected.junk, 0);
        for (p, (qb, fb)) in q.periods.iter().zip(&f.periods).enumerate() {
            assert!(
                fb.ends_with(qb),
                "period {p}: the valid frames come last, unchanged"
            );
        }
    }

    #[test]
    fn the_flood_is_at_or_above_the_line_rate_and_fits_the_period_entries() {
        let f = build(true);
        for (p, b) in f.periods.iter().enumerate().skip(1) {
            assert!(
                b.len() >= JUNK_BYTES_PER_PERIOD || !valid_commands(p).is_empty() && !b.is_empty(),
                "period {p}"
            );
            assert!(b.len() <= MAX_PERIOD_BYTES, "period {p}: {} bytes", b.len());
        }
        assert!(f.periods[JUNK_BURST_PERIOD].len() > 200);
        // Every kind of junk occurs many times.
        let e = f.expected;
        for n in [
            e.replayed,
            e.checksum,
            e.truncated,
            e.cobs,
            e.oversize,
            e.non_finite,
            e.payload,
            e.noise,
        ] {
            assert!(n > 100, "{e:?}");
        }
    }

    #[test]
    fn the_checksum_junk_differs_from_a_valid_frame_in_one_data_byte() {
        let m = Message {
            seq: 300,
            command: Command::Reference {
                w_ref: [1.5, -2.0],
                w_ref_dot: [0.0, 0.25],
            },
        };
        let good = encode(&m).unwrap_or_default().to_vec();
        let i = last_data_byte(&good).unwrap_or(0);
        // Hand-derived from the frame in protocol/tests/frames.rs: codes at 0, 3, 4, 5,
        // 8, 9, 10, 12, 13, 14, 15, 16, 17; the last byte before the delimiter is data.
        assert_eq!(i, good.len() - 2);
        assert_eq!(last_data_byte(&[0x03, 0x11, 0x22, 0x00]), Some(2));
        assert_eq!(last_data_byte(&[0x01, 0x00]), None);
    }

    #[test]
    fn varint_matches_postcard() {
        let mut v = Vec::new();
        varint(300, &mut v);
        assert_eq!(v, [0xAC, 0x02]); // as in protocol/tests/frames.rs
    }
}
