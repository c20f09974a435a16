//! The flood check on the two-way link (`pil-host link-flood`, image mode `link-flood`,
//! `pil/src/link_flood.rs`): the board's `link::Receiver` and its control period
//! (`Service::handle`, tick, telemetry) on a quiet schedule (the host's valid requests)
//! and on a flood (the same plus malformed frames at the line rate).
//!
//! Pass criteria, all required:
//! 1. every tick record of the flood equals the quiet run's, bit for bit;
//! 2. the receiver's counters match the schedules by construction: every valid request
//!    accepted, every malformed frame dropped, none refused, no queue overflow, the same
//!    answers;
//! 3. the control period's instruction count is the same in every period with and
//!    without the flood.

use crate::board::{self, Board, Counter};
use crate::calibrate;
use crate::image;
use ndo_smc_pil_kernel::flood::{MAX_PERIOD_BYTES, PERIOD_BYTES};
use ndo_smc_plant::SplitMix64;
use ndo_smc_protocol::link::{HostFrame, HostMessage, Request, encode_host};
use std::path::Path;

/// Control periods per schedule (1 s at 1 kHz).
const PERIODS: usize = 1000;
/// The link's byte rate per 1 ms period at 1 000 000 bit/s, 8N1: 100 bytes; the flood
/// sends at least this many bytes of malformed frames in every period.
const JUNK_BYTES_PER_PERIOD: usize = 100;
/// A reference every this many periods.
const REFERENCE_EVERY: usize = 3;
/// The host's session number.
const SESSION: u32 = 0x5EED_0001;
/// Trailer words: accepted, dropped, refused, queue full, `Done` answers.
const TRAILER_WORDS: usize = 5;

/// A schedule and the counters it must produce.
struct Schedule {
    periods: Vec<Vec<u8>>,
    /// Valid requests sent.
    valid: u32,
    /// Malformed frames sent.
    junk: u32,
}

impl Schedule {
    fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::new();
        for p in &self.periods {
            out.extend_from_slice(&(p.len() as u32).to_le_bytes());
            out.extend_from_slice(p);
        }
        out
    }
}

/// One host frame as the host sends it: a delimiter first, so that it is never glued
/// to what came before.
fn host_frame(seq: u32, request: Request) -> Result<Vec<u8>, String> {
    let frame = encode_host(&HostMessage {
        session: SESSION,
        seq,
        request,
    })
    .map_err(|e| format!("link-flood: encode: {e:?}"))?;
    let mut v = vec![0u8];
    v.extend_from_slice(&frame);
    Ok(v)
}

/// The host's valid requests of `period`: Identify, Arm, then a reference every third.
fn valid(period: usize) -> Option<Request> {
    match period {
        0 => Some(Request::Identify),
        1 => Some(Request::Arm),
        p if p % REFERENCE_EVERY == 0 => {
            let k = (p % 40) as f32;
            Some(Request::Reference {
                w_ref: [6.0 + 0.1 * k, 5.0 + 0.05 * k],
                w_ref_dot: [0.0, 0.0],
            })
        }
        _ => None,
    }
}

/// A malformed frame, delimiter included; `k` picks the kind: random bytes (noise), a
/// fresh reference with one body byte changed (checksum: CRC-32 detects every
/// single-byte error), or more bytes than a host frame can have (oversize).
fn junk_frame(k: u32, seq: u32, rng: &mut SplitMix64) -> Result<Vec<u8>, String> {
    let nonzero = |rng: &mut SplitMix64| (rng.next_u64() % 255) as u8 + 1;
    let mut v = match k % 3 {
        0 => {
            let n = 1 + (rng.next_u64() % 40) as usize;
            (0..n).map(|_| nonzero(rng)).collect()
        }
        1 => {
            let frame = host_frame(
                seq,
                Request::Reference {
                    w_ref: [1.0, 1.0],
                    w_ref_dot: [0.0, 0.0],
                },
            )?;
            let wire = frame.get(1..frame.len() - 1).unwrap_or_default();
            let mut body = vec![0u8; wire.len()];
            let n = cobs::decode(wire, &mut body).map_err(|e| format!("cobs: {e:?}"))?;
            body.truncate(n);
            let i = 1 + (rng.next_u64() as usize) % (body.len() - 1);
            body[i] ^= 0x5A;
            let mut out = vec![0u8; cobs::max_encoding_length(body.len())];
            let m = cobs::encode(&body, &mut out);
            out.truncate(m);
            out
        }
        // Longer than the largest host frame (the frame type's capacity).
        _ => (0..HostFrame::new().capacity() + 8)
            .map(|_| nonzero(rng))
            .collect(),
    };
    v.push(0);
    Ok(v)
}

/// The schedule: valid requests each period (both runs), then in the flood whole
/// malformed frames of at least the line rate's bytes (never cut by a valid frame).
fn build(flood: bool) -> Result<Schedule, String> {
    let mut rng = SplitMix64::new(0x11_F100D);
    let mut seq = 0u32;
    let mut s = Schedule {
        periods: Vec::with_capacity(PERIODS),
        valid: 0,
        junk: 0,
    };
    for p in 0..PERIODS {
        let mut bytes = Vec::new();
        if let Some(r) = valid(p) {
            seq += 1;
            bytes.extend(host_frame(seq, r)?);
            s.valid += 1;
        }
        let start = bytes.len();
        while flood && bytes.len() - start < JUNK_BYTES_PER_PERIOD {
            // Junk references carry sequence numbers far ahead, so that a frame the
            // receiver took for valid would show as accepted (and fail the check).
            bytes.extend(junk_frame(s.junk, seq + 1_000_000, &mut rng)?);
            s.junk += 1;
        }
        if bytes.len() > MAX_PERIOD_BYTES {
            return Err(format!(
                "link-flood: period {p} has {} bytes, more than {MAX_PERIOD_BYTES}",
                bytes.len()
            ));
        }
        s.periods.push(bytes);
    }
    Ok(s)
}

/// What one image run produced.
struct Run {
    records: Vec<u8>,
    trailer: [u32; TRAILER_WORDS],
    counts: Vec<u64>,
}

fn run_once(
    board: Board,
    image: &Path,
    plugin: &Path,
    work: &Path,
    name: &str,
    schedule: &Schedule,
) -> Result<Run, String> {
    let input = work.join(format!("link-flood-{board}-{name}.bin"));
    let output = work.join(format!("link-flood-{board}-{name}.out"));
    std::fs::write(&input, schedule.to_bytes())
        .map_err(|e| format!("cannot write {}: {e}", input.display()))?;
    let m = image::markers(image)?;
    let counter = Counter {
        plugin: plugin.to_owned(),
        begin: m.begin,
        end: m.end,
        out: work.join(format!("link-flood-{board}-{name}.counts")),
    };
    let _ = std::fs::remove_file(&counter.out);
    let (i, o) = (input.display().to_string(), output.display().to_string());
    let run = board::run(
        board,
        image,
        &["link-flood", &i, &o, "tick"],
        Some(&counter),
    )
    .map_err(|e| e.to_string())?;
    if !run.success || !run.stderr.contains("unmatched=0") {
        return Err(format!(
            "link-flood run `{name}` failed on {board}:\n{}{}",
            run.stdout, run.stderr
        ));
    }
    let bytes =
        std::fs::read(&output).map_err(|e| format!("cannot read {}: {e}", output.display()))?;
    let n = schedule.periods.len();
    if bytes.len() != n * PERIOD_BYTES + 4 * TRAILER_WORDS {
        return Err(format!(
            "link-flood output {}: {} bytes, expected {n} records and the trailer",
            output.display(),
            bytes.len()
        ));
    }
    let (records, tail) = bytes.split_at(n * PERIOD_BYTES);
    let mut trailer = [0u32; TRAILER_WORDS];
    for (t, c) in trailer.iter_mut().zip(tail.chunks_exact(4)) {
        *t = u32::from_le_bytes([c[0], c[1], c[2], c[3]]);
    }
    Ok(Run {
        records: records.to_vec(),
        trailer,
        counts: calibrate::read_counts(&counter.out)?,
    })
}

/// The trailer a run of `s` must end with: accepted, dropped, refused, queue full,
/// `Done` answers (the `Arm`; `Identify` is answered with the identity).
fn expected(s: &Schedule) -> [u32; TRAILER_WORDS] {
    [s.valid, s.junk, 0, 0, 1]
}

/// The first period whose control-period counts differ.
fn first_count_difference(a: &[u64], b: &[u64]) -> Option<usize> {
    a.iter().zip(b).position(|(x, y)| x != y)
}

/// `link-flood`: runs both schedules and checks the criteria of the module doc.
pub fn run(board: Board, image: &Path, plugin: &Path, work: &Path) -> Result<(), String> {
    std::fs::create_dir_all(work).map_err(|e| format!("{}: {e}", work.display()))?;
    let overhead = calibrate::overhead(board, image, plugin, work)?;
    let (quiet, flood) = (build(false)?, build(true)?);
    let q = run_once(board, image, plugin, work, "quiet", &quiet)?;
    let f = run_once(board, image, plugin, work, "flood", &flood)?;
    if q.records != f.records {
        let i = q
            .records
            .iter()
            .zip(&f.records)
            .position(|(a, b)| a != b)
            .unwrap_or_default();
        return Err(format!(
            "link-flood on {board}: the flood changed the tick record of period {}",
            i / PERIOD_BYTES
        ));
    }
    for (name, run, s) in [("quiet", &q, &quiet), ("flood", &f, &flood)] {
        let want = expected(s);
        if run.trailer != want {
            return Err(format!(
                "link-flood on {board} ({name}): counters [accepted, dropped, refused, \
                 queue_full, done] = {:?}, expected {want:?}",
                run.trailer
            ));
        }
    }
    if q.counts.len() != PERIODS || f.counts.len() != PERIODS {
        return Err(format!(
            "link-flood on {board}: {} and {} control windows counted, expected {PERIODS}",
            q.counts.len(),
            f.counts.len()
        ));
    }
    if let Some(p) = first_count_difference(&q.counts, &f.counts) {
        return Err(format!(
            "link-flood on {board}: period {p}'s control period took {} instructions quiet, \
             {} flooded",
            q.counts[p], f.counts[p]
        ));
    }
    let max = q.counts.iter().max().copied().unwrap_or_default();
    let junk_bytes: usize = flood
        .periods
        .iter()
        .zip(&quiet.periods)
        .map(|(a, b)| a.len() - b.len())
        .sum();
    println!(
        "link-flood on {board}: {} malformed frames ({junk_bytes} bytes, {:.0} per period, line \
         rate {JUNK_BYTES_PER_PERIOD}) all dropped and counted; {} requests accepted in both runs; \
         tick records identical; control period (handle, tick, telemetry) the same in all \
         {PERIODS} periods, worst {} instructions",
        flood.junk,
        junk_bytes as f64 / PERIODS as f64,
        flood.valid,
        max.saturating_sub(overhead)
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndo_smc_protocol::link::{Incoming, Receiver};

    /// Runs a schedule through the host build of the board's receiver.
    fn receive(s: &Schedule) -> (u32, u32, u32) {
        let mut r = Receiver::new();
        let mut requests = 0;
        for byte in s.periods.iter().flatten() {
            if let Some(Incoming::Request { .. }) = r.push(*byte) {
                requests += 1;
            }
        }
        let c = r.counters();
        assert_eq!(c.accepted, requests);
        (c.accepted, c.dropped, c.refused)
    }

    #[test]
    fn the_schedules_produce_the_expected_counters_on_the_host_receiver() {
        let quiet = build(false).unwrap();
        let flood = build(true).unwrap();
        assert_eq!(quiet.valid, flood.valid);
        assert_eq!(receive(&quiet), (quiet.valid, 0, 0));
        assert_eq!(receive(&flood), (flood.valid, flood.junk, 0));
        assert!(flood.junk > PERIODS as u32);
    }

    #[test]
    fn the_flood_is_at_least_the_line_rate_in_every_period() {
        let quiet = build(false).unwrap();
        let flood = build(true).unwrap();
        for (f, q) in flood.periods.iter().zip(&quiet.periods) {
            assert!(f.len() - q.len() >= JUNK_BYTES_PER_PERIOD);
            assert!(f.starts_with(q));
        }
    }

    #[test]
    fn a_changed_count_is_found() {
        assert_eq!(first_count_difference(&[1, 2, 3], &[1, 2, 3]), None);
        assert_eq!(first_count_difference(&[1, 2, 3], &[1, 2, 4]), Some(2));
    }
}
