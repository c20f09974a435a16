//! The received bytes of each control period: the host's valid requests (the same in
//! the quiet and the flood schedule) and, in the flood, a stream of frames the board's
//! receiver must drop unread, at or above the link's byte rate.
//!
//! Every junk frame is built so that its fate follows from the frame format alone
//! (docs/firmware.md, "Loop timing under a UART flood"): a fresh reference with one data
//! byte changed (checksum: CRC-32 detects every single-byte error); a COBS group of at
//! most five bytes (truncated: no room for the version byte, a body and the CRC); a COBS
//! code that promises more bytes than the frame has (COBS); more bytes than the largest
//! host frame (oversize); a checked frame of another protocol version (version); a
//! checked frame carrying NaN (non-finite); a checked frame with an unknown request
//! index (payload); random bytes (noise: dropped, for whichever reason). Junk frames are
//! never cut by a valid one: a period that carries a valid frame first completes the
//! junk frame in progress.

use ndo_smc_pil_kernel::flood::{MAX_PERIOD_BYTES, QUEUE_CAPACITY};
use ndo_smc_plant::SplitMix64;
use ndo_smc_protocol::link::{
    HostFrame, HostMessage, LINK_BAUD, PROTOCOL_VERSION, Request, encode_host,
};
use ndo_smc_protocol::{CRC, CRC_LEN};

/// Control periods per schedule (2 s at 1 kHz).
pub const PERIODS: usize = 2000;
/// The link's byte rate per 1 ms period at [`LINK_BAUD`], 8N1 (10 bit times a byte):
/// 100 bytes; the flood sends this many junk bytes in every period without a valid
/// frame.
pub const JUNK_BYTES_PER_PERIOD: usize = (LINK_BAUD / 10 / 1000) as usize;
/// A reference every this many periods.
const REFERENCE_EVERY: usize = 3;
/// The period in which the host sends more references than the request queue holds.
pub const COMMAND_BURST_PERIOD: usize = 900;
/// References in that burst: two more than the queue's capacity.
pub const COMMAND_BURST: usize = QUEUE_CAPACITY + 2;
/// The period in which the flood delivers a whole buffer of junk at once
/// ([`MAX_PERIOD_BYTES`]).
pub const JUNK_BURST_PERIOD: usize = 1201;
/// Disarm and re-arm: references in between are refused by the application.
const DISARM_PERIOD: usize = 1500;
const REARM_PERIOD: usize = 1530;
/// The host's session number (one varint byte, so that the command burst fits a
/// period's entry).
const SESSION: u32 = 0x5E;

/// What the receiver must report at the end, by construction.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Expected {
    /// Valid requests sent (all must be accepted).
    pub accepted: u32,
    /// Accepted requests that find the queue full.
    pub queue_full: u32,
    /// `Done` answers: the `Arm` and `Disarm` requests.
    pub done: u32,
    /// Junk frames delivered whole (all must be dropped).
    pub junk: u32,
    /// Exact counts: oversize, version, non-finite, payload.
    pub oversize: u32,
    /// See [`Expected::oversize`].
    pub version: u32,
    /// See [`Expected::oversize`].
    pub non_finite: u32,
    /// See [`Expected::oversize`].
    pub payload: u32,
    /// Lower bounds (noise adds to them): checksum, truncated, COBS.
    pub checksum: u32,
    /// See [`Expected::checksum`].
    pub truncated: u32,
    /// See [`Expected::checksum`].
    pub cobs: u32,
    /// Noise frames (dropped for any reason).
    pub noise: u32,
}

/// A schedule: the bytes of each period and the outcome it must produce.
pub struct Schedule {
    /// Received bytes per period.
    pub periods: Vec<Vec<u8>>,
    /// What the receiver must count.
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

/// The host's valid requests by period; the session is opened first.
fn valid_requests(period: usize) -> Vec<Request> {
    let reference = |k: usize| {
        let k = k as f32;
        Request::Reference {
            w_ref: [6.0 + (k % 40.0) * 0.1, 5.0 + (k % 30.0) * 0.1],
            w_ref_dot: [0.0, 0.0],
        }
    };
    match period {
        0 => vec![Request::Identify, Request::Arm],
        REARM_PERIOD => vec![Request::Arm],
        DISARM_PERIOD => vec![Request::Disarm],
        COMMAND_BURST_PERIOD => (0..COMMAND_BURST).map(|k| reference(period + k)).collect(),
        p if p % REFERENCE_EVERY == 0 => vec![reference(p)],
        _ => Vec::new(),
    }
}

/// One host frame, delimiter included.
fn host_frame(seq: u32, request: Request) -> Vec<u8> {
    encode_host(&HostMessage {
        session: SESSION,
        seq,
        request,
    })
    .map(|f| f.to_vec())
    .unwrap_or_default()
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

/// `version` ‖ `body` ‖ CRC-32 (little endian), COBS-encoded, delimiter: a frame with
/// a correct checksum around whatever body.
fn checked_frame(version: u8, body: &[u8]) -> Vec<u8> {
    let mut signed = vec![version];
    signed.extend_from_slice(body);
    let crc = CRC.checksum(&signed);
    signed.extend_from_slice(&crc.to_le_bytes());
    let mut out = vec![0u8; cobs::max_encoding_length(signed.len())];
    let n = cobs::encode(&signed, &mut out);
    out.truncate(n);
    out.push(0);
    out
}

/// The postcard bytes of a host message's session and sequence number.
fn header(seq: u32) -> Vec<u8> {
    let mut p = Vec::new();
    varint(SESSION, &mut p);
    varint(seq, &mut p);
    p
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
    Checksum,
    Truncated,
    Cobs,
    Oversize,
    Version,
    NonFinite,
    Payload,
    Noise,
}

const CYCLE: [Junk; 8] = [
    Junk::Checksum,
    Junk::Truncated,
    Junk::Cobs,
    Junk::Oversize,
    Junk::Version,
    Junk::NonFinite,
    Junk::Payload,
    Junk::Noise,
];

/// Builds the junk frames on demand, from the host's last sequence number.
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

    /// A junk frame of `kind`. Its sequence numbers lie far ahead of the host's, so
    /// that a frame the receiver took for valid would show as accepted (and fail).
    fn frame(&mut self, kind: Junk, last_seq: u32) -> Vec<u8> {
        match kind {
            Junk::Checksum => {
                let mut f = host_frame(
                    last_seq.wrapping_add(1000),
                    Request::Reference {
                        w_ref: [1.0, -1.0],
                        w_ref_dot: [0.0, 0.0],
                    },
                );
                if let Some(i) = last_data_byte(&f) {
                    f[i] = if f[i] == 1 { 2 } else { f[i] ^ 1 };
                }
                f
            }
            Junk::Truncated => {
                let n = 1 + self.k % (1 + CRC_LEN);
                let mut f = vec![n as u8 + 1];
                f.extend((0..n).map(|_| self.rng.nonzero()));
                f.push(0);
                f
            }
            Junk::Cobs => vec![0x10, 0x01, 0x02, 0x00],
            Junk::Oversize => {
                let mut f: Vec<u8> = (0..HostFrame::new().capacity())
                    .map(|_| self.rng.nonzero())
                    .collect();
                f.push(0);
                f
            }
            Junk::Version => {
                let mut p = header(last_seq.wrapping_add(2000));
                p.push(1); // Identify
                checked_frame(PROTOCOL_VERSION.wrapping_add(1), &p)
            }
            Junk::NonFinite => {
                let mut p = header(last_seq.wrapping_add(3000));
                p.push(0); // Reference
                for x in [f32::NAN, 1.0, 0.0, 0.0] {
                    p.extend_from_slice(&x.to_le_bytes());
                }
                checked_frame(PROTOCOL_VERSION, &p)
            }
            Junk::Payload => {
                let mut p = header(last_seq.wrapping_add(4000));
                p.push(0x7F); // no such request
                checked_frame(PROTOCOL_VERSION, &p)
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
            Junk::Checksum => e.checksum += 1,
            Junk::Truncated => e.truncated += 1,
            Junk::Cobs => e.cobs += 1,
            Junk::Oversize => e.oversize += 1,
            Junk::Version => e.version += 1,
            Junk::NonFinite => e.non_finite += 1,
            Junk::Payload => e.payload += 1,
            Junk::Noise => e.noise += 1,
        }
    }

    /// Up to `limit` bytes; with `whole`, stops after the first delimiter at or past
    /// `limit` instead (so that no junk frame is left open).
    fn take(&mut self, limit: usize, whole: bool, last_seq: u32, e: &mut Expected) -> Vec<u8> {
        let mut out = Vec::new();
        loop {
            if self.current_kind.is_none() {
                if whole && out.len() >= limit {
                    return out;
                }
                let kind = CYCLE[self.k % CYCLE.len()];
                self.current = self.frame(kind, last_seq);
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

/// The quiet schedule (valid requests only) or the flood (the same plus junk).
pub fn build(flood: bool) -> Schedule {
    let mut expected = Expected::default();
    let mut junk = JunkStream::new();
    let mut seq = 0u32;
    let mut periods = Vec::with_capacity(PERIODS);
    for p in 0..PERIODS {
        let requests = valid_requests(p);
        let mut bytes = Vec::new();
        if flood && p > 0 {
            let (limit, whole) = match p {
                JUNK_BURST_PERIOD => (MAX_PERIOD_BYTES - HostFrame::new().capacity() - 2, true),
                // Nothing left open for the command burst, which fills its entry alone.
                _ if p + 1 == COMMAND_BURST_PERIOD => (JUNK_BYTES_PER_PERIOD, true),
                _ if requests.is_empty() => (JUNK_BYTES_PER_PERIOD, false),
                // Finish the junk frame in progress before the valid frames.
                _ => (0, true),
            };
            bytes = junk.take(limit, whole, seq, &mut expected);
        }
        if !requests.is_empty() {
            // A delimiter first, so that a valid frame is never glued to what came before.
            bytes.push(0);
        }
        for (queued, request) in requests.into_iter().enumerate() {
            seq += 1;
            expected.done += u32::from(matches!(request, Request::Arm | Request::Disarm));
            bytes.extend(host_frame(seq, request));
            expected.accepted += 1;
            if queued >= QUEUE_CAPACITY {
                expected.queue_full += 1;
            }
        }
        periods.push(bytes);
    }
    Schedule { periods, expected }
}

#[cfg(test)]
mod tests;
