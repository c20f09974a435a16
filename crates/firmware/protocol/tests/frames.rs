//! Frame format, corruption, truncation, oversize and replay.
//!
//! Expected wire bytes were derived outside this crate: postcard's format by hand
//! (varint sequence number, variant index, little-endian `f32`), the CRC with
//! Python's `zlib.crc32`, COBS by hand and checked with a ten-line Python encoder.

// Tests index and unwrap freely: a panic is a test failure.
#![allow(clippy::indexing_slicing, clippy::unwrap_used)]

use ndo_smc_protocol::{
    CRC, Command, Decoder, EncodeError, FrameError, LinkStats, MAX_ENCODED, MAX_PAYLOAD, MAX_WIRE,
    Message, encode,
};

fn reference(seq: u32, w_ref: [f32; 2], w_ref_dot: [f32; 2]) -> Message {
    Message {
        seq,
        command: Command::Reference { w_ref, w_ref_dot },
    }
}

/// Feeds `bytes` and collects every result the decoder returns.
fn feed(decoder: &mut Decoder, bytes: &[u8]) -> Vec<Result<Message, FrameError>> {
    bytes.iter().filter_map(|&b| decoder.push(b)).collect()
}

/// postcard bytes + CRC-32 (little endian), COBS-encoded with the crate's own
/// dependency, and a delimiter: for frames `encode` refuses to build.
fn raw_frame(payload: &[u8]) -> Vec<u8> {
    let mut body = payload.to_vec();
    body.extend_from_slice(&CRC.checksum(payload).to_le_bytes());
    let mut out = vec![0u8; body.len() + 2];
    let n = cobs::encode(&body, &mut out);
    out.truncate(n);
    out.push(0);
    out
}

#[test]
fn crc_is_crc32_iso_hdlc() {
    // The catalogue check value of CRC-32/ISO-HDLC.
    assert_eq!(CRC.checksum(b"123456789"), 0xCBF4_3926);
}

#[test]
fn size_limits_match_the_worst_case_message() {
    // 5-byte varint + 1 variant byte + 16 float bytes; + 4 CRC; + 1 COBS overhead; + delimiter.
    assert_eq!(MAX_PAYLOAD, 22);
    assert_eq!(MAX_ENCODED, 27);
    assert_eq!(MAX_WIRE, 28);
    let worst = encode(&reference(u32::MAX, [1.0, 2.0], [3.0, 4.0])).unwrap();
    assert_eq!(worst.len(), MAX_WIRE);
}

#[test]
fn arm_frame_matches_the_hand_derived_bytes() {
    let frame = encode(&Message {
        seq: 1,
        command: Command::Arm,
    })
    .unwrap();
    // payload 01 01, CRC 0x2FC51328 → 28 13 C5 2F; no zero bytes, so one COBS group.
    assert_eq!(
        &frame[..],
        &[0x07, 0x01, 0x01, 0x28, 0x13, 0xC5, 0x2F, 0x00]
    );
}

#[test]
fn reference_frame_matches_the_hand_derived_bytes() {
    let frame = encode(&reference(300, [1.5, -2.0], [0.0, 0.25])).unwrap();
    // payload AC 02 | 00 | 00 00 C0 3F | 00 00 00 C0 | 00 00 00 00 | 00 00 80 3E, CRC 0x2366BA6E.
    let expected = [
        0x03, 0xAC, 0x02, 0x01, 0x01, 0x03, 0xC0, 0x3F, 0x01, 0x01, 0x02, 0xC0, 0x01, 0x01, 0x01,
        0x01, 0x01, 0x07, 0x80, 0x3E, 0x6E, 0xBA, 0x66, 0x23, 0x00,
    ];
    assert_eq!(&frame[..], &expected);
}

#[test]
fn round_trip_of_every_command() {
    let messages = [
        reference(0, [16.0, -16.0], [0.5, -0.5]),
        Message {
            seq: 1,
            command: Command::Arm,
        },
        Message {
            seq: 2,
            command: Command::Disarm,
        },
        reference(3, [f32::MAX, f32::MIN_POSITIVE], [-0.0, 1.0e-45]),
    ];
    let mut decoder = Decoder::new();
    for m in messages {
        let got = feed(&mut decoder, &encode(&m).unwrap());
        assert_eq!(got.len(), 1);
        let got = got[0].unwrap();
        assert_eq!(got, m);
        // PartialEq on f32 treats −0.0 == 0.0: compare the bits too.
        if let (Command::Reference { w_ref_dot: a, .. }, Command::Reference { w_ref_dot: b, .. }) =
            (got.command, m.command)
        {
            assert_eq!(a.map(f32::to_bits), b.map(f32::to_bits));
        }
    }
    assert_eq!(decoder.stats().accepted, 4);
    assert_eq!(decoder.stats().dropped(), 0);
    assert_eq!(decoder.last_seq(), Some(3));
}

#[test]
fn every_corrupted_byte_is_dropped_and_the_next_frame_still_decodes() {
    let good = encode(&reference(9, [3.25, -7.5], [0.125, 40.0])).unwrap();
    let next = encode(&reference(10, [1.0, 1.0], [0.0, 0.0])).unwrap();
    let body = good.len() - 1; // the delimiter is not corrupted: that is truncation
    let mut cases = 0;
    for i in 0..body {
        for value in 0..=u8::MAX {
            if value == good[i] {
                continue;
            }
            let mut bad = good.to_vec();
            bad[i] = value;
            let mut decoder = Decoder::new();
            let results = feed(&mut decoder, &bad);
            assert!(
                results.iter().all(Result::is_err),
                "byte {i} = {value:#04x} was accepted: {results:?}"
            );
            assert_eq!(decoder.stats().accepted, 0);
            assert_eq!(decoder.stats().dropped() as usize, results.len());
            // A zero at index 0 only adds an empty frame; everything else drops ≥ 1 frame.
            assert!(!results.is_empty() || (i == 0 && value == 0));
            // The decoder resynchronises on the next delimiter.
            assert_eq!(
                feed(&mut decoder, &next),
                vec![Ok(reference(10, [1.0, 1.0], [0.0, 0.0]))]
            );
            cases += 1;
        }
    }
    assert_eq!(cases, body * 255);
}

#[test]
fn every_truncation_is_dropped() {
    let good = encode(&reference(4, [2.0, 2.5], [0.0, -1.0])).unwrap();
    for cut in 1..good.len() - 1 {
        let mut short = good[..cut].to_vec();
        short.push(0);
        let mut decoder = Decoder::new();
        let results = feed(&mut decoder, &short);
        assert_eq!(results.len(), 1, "cut at {cut}");
        assert!(results[0].is_err(), "cut at {cut} accepted");
        assert_eq!(decoder.stats().dropped(), 1);
    }
    // Too short to hold a message and a CRC: four bytes decode, but are only a CRC.
    let mut decoder = Decoder::new();
    assert_eq!(
        feed(&mut decoder, &[0x05, 1, 2, 3, 4, 0]),
        vec![Err(FrameError::Truncated)]
    );
}

#[test]
fn oversize_frames_are_dropped_whole_and_the_decoder_recovers() {
    let mut decoder = Decoder::new();
    // Exactly MAX_ENCODED bytes fit (and fail the COBS or CRC check instead).
    let fits = [0x01u8; MAX_ENCODED];
    let r = feed(&mut decoder, &[&fits[..], &[0]].concat());
    assert_eq!(r.len(), 1);
    assert_ne!(r[0], Err(FrameError::Oversize));
    // One more byte is oversize, and so is a long stream without a delimiter.
    for len in [MAX_ENCODED + 1, 1000] {
        let long = vec![0x55u8; len];
        assert_eq!(
            feed(&mut decoder, &[&long[..], &[0]].concat()),
            vec![Err(FrameError::Oversize)]
        );
    }
    // A valid frame whose bytes arrive after garbage that overflowed is still oversize:
    // the frame boundary is the delimiter, and the garbage had none.
    let good = encode(&reference(1, [1.0, 2.0], [0.0, 0.0])).unwrap();
    let glued = [&vec![0x55u8; 40][..], &good[..]].concat();
    assert_eq!(feed(&mut decoder, &glued), vec![Err(FrameError::Oversize)]);
    // After the delimiter it decodes normally.
    assert_eq!(
        feed(&mut decoder, &good),
        vec![Ok(reference(1, [1.0, 2.0], [0.0, 0.0]))]
    );
    assert_eq!(decoder.stats().oversize, 3);
    assert_eq!(decoder.stats().accepted, 1);
}

#[test]
fn replayed_and_out_of_order_frames_are_dropped() {
    let mut decoder = Decoder::new();
    let frame = |seq| encode(&reference(seq, [1.0, 1.0], [0.0, 0.0])).unwrap();
    assert!(feed(&mut decoder, &frame(5))[0].is_ok());
    assert_eq!(
        feed(&mut decoder, &frame(5)),
        vec![Err(FrameError::Replayed { seq: 5, last: 5 })]
    );
    assert_eq!(
        feed(&mut decoder, &frame(4)),
        vec![Err(FrameError::Replayed { seq: 4, last: 5 })]
    );
    assert!(feed(&mut decoder, &frame(7))[0].is_ok()); // gaps are fine
    assert_eq!(
        feed(&mut decoder, &frame(6)),
        vec![Err(FrameError::Replayed { seq: 6, last: 7 })]
    );
    assert_eq!(decoder.stats().replayed, 3);
    assert_eq!(decoder.stats().accepted, 2);
    assert_eq!(decoder.last_seq(), Some(7));
}

#[test]
fn sequence_numbers_wrap_in_serial_arithmetic() {
    let frame = |seq| encode(&reference(seq, [0.0, 0.0], [0.0, 0.0])).unwrap();
    let mut decoder = Decoder::new();
    assert!(feed(&mut decoder, &frame(u32::MAX))[0].is_ok());
    assert!(
        feed(&mut decoder, &frame(0))[0].is_ok(),
        "wrap to 0 is newer"
    );
    assert!(
        feed(&mut decoder, &frame(u32::MAX))[0].is_err(),
        "and MAX is now older"
    );
    // 2³¹ − 1 ahead is the farthest that counts as newer; 2³¹ ahead does not.
    assert!(feed(&mut decoder, &frame(0x8000_0000))[0].is_err());
    assert!(feed(&mut decoder, &frame(0x7FFF_FFFF))[0].is_ok());
}

#[test]
fn non_finite_references_are_refused_by_the_encoder_and_dropped_by_the_decoder() {
    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        assert_eq!(
            encode(&reference(1, [bad, 0.0], [0.0, 0.0])),
            Err(EncodeError::NonFinite)
        );
        assert_eq!(
            encode(&reference(1, [0.0, 0.0], [0.0, bad])),
            Err(EncodeError::NonFinite)
        );
        // The same by hand: seq 1, variant 0, w_ref = [bad, 0], w_ref_dot = [0, 0].
        let mut payload = vec![0x01, 0x00];
        payload.extend_from_slice(&bad.to_le_bytes());
        payload.extend_from_slice(&[0; 12]);
        let mut decoder = Decoder::new();
        assert_eq!(
            feed(&mut decoder, &raw_frame(&payload)),
            vec![Err(FrameError::NonFinite)]
        );
        assert_eq!(decoder.stats().non_finite, 1);
        assert_eq!(
            decoder.last_seq(),
            None,
            "a dropped frame must not advance the sequence"
        );
    }
}

#[test]
fn valid_checksum_over_a_bad_payload_is_dropped() {
    let mut decoder = Decoder::new();
    // Unknown variant index 3.
    assert_eq!(
        feed(&mut decoder, &raw_frame(&[0x01, 0x03])),
        vec![Err(FrameError::Payload)]
    );
    // A valid `Arm` followed by a stray byte.
    assert_eq!(
        feed(&mut decoder, &raw_frame(&[0x01, 0x01, 0x00])),
        vec![Err(FrameError::Payload)]
    );
    // A reference cut short inside its floats.
    assert_eq!(
        feed(&mut decoder, &raw_frame(&[0x01, 0x00, 0x00, 0x00])),
        vec![Err(FrameError::Payload)]
    );
    assert_eq!(decoder.stats().payload, 3);
}

#[test]
fn empty_frames_count_nothing_and_stats_add_up() {
    let mut decoder = Decoder::new();
    assert!(feed(&mut decoder, &[0, 0, 0]).is_empty());
    assert_eq!(decoder.stats(), LinkStats::default());

    // [07 01 01 28 13 C5 2F 00]: one COBS group, so byte 4 is a CRC byte.
    let good = encode(&Message {
        seq: 1,
        command: Command::Arm,
    })
    .unwrap();
    let mut bad_crc = good.to_vec();
    bad_crc[4] ^= 0x10;
    feed(&mut decoder, &bad_crc);
    feed(&mut decoder, &good);
    feed(&mut decoder, &good);
    feed(&mut decoder, &[0x7F; 40]);
    feed(&mut decoder, &[0]);
    let s = decoder.stats();
    assert_eq!(
        s,
        LinkStats {
            accepted: 1,
            oversize: 1,
            checksum: 1,
            replayed: 1,
            ..LinkStats::default()
        }
    );
    assert_eq!(s.dropped(), 3);
}

#[test]
fn a_line_error_drops_the_frame_it_hit_and_only_that_one() {
    let good = encode(&Message {
        seq: 1,
        command: Command::Arm,
    })
    .unwrap();
    let mut decoder = Decoder::new();
    // Half a frame, an overrun reported by the UART, the rest: dropped even though
    // every byte that did arrive is intact (here the lost byte is not even missing).
    assert!(feed(&mut decoder, &good[..3]).is_empty());
    decoder.line_error();
    assert_eq!(feed(&mut decoder, &good[3..]), vec![Err(FrameError::Line)]);
    // An error between frames drops the (empty) frame it falls in, once.
    decoder.line_error();
    assert_eq!(feed(&mut decoder, &[0]), vec![Err(FrameError::Line)]);
    let next = encode(&Message {
        seq: 2,
        command: Command::Arm,
    })
    .unwrap();
    assert!(feed(&mut decoder, &next)[0].is_ok());
    assert_eq!(decoder.stats().line, 2);
    assert_eq!(decoder.stats().dropped(), 2);
}

#[test]
fn a_flood_of_mixed_frames_acts_only_on_the_fresh_valid_ones_in_order() {
    // 20 000 rounds, each: one fresh reference frame, then (pseudo-randomly) a replay of
    // it, a copy with one byte corrupted, a truncated copy, or a burst of line noise.
    let mut decoder = Decoder::new();
    let mut rng: u64 = 0x2545_F491_4F6C_DD1D;
    let mut next = || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        rng
    };
    let (mut sent_fresh, mut sent_bad) = (0u32, 0u32);
    let mut accepted = Vec::new();
    for seq in 1..=20_000u32 {
        let w = seq as f32 * 1e-3;
        let good = encode(&reference(seq, [w, -w], [0.0, 0.0])).unwrap();
        accepted.extend(feed(&mut decoder, &good).into_iter().filter_map(Result::ok));
        sent_fresh += 1;
        let bad: Vec<u8> = match next() % 4 {
            0 => good.to_vec(),
            1 => {
                let mut b = good.to_vec();
                let i = (next() as usize) % (b.len() - 1);
                // Never create a delimiter: the corrupted frame stays one frame.
                b[i] = if b[i] == 0x5A { 0xA5 } else { 0x5A };
                b
            }
            2 => {
                let mut b = good[..good.len() / 2].to_vec();
                b.push(0);
                b
            }
            _ => (0..(next() % 64))
                .map(|k| (k as u8) | 1)
                .chain([0])
                .collect(),
        };
        let results = feed(&mut decoder, &bad);
        sent_bad += results.len() as u32;
        assert!(
            results.iter().all(Result::is_err),
            "round {seq}: a bad frame was accepted: {results:?}"
        );
    }
    assert_eq!(accepted.len() as u32, sent_fresh);
    for (i, m) in accepted.iter().enumerate() {
        assert_eq!(m.seq, i as u32 + 1, "accepted out of order");
    }
    let s = decoder.stats();
    assert_eq!(s.accepted, sent_fresh);
    assert_eq!(s.dropped(), sent_bad, "{s:?}");
    assert!(
        s.replayed > 4_000 && s.checksum + s.cobs + s.payload > 4_000,
        "{s:?}"
    );
}
