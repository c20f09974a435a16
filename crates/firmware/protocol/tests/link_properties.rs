//! Property tests of the two-way link: junk is never acted on, corruption is caught.

// Tests index and unwrap freely: a panic is a test failure.
#![allow(clippy::indexing_slicing, clippy::unwrap_used)]

use ndo_smc_protocol::link::{
    BoardMessage, BoardReader, DriveState, FaultFlags, HostFrame, HostMessage, Incoming,
    LinkCounters, Receiver, Request, Telemetry, encode_board, encode_host,
};
use proptest::prelude::*;

fn finite() -> impl Strategy<Value = f32> {
    any::<f32>().prop_filter("finite", |x| x.is_finite())
}

fn request() -> impl Strategy<Value = Request> {
    prop_oneof![
        ([finite(), finite()], [finite(), finite()])
            .prop_map(|(w_ref, w_ref_dot)| Request::Reference { w_ref, w_ref_dot }),
        Just(Request::Arm),
        Just(Request::Disarm),
        Just(Request::Brake),
        Just(Request::ClearFaults),
        Just(Request::SaveParams),
    ]
}

proptest! {
    #[test]
    fn random_bytes_never_reach_the_drive(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        let mut rx = Receiver::new();
        for b in bytes {
            if let Some(incoming) = rx.push(b) {
                prop_assert!(matches!(incoming, Incoming::Dropped(_)), "{incoming:?}");
            }
        }
    }

    /// Any one byte of a valid frame changed: dropped, or (if the change hit only the
    /// COBS structure in a way that still decodes) never a different request.
    #[test]
    fn one_corrupted_byte_is_never_a_different_request(
        session in any::<u32>(), seq in any::<u32>(), r in request(),
        at in any::<prop::sample::Index>(), flip in 1u8..=255,
    ) {
        let m = HostMessage { session, seq, request: Request::Identify };
        let mut rx = Receiver::new();
        let frame = encode_host(&m).unwrap();
        prop_assert_eq!(frame.iter().filter_map(|&b| rx.push(b)).count(), 1);
        let good = HostMessage { session, seq: seq.wrapping_add(1), request: r.clone() };
        let mut bytes = encode_host(&good).unwrap().to_vec();
        let i = at.index(bytes.len() - 1); // not the delimiter
        bytes[i] ^= flip;
        for incoming in bytes.iter().filter_map(|&b| rx.push(b)) {
            if let Incoming::Request { request, .. } = incoming {
                prop_assert_eq!(request, r.clone());
            }
        }
    }

    /// The reader decodes COBS with `cobs::decode` into a buffer of its own instead of
    /// `decode_in_place` (which keeps a panic branch): on every delimiter-free body a host
    /// frame can hold, both give the same bytes or both fail.
    #[test]
    fn streaming_cobs_decoding_agrees_with_in_place(
        body in proptest::collection::vec(1u8..=255, 1..HostFrame::new().capacity()),
    ) {
        let mut in_place = body.clone();
        let a = cobs::decode_in_place(&mut in_place).map(|n| in_place[..n].to_vec());
        let mut out = vec![0u8; HostFrame::new().capacity()];
        let b = cobs::decode(&body, &mut out).map(|n| out[..n].to_vec());
        prop_assert_eq!(a.is_ok(), b.is_ok(), "{:?} vs {:?}", a, b);
        if let (Ok(a), Ok(b)) = (a, b) {
            prop_assert_eq!(a, b);
        }
    }

    /// A valid frame after arbitrary noise and one delimiter is always read.
    #[test]
    fn the_receiver_resynchronises_after_noise(
        noise in proptest::collection::vec(any::<u8>(), 0..300),
        session in any::<u32>(), seq in any::<u32>(),
    ) {
        let mut rx = Receiver::new();
        for &b in &noise {
            let _ = rx.push(b);
        }
        let _ = rx.push(0);
        let frame = encode_host(&HostMessage { session, seq, request: Request::Identify }).unwrap();
        let got: Vec<_> = frame.iter().filter_map(|&b| rx.push(b)).collect();
        // `Identify` is accepted whatever came before (it opens the session).
        prop_assert_eq!(got, vec![Incoming::Request { seq, request: Request::Identify }]);
    }

    #[test]
    fn telemetry_round_trips_bit_for_bit(
        t_us in any::<u32>(), w in [finite(), finite()], counts in any::<[u16; 2]>(),
        faults in any::<u16>(), dropped in any::<u32>(),
    ) {
        let t = Telemetry {
            t_us, state: DriveState::Running, faults: FaultFlags(faults), w, counts,
            w_ref: w, torque: w, duty: w, d_hat: w, s: w, command_age_ms: 3,
            link: LinkCounters { dropped, ..LinkCounters::default() },
        };
        let frame = encode_board(&BoardMessage::Telemetry(t)).unwrap();
        let mut reader = BoardReader::new();
        let got: Vec<_> = frame.iter().filter_map(|&b| reader.push(b)).collect();
        prop_assert_eq!(got.len(), 1);
        match &got[0] {
            Ok(BoardMessage::Telemetry(back)) => {
                prop_assert_eq!(back.w.map(f32::to_bits), t.w.map(f32::to_bits));
                prop_assert_eq!(back.t_us, t.t_us);
                prop_assert_eq!(back.link, t.link);
            }
            other => prop_assert!(false, "{other:?}"),
        }
    }
}
