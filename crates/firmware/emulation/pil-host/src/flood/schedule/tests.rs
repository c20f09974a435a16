#![allow(clippy::indexing_slicing)]
use super::*;
use ndo_smc_protocol::link::{Incoming, LinkError, Receiver};

/// Runs a schedule through the host build of the board's receiver and its queue rule
/// (at most [`QUEUE_CAPACITY`] requests between two control periods): the counts by
/// outcome, as the image's trailer lists them.
fn receive(s: &Schedule) -> (Expected, u32) {
    let mut rx = Receiver::new();
    let mut got = Expected::default();
    let mut refused = 0;
    for period in &s.periods {
        let mut queued = 0;
        for &b in period {
            match rx.push(b) {
                None => {}
                Some(Incoming::Request { request, .. }) => {
                    got.accepted += 1;
                    queued += 1;
                    got.queue_full += u32::from(queued > QUEUE_CAPACITY);
                    got.done += u32::from(matches!(request, Request::Arm | Request::Disarm));
                }
                Some(Incoming::Refused { .. }) => refused += 1,
                Some(Incoming::Dropped(e)) => {
                    got.junk += 1;
                    match e {
                        LinkError::Oversize => got.oversize += 1,
                        LinkError::Version { .. } => got.version += 1,
                        LinkError::NonFinite => got.non_finite += 1,
                        LinkError::Payload => got.payload += 1,
                        LinkError::Checksum => got.checksum += 1,
                        LinkError::Truncated => got.truncated += 1,
                        LinkError::Cobs => got.cobs += 1,
                        LinkError::Line => got.noise += 1_000_000,
                    }
                }
            }
        }
    }
    (got, refused)
}

#[test]
fn the_host_receiver_counts_what_the_schedules_promise() {
    for flood in [false, true] {
        let s = build(flood);
        let e = s.expected;
        let (got, refused) = receive(&s);
        assert_eq!(refused, 0);
        assert_eq!(
            (got.accepted, got.queue_full, got.done, got.junk),
            (e.accepted, e.queue_full, e.done, e.junk)
        );
        assert_eq!(
            (got.oversize, got.version, got.non_finite, got.payload),
            (e.oversize, e.version, e.non_finite, e.payload)
        );
        assert!(got.checksum >= e.checksum && got.truncated >= e.truncated);
        assert!(got.cobs >= e.cobs);
        // Noise lands in the lower-bound kinds only.
        let noise =
            (got.checksum - e.checksum) + (got.truncated - e.truncated) + (got.cobs - e.cobs);
        assert_eq!(noise, e.noise, "{got:?} vs {e:?}");
    }
    let e = build(false).expected;
    assert_eq!((e.queue_full, e.done, e.junk), (2, 3, 0));
}

#[test]
fn quiet_and_flood_carry_the_same_valid_frames_in_the_same_periods() {
    let (q, f) = (build(false), build(true));
    assert_eq!(q.periods.len(), PERIODS);
    assert_eq!(f.periods.len(), PERIODS);
    assert_eq!(q.expected.accepted, f.expected.accepted);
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
            b.len() >= JUNK_BYTES_PER_PERIOD || !valid_requests(p).is_empty() && !b.is_empty(),
            "period {p}"
        );
        assert!(b.len() <= MAX_PERIOD_BYTES, "period {p}: {} bytes", b.len());
    }
    assert!(
        f.periods[JUNK_BURST_PERIOD].len() >= MAX_PERIOD_BYTES - HostFrame::new().capacity() - 2
    );
    assert!(build(false).periods[COMMAND_BURST_PERIOD].len() <= MAX_PERIOD_BYTES);
    // Every kind of junk occurs many times.
    let e = f.expected;
    for n in [
        e.checksum,
        e.truncated,
        e.cobs,
        e.oversize,
        e.version,
        e.non_finite,
        e.payload,
        e.noise,
    ] {
        assert!(n > 100, "{e:?}");
    }
}

#[test]
fn the_checksum_junk_differs_from_a_valid_frame_in_one_data_byte() {
    assert_eq!(last_data_byte(&[0x03, 0x11, 0x22, 0x00]), Some(2));
    assert_eq!(last_data_byte(&[0x01, 0x00]), None);
    // The last byte before the delimiter of a host frame is a CRC byte: data, unless
    // it is a zero (then it is a code byte).
    let good = host_frame(
        300,
        Request::Reference {
            w_ref: [1.5, -2.0],
            w_ref_dot: [0.0, 0.25],
        },
    );
    let i = last_data_byte(&good).unwrap_or(0);
    assert!(i > good.len() / 2, "{i} of {}", good.len());
}

#[test]
fn varint_matches_postcard() {
    let mut v = Vec::new();
    varint(300, &mut v);
    assert_eq!(v, [0xAC, 0x02]);
    let mut small = Vec::new();
    varint(SESSION, &mut small);
    assert_eq!(small.len(), 1);
}
