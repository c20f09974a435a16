//! The two-way link: sizes and the line budget, version, session rule, round trips.

// Tests index and unwrap freely: a panic is a test failure.
#![allow(clippy::indexing_slicing, clippy::unwrap_used, clippy::panic)]

use ndo_smc_protocol::link::{
    Ack, BOARD_PAYLOAD_MAX, BoardMessage, BoardReader, FaultFlags, HOST_PAYLOAD_MAX, HostMessage,
    HostReader, Identity, Incoming, LINK_BAUD, LawWire, LinkError, LinkLossWire, MAX_TELEMETRY_HZ,
    PROTOCOL_VERSION, Params, ParamsSource, Reason, Receiver, Rejection, Request, RobotWire,
    SafeOutputWire, SafetyWire, TELEMETRY_LINE_SHARE_MAX, TELEMETRY_WIRE_MAX, Telemetry,
    encode_board, encode_host, line_share,
};
use ndo_smc_protocol::{CRC, EncodeError};

fn host(session: u32, seq: u32, request: Request) -> HostMessage {
    HostMessage {
        session,
        seq,
        request,
    }
}

fn feed_host(receiver: &mut Receiver, bytes: &[u8]) -> Vec<Incoming> {
    bytes.iter().filter_map(|&b| receiver.push(b)).collect()
}

fn reason(text: &str) -> Reason {
    let mut r = Reason::new();
    r.push_str(text).unwrap();
    r
}

#[test]
fn telemetry_at_its_highest_rate_stays_within_its_line_share() {
    let frame = encode_board(&BoardMessage::Telemetry(Telemetry::longest())).unwrap();
    assert_eq!(frame.len(), TELEMETRY_WIRE_MAX);
    let share = line_share(MAX_TELEMETRY_HZ, frame.len(), LINK_BAUD);
    assert!(
        share <= TELEMETRY_LINE_SHARE_MAX,
        "{MAX_TELEMETRY_HZ} Hz × {} B = {share}",
        frame.len()
    );
}

#[test]
fn every_request_fits_the_host_frame_at_its_worst() {
    let safety = SafetyWire {
        command_timeout_s: f32::MAX,
        timeout_decel: f32::MAX,
        reference_limit: f32::MAX,
        reference_rate_limit: f32::MAX,
        over_speed: f32::MAX,
        stale_duty: f32::MAX,
        stale_time_s: f32::MAX,
        period_tolerance: f32::MAX,
        timing_fault_time_s: f32::MAX,
        safe_output: SafeOutputWire::Coast,
        link_loss: LinkLossWire::HoldZero,
    };
    let robot = RobotWire {
        mass: 1.0,
        yaw_inertia: 1.0,
        wheel_radius: 1.0,
        track_width: 1.0,
        wheel_inertia: 1.0,
        viscous_friction: 1.0,
        torque_min: [1.0; 2],
        torque_max: [1.0; 2],
    };
    for request in [
        Request::SetParams(Params::Safety(safety)),
        Request::SetParams(Params::Robot(robot)),
        Request::Reference {
            w_ref: [1.0; 2],
            w_ref_dot: [1.0; 2],
        },
    ] {
        let frame = encode_host(&host(u32::MAX, u32::MAX, request.clone())).unwrap();
        let body = postcard::to_allocvec(&host(u32::MAX, u32::MAX, request)).unwrap();
        assert!(body.len() <= HOST_PAYLOAD_MAX, "{} bytes", body.len());
        assert!(frame.len() < 80);
    }
}

#[test]
fn every_board_answer_fits_the_board_frame_at_its_worst() {
    let mut firmware = heapless::String::new();
    firmware.push_str("0123456789abcdef").unwrap();
    let mut board = heapless::String::new();
    board.push_str("0123456789abcdef01234567").unwrap();
    let long = "x".repeat(64);
    for message in [
        BoardMessage::Ack {
            seq: u32::MAX,
            ack: Ack::Identity(Identity {
                protocol: PROTOCOL_VERSION,
                firmware,
                board,
                control_hz: u32::MAX,
                telemetry_hz: u16::MAX,
                params: ParamsSource::Stored {
                    generation: u32::MAX,
                },
                faults: FaultFlags(u16::MAX),
            }),
        },
        BoardMessage::Rejected {
            seq: u32::MAX,
            reason: Rejection::Invalid(reason(&long)),
        },
        BoardMessage::Telemetry(Telemetry::longest()),
    ] {
        let body = postcard::to_allocvec(&message).unwrap();
        assert!(body.len() <= BOARD_PAYLOAD_MAX, "{} bytes", body.len());
        let frame = encode_board(&message).unwrap();
        let mut reader = BoardReader::new();
        let got: Vec<_> = frame.iter().filter_map(|&b| reader.push(b)).collect();
        assert_eq!(got, vec![Ok(message)]);
    }
}

#[test]
fn a_non_finite_reference_is_not_encoded() {
    let m = host(
        1,
        1,
        Request::Reference {
            w_ref: [f32::NAN, 0.0],
            w_ref_dot: [0.0; 2],
        },
    );
    assert_eq!(encode_host(&m), Err(EncodeError::NonFinite));
}

/// A frame with another version byte and a valid CRC: named, not misread.
#[test]
fn another_version_is_named() {
    let mut body = vec![PROTOCOL_VERSION + 1];
    body.extend(postcard::to_allocvec(&host(1, 1, Request::Identify)).unwrap());
    body.extend_from_slice(&CRC.checksum(&body).to_le_bytes());
    let mut wire = vec![0u8; body.len() + 2];
    let n = cobs::encode(&body, &mut wire);
    wire.truncate(n);
    wire.push(0);
    let mut reader = HostReader::new();
    let got: Vec<_> = wire.iter().filter_map(|&b| reader.push(b)).collect();
    assert_eq!(
        got,
        vec![Err(LinkError::Version {
            got: PROTOCOL_VERSION + 1
        })]
    );
    let text = LinkError::Version { got: 7 }.to_string();
    assert!(
        text.contains('7') && text.contains(&PROTOCOL_VERSION.to_string()),
        "{text}"
    );
}

#[test]
fn a_restarted_host_is_told_to_identify_and_then_accepted() {
    let mut rx = Receiver::new();
    let go = |s, q, r| encode_host(&host(s, q, r)).unwrap();
    // Old host: session 7, up to seq 1000.
    feed_host(&mut rx, &go(7, 999, Request::Identify));
    let got = feed_host(&mut rx, &go(7, 1000, Request::Arm));
    assert_eq!(
        got,
        vec![Incoming::Request {
            seq: 1000,
            request: Request::Arm
        }]
    );
    // A duplicate in the same session: refused, with the last accepted number.
    let got = feed_host(&mut rx, &go(7, 1000, Request::Disarm));
    assert_eq!(
        got,
        vec![Incoming::Refused {
            seq: 1000,
            reason: Rejection::Replayed { last: 1000 }
        }]
    );
    // The host restarts (session 8) and starts again at 1: refused and told why.
    let got = feed_host(&mut rx, &go(8, 1, Request::Disarm));
    assert_eq!(
        got,
        vec![Incoming::Refused {
            seq: 1,
            reason: Rejection::UnknownSession
        }]
    );
    // It identifies: accepted whatever the number, and the next ones follow.
    let got = feed_host(&mut rx, &go(8, 1, Request::Identify));
    assert_eq!(
        got,
        vec![Incoming::Request {
            seq: 1,
            request: Request::Identify
        }]
    );
    let got = feed_host(&mut rx, &go(8, 2, Request::Disarm));
    assert_eq!(
        got,
        vec![Incoming::Request {
            seq: 2,
            request: Request::Disarm
        }]
    );
    // The old session's frames no longer pass.
    let got = feed_host(&mut rx, &go(7, 2000, Request::Arm));
    assert_eq!(
        got,
        vec![Incoming::Refused {
            seq: 2000,
            reason: Rejection::UnknownSession
        }]
    );
    let c = rx.counters();
    assert_eq!((c.accepted, c.refused, c.dropped), (4, 3, 0));
}

#[test]
fn every_request_round_trips() {
    let requests = [
        Request::Identify,
        Request::Arm,
        Request::Disarm,
        Request::Brake,
        Request::ClearFaults,
        Request::SaveParams,
        Request::GetParams(ndo_smc_protocol::link::ParamGroup::Gains),
        Request::SetParams(Params::Gains(ndo_smc_protocol::link::GainsWire {
            lambda: 25.0,
            switching_gain: 12.0,
            boundary_layer: 0.1,
            law: LawWire::Sign,
        })),
    ];
    let mut rx = Receiver::new();
    for (i, request) in requests.into_iter().enumerate() {
        let seq = u32::try_from(i).unwrap();
        let got = feed_host(
            &mut rx,
            &encode_host(&host(5, seq, request.clone())).unwrap(),
        );
        assert_eq!(got, vec![Incoming::Request { seq, request }]);
    }
}
