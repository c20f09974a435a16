//! Commissioning on the simulated board (the firmware's service on the plant's robot,
//! in real time), whose motors and encoders are wired independently of the parameters
//! the board holds (`sim::Wiring`): every wiring is found and fixed so that the loop
//! then tracks; a wheel that does not move and a fault during the test are reported
//! with the bridges left safe.

// Tests unwrap and panic freely: a panic is a test failure.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)]

use std::sync::atomic::AtomicBool;
use std::thread;
use std::time::{Duration, Instant};

use ndo_smc_app::Wheels;
use ndo_smc_host::commission::{CommissionError, Options, Relative, Wheel, commission};
use ndo_smc_host::pipe::{PipeEnd, pair};
use ndo_smc_host::protocol::{DriveState, ParamGroup, Params, Rejection};
use ndo_smc_host::sim::{SimBoard, Wiring};
use ndo_smc_host::{Client, ClientOptions, HostError};

/// A simulated board wired as `wiring`, its parameters unconfirmed (as a real board
/// starts), and a client on it.
fn start(wiring: Wiring) -> (Client<PipeEnd>, thread::JoinHandle<()>) {
    let (host, mut board_end) = pair();
    let board = thread::spawn(move || {
        let mut board = SimBoard::new();
        board.robot.rewire(wiring);
        board
            .serve(&mut board_end, 1.0, Some(Duration::from_secs(60)))
            .unwrap();
    });
    let (mut client, _) = Client::connect(host, ClientOptions::default()).unwrap();
    let Params::Encoder(mut e) = client.get(ParamGroup::Encoder).unwrap() else {
        panic!()
    };
    e.polarity_confirmed = false;
    client.set(Params::Encoder(e)).unwrap();
    (client, board)
}

fn quick() -> Options {
    Options {
        time_s: 0.8,
        ..Options::default()
    }
}

/// The board's parameters say right not mirrored, left mirrored (motor and encoder).
const DEFAULT: Wiring = Wiring {
    motor_invert: Wheels::new(false, true),
    encoder_invert: Wheels::new(false, true),
};

/// Tracks 2 rad/s on both wheels for 1 s; returns the last telemetry.
fn track(client: &mut Client<PipeEnd>) -> ndo_smc_host::protocol::Telemetry {
    client.arm().unwrap();
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(1) {
        client.write([2.0, 2.0], [0.0, 0.0]).unwrap();
        thread::sleep(Duration::from_millis(10));
        client.read().unwrap();
    }
    let t = client.next_telemetry(Duration::from_secs(1)).unwrap();
    client.disarm().unwrap();
    t
}

/// Commissions a robot whose right wheel is wired as `right` says and left as `left`
/// (`(motor swapped, encoder swapped)` against the parameters): each wheel's
/// `encoder.invert` is flipped where exactly one of its two is swapped, the polarity is
/// confirmed and saved, and the loop tracks.
fn commissions(right: (bool, bool), left: (bool, bool)) {
    let wiring = Wiring {
        motor_invert: Wheels::new(
            DEFAULT.motor_invert.right ^ right.0,
            DEFAULT.motor_invert.left ^ left.0,
        ),
        encoder_invert: Wheels::new(
            DEFAULT.encoder_invert.right ^ right.1,
            DEFAULT.encoder_invert.left ^ left.1,
        ),
    };
    let (mut client, _board) = start(wiring);
    // Unconfirmed: closed loop refused with the reason.
    match client.arm() {
        Err(HostError::Rejected {
            reason: Rejection::WrongState(r),
            ..
        }) => assert!(r.contains("polarity not confirmed"), "{r}"),
        other => panic!("{other:?}"),
    }
    let stop = AtomicBool::new(false);
    let outcome = commission(&mut client, &quick(), &stop, |_| {}).unwrap();
    let flip = [right.0 ^ right.1, left.0 ^ left.1];
    for r in &outcome.wheels {
        assert_eq!(r.flipped, flip[r.index], "{r:?}");
        // The fit is rough; the default robot's wheel sees about M_n[0][0] = 0.29 kg m²
        // with the other wheel braked, and b = 1 N m s/rad of back-EMF damping.
        assert!(r.fit.inertia > 0.1 && r.fit.inertia < 0.6, "{:?}", r.fit);
        assert!(r.fit.damping > 0.5 && r.fit.damping < 1.5, "{:?}", r.fit);
    }
    // The motors disagree where exactly one wheel's motor lead is swapped: then the left
    // wheel's motor and encoder are both flipped, so the robot drives straight.
    let opposite = right.0 ^ left.0;
    assert_eq!(
        outcome.relative,
        if opposite {
            Relative::Opposite
        } else {
            Relative::Agree
        }
    );
    let expected = [
        DEFAULT.encoder_invert.right ^ flip[0],
        DEFAULT.encoder_invert.left ^ flip[1] ^ opposite,
    ];
    assert_eq!(outcome.encoder_invert, expected);
    assert_eq!(
        outcome.motor_invert,
        [
            DEFAULT.motor_invert.right,
            DEFAULT.motor_invert.left ^ opposite
        ]
    );
    assert!(outcome.confirmed);
    assert!(outcome.saved.is_some());
    let Params::Encoder(e) = client.get(ParamGroup::Encoder).unwrap() else {
        panic!()
    };
    assert_eq!((e.invert, e.polarity_confirmed), (expected, true));

    let t = track(&mut client);
    assert_eq!(t.state, DriveState::Running, "{t:?}");
    assert_eq!(
        t.faults.0 & ndo_smc_host::protocol::LATCHING_MASK,
        0,
        "{t:?}"
    );
    for w in t.w {
        assert!((w - 2.0).abs() < 0.3, "{t:?}");
    }
}

#[test]
fn wired_as_the_parameters_say_nothing_is_flipped() {
    commissions((false, false), (true, true));
}

#[test]
fn a_swapped_motor_lead_is_fixed_in_the_encoder_s_sense() {
    commissions((true, false), (false, false));
}

#[test]
fn a_swapped_encoder_channel_is_flipped_back() {
    commissions((false, true), (true, false));
}

#[test]
fn both_swapped_on_one_wheel_and_one_on_the_other() {
    commissions((true, true), (false, true));
}

#[test]
fn a_wheel_that_does_not_move_is_reported_and_nothing_is_changed() {
    let (mut client, _board) = start(DEFAULT);
    let stop = AtomicBool::new(false);
    // 1 mN m: the wheel turns by far less than a hundredth of a revolution.
    let options = Options {
        torque: 0.001,
        wheels: Wheel::Right,
        ..quick()
    };
    match commission(&mut client, &options, &stop, |_| {}) {
        Err(e @ CommissionError::DidNotMove { side: "right", .. }) => {
            let text = e.to_string();
            assert!(
                text.starts_with("right wheel did not move: motor not connected, encoder not connected, or torque too low"),
                "{text}"
            );
        }
        other => panic!("{other:?}"),
    }
    let t = client.next_telemetry(Duration::from_secs(1)).unwrap();
    assert_eq!(t.state, DriveState::Disarmed);
    let Params::Encoder(e) = client.get(ParamGroup::Encoder).unwrap() else {
        panic!()
    };
    assert!(!e.polarity_confirmed);
}

#[test]
fn a_fault_during_the_test_stops_it_with_the_bridges_safe() {
    let (mut client, _board) = start(DEFAULT);
    // An over-speed limit of 0.2 rad/s: the wheel passes it within the test.
    let Params::Safety(mut s) = client.get(ParamGroup::Safety).unwrap() else {
        panic!()
    };
    s.reference_limit = 0.1;
    s.over_speed = 0.2;
    client.set(Params::Safety(s)).unwrap();
    let stop = AtomicBool::new(false);
    match commission(&mut client, &quick(), &stop, |_| {}) {
        Err(CommissionError::BoardStopped { side, faults, .. }) => {
            assert_eq!(side, "right");
            assert!(faults.contains("over_speed_right"), "{faults}");
        }
        other => panic!("{other:?}"),
    }
    let t = client.next_telemetry(Duration::from_secs(1)).unwrap();
    assert_eq!(t.state, DriveState::Faulted);
    assert_eq!(t.duty, [0.0, 0.0], "{t:?}");
}

#[test]
fn the_host_s_speed_limit_and_a_stop_request_end_the_test() {
    let (mut client, _board) = start(DEFAULT);
    let stop = AtomicBool::new(false);
    let options = Options {
        max_speed: 0.05,
        ..quick()
    };
    match commission(&mut client, &options, &stop, |_| {}) {
        Err(CommissionError::OverSpeed { side: "right", .. }) => {}
        other => panic!("{other:?}"),
    }
    let t = client.next_telemetry(Duration::from_secs(1)).unwrap();
    assert_eq!(t.state, DriveState::Disarmed);
    let stop = AtomicBool::new(true);
    assert!(matches!(
        commission(&mut client, &quick(), &stop, |_| {}),
        Err(CommissionError::Interrupted)
    ));
    // Options beyond the board's limits are refused by name before anything moves.
    let too_much = Options {
        torque: 5.0,
        ..quick()
    };
    match commission(&mut client, &too_much, &AtomicBool::new(false), |_| {}) {
        Err(e @ CommissionError::Option { .. }) => assert!(e.to_string().contains("--torque")),
        other => panic!("{other:?}"),
    }
}
