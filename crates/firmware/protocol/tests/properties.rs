//! Property tests: round trips of arbitrary messages, and no panic or false
//! acceptance on arbitrary bytes.

// Tests index and unwrap freely: a panic is a test failure.
#![allow(clippy::indexing_slicing, clippy::unwrap_used)]

use ndo_smc_protocol::{Command, Decoder, Message, encode};
use proptest::prelude::*;

fn finite() -> impl Strategy<Value = f32> {
    any::<f32>().prop_filter("finite", |x| x.is_finite())
}

fn message() -> impl Strategy<Value = Message> {
    let command = prop_oneof![
        ([finite(), finite()], [finite(), finite()])
            .prop_map(|(w_ref, w_ref_dot)| Command::Reference { w_ref, w_ref_dot }),
        Just(Command::Arm),
        Just(Command::Disarm),
    ];
    (any::<u32>(), command).prop_map(|(seq, command)| Message { seq, command })
}

proptest! {
    #[test]
    fn any_finite_message_round_trips_bit_for_bit(m in message()) {
        let frame = encode(&m).unwrap();
        prop_assert_eq!(frame.iter().filter(|&&b| b == 0).count(), 1);
        prop_assert_eq!(frame.last(), Some(&0));
        let mut decoder = Decoder::new();
        let got: Vec<_> = frame.iter().filter_map(|&b| decoder.push(b)).collect();
        prop_assert_eq!(got.len(), 1);
        let got = got[0].unwrap();
        prop_assert_eq!(got.seq, m.seq);
        match (got.command, m.command) {
            (
                Command::Reference { w_ref: a, w_ref_dot: da },
                Command::Reference { w_ref: b, w_ref_dot: db },
            ) => {
                prop_assert_eq!(a.map(f32::to_bits), b.map(f32::to_bits));
                prop_assert_eq!(da.map(f32::to_bits), db.map(f32::to_bits));
            }
            (a, b) => prop_assert_eq!(a, b),
        }
    }

    /// Random bytes never panic the decoder and are never accepted: acceptance needs a
    /// matching CRC-32 (chance 2⁻³² per frame) and a valid message behind it.
    #[test]
    fn random_bytes_are_never_accepted(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        let mut decoder = Decoder::new();
        let results: Vec<_> = bytes.iter().filter_map(|&b| decoder.push(b)).collect();
        prop_assert!(results.iter().all(Result::is_err));
        prop_assert_eq!(decoder.stats().accepted, 0);
        prop_assert_eq!(decoder.stats().dropped() as usize, results.len());
    }

    /// The decoder decodes COBS with `cobs::decode` into a buffer of its own instead of
    /// `decode_in_place` (which keeps a panic branch): on every delimiter-free body the
    /// decoder can hold, both give the same bytes or both fail.
    #[test]
    fn streaming_cobs_decoding_agrees_with_in_place(
        body in proptest::collection::vec(1u8..=255, 1..=ndo_smc_protocol::MAX_ENCODED),
    ) {
        let mut in_place = body.clone();
        let a = cobs::decode_in_place(&mut in_place).map(|n| in_place[..n].to_vec());
        let mut out = [0u8; ndo_smc_protocol::MAX_ENCODED];
        let b = cobs::decode(&body, &mut out).map(|n| out[..n].to_vec());
        prop_assert_eq!(a.is_ok(), b.is_ok(), "{:?} vs {:?}", a, b);
        if let (Ok(a), Ok(b)) = (a, b) {
            prop_assert_eq!(a, b);
        }
    }

    /// A valid frame after arbitrary noise and one delimiter is always decoded.
    #[test]
    fn decoder_resynchronises_after_noise(
        noise in proptest::collection::vec(any::<u8>(), 0..200),
        m in message(),
    ) {
        let mut decoder = Decoder::new();
        for &b in &noise {
            let _ = decoder.push(b);
        }
        let _ = decoder.push(0);
        let frame = encode(&Message { seq: m.seq, command: Command::Disarm }).unwrap();
        let got: Vec<_> = frame.iter().filter_map(|&b| decoder.push(b)).collect();
        // Noise can only have been accepted by a CRC collision; then `seq` may be stale.
        prop_assert_eq!(got.len(), 1);
        prop_assert!(got[0].is_ok() || decoder.stats().accepted > 0);
    }
}
