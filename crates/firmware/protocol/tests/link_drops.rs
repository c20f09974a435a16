//! Why the board's reader drops a host frame, and that it recovers: corruption,
//! truncation, oversize, line errors, empty frames, the checksum itself.

// Tests index and unwrap freely: a panic is a test failure.
#![allow(clippy::indexing_slicing, clippy::unwrap_used)]

use ndo_smc_protocol::CRC;
use ndo_smc_protocol::link::{
    HostFrame, HostMessage, HostReader, Incoming, LinkError, Receiver, Request, encode_host,
};

fn reference(seq: u32, w_ref: [f32; 2]) -> HostMessage {
    HostMessage {
        session: 0x5EED,
        seq,
        request: Request::Reference {
            w_ref,
            w_ref_dot: [0.0, 0.0],
        },
    }
}

fn feed(reader: &mut HostReader, bytes: &[u8]) -> Vec<Result<HostMessage, LinkError>> {
    bytes.iter().filter_map(|&b| reader.push(b)).collect()
}

/// The largest host frame without its delimiter \[bytes\].
fn max_encoded() -> usize {
    HostFrame::new().capacity() - 1
}

#[test]
fn crc_is_crc32_iso_hdlc() {
    // The catalogue's check value (the CRC of "123456789"), as Python's zlib.crc32 gives.
    assert_eq!(CRC.checksum(b"123456789"), 0xCBF4_3926);
}

#[test]
fn every_corrupted_byte_is_dropped_and_the_next_frame_still_decodes() {
    let good = encode_host(&reference(9, [3.25, -7.5])).unwrap();
    let next = reference(10, [1.0, 1.0]);
    let next_frame = encode_host(&next).unwrap();
    let body = good.len() - 1; // the delimiter is not corrupted: that is truncation
    for i in 0..body {
        for value in 0..=u8::MAX {
            if value == good[i] {
                continue;
            }
            let mut bad = good.to_vec();
            bad[i] = value;
            let mut reader = HostReader::new();
            let results = feed(&mut reader, &bad);
            assert!(
                results.iter().all(Result::is_err),
                "byte {i} = {value:#04x} was accepted: {results:?}"
            );
            // A zero at index 0 only adds an empty frame; everything else drops ≥ 1 frame.
            assert!(!results.is_empty() || (i == 0 && value == 0));
            // The reader resynchronises on the next delimiter.
            assert_eq!(feed(&mut reader, &next_frame), vec![Ok(next.clone())]);
        }
    }
}

#[test]
fn every_truncation_is_dropped() {
    let good = encode_host(&reference(4, [2.0, 2.5])).unwrap();
    for cut in 1..good.len() - 1 {
        let mut short = good[..cut].to_vec();
        short.push(0);
        let results = feed(&mut HostReader::new(), &short);
        assert_eq!(results.len(), 1, "cut at {cut}");
        assert!(results[0].is_err(), "cut at {cut} accepted");
    }
    // Five bytes decode, but hold only a version byte and a CRC.
    assert_eq!(
        feed(&mut HostReader::new(), &[0x06, 5, 1, 2, 3, 4, 0]),
        vec![Err(LinkError::Truncated)]
    );
}

#[test]
fn oversize_frames_are_dropped_whole_and_the_reader_recovers() {
    let mut reader = HostReader::new();
    // Exactly the largest frame's bytes fit (and fail the COBS or CRC check instead).
    let fits = vec![0x01u8; max_encoded()];
    let r = feed(&mut reader, &[&fits[..], &[0]].concat());
    assert_eq!(r.len(), 1);
    assert_ne!(r[0], Err(LinkError::Oversize));
    // One more byte is oversize, and so is a long stream without a delimiter.
    for len in [max_encoded() + 1, 1000] {
        let long = vec![0x55u8; len];
        assert_eq!(
            feed(&mut reader, &[&long[..], &[0]].concat()),
            vec![Err(LinkError::Oversize)]
        );
    }
    // A valid frame glued to garbage that overflowed is still oversize: the frame
    // boundary is the delimiter, and the garbage had none.
    let m = reference(1, [1.0, 2.0]);
    let good = encode_host(&m).unwrap();
    let glued = [&vec![0x55u8; max_encoded()][..], &good[..]].concat();
    assert_eq!(feed(&mut reader, &glued), vec![Err(LinkError::Oversize)]);
    assert_eq!(feed(&mut reader, &good), vec![Ok(m)]);
}

#[test]
fn empty_frames_count_nothing() {
    let mut rx = Receiver::new();
    assert!([0u8; 10].iter().all(|&b| rx.push(b).is_none()));
    let identify = HostMessage {
        session: 1,
        seq: 1,
        request: Request::Identify,
    };
    let frame = encode_host(&identify).unwrap();
    let mut bytes = vec![0u8, 0];
    bytes.extend_from_slice(&frame);
    bytes.extend_from_slice(&[0, 0, 0]);
    let got: Vec<_> = bytes.iter().filter_map(|&b| rx.push(b)).collect();
    assert_eq!(got.len(), 1);
    let c = rx.counters();
    assert_eq!((c.accepted, c.dropped, c.refused), (1, 0, 0));
}

#[test]
fn a_line_error_drops_the_frame_it_hit_and_only_that_one() {
    let (a, b) = (reference(1, [1.0, 1.0]), reference(2, [2.0, 2.0]));
    let (fa, fb) = (encode_host(&a).unwrap(), encode_host(&b).unwrap());
    let mut reader = HostReader::new();
    // The error arrives in the middle of frame a: a is dropped, whatever its bytes.
    let half = fa.len() / 2;
    let mut got = feed(&mut reader, &fa[..half]);
    reader.line_error();
    got.extend(feed(&mut reader, &fa[half..]));
    got.extend(feed(&mut reader, &fb));
    assert_eq!(got, vec![Err(LinkError::Line), Ok(b)]);
    // Between frames (after a delimiter, before any byte) it drops the next frame.
    reader.line_error();
    assert_eq!(feed(&mut reader, &fa), vec![Err(LinkError::Line)]);
    assert_eq!(feed(&mut reader, &fa), vec![Ok(a)]);
}

#[test]
fn dropped_frames_are_counted_by_the_receiver_and_never_reach_the_drive() {
    let mut rx = Receiver::new();
    let good = encode_host(&HostMessage {
        session: 3,
        seq: 1,
        request: Request::Identify,
    })
    .unwrap();
    let mut bad = good.to_vec();
    bad[2] ^= 0x40;
    let junk: Vec<u8> = [&bad[..], &[0x10, 0x01, 0x02, 0x00], &[0x07, 0]].concat();
    let got: Vec<_> = junk.iter().filter_map(|&b| rx.push(b)).collect();
    assert_eq!(got.len(), 3);
    assert!(
        got.iter().all(|i| matches!(i, Incoming::Dropped(_))),
        "{got:?}"
    );
    let c = rx.counters();
    assert_eq!((c.accepted, c.dropped, c.refused), (0, 3, 0));
}
