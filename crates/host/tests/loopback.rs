//! The host library against the firmware's own service, receiver and store, over an
//! in-process pipe (the simulated board of `ndo_smc_host::sim`, in real time).

// Tests unwrap and panic freely: a panic is a test failure.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)]

use std::thread;
use std::time::{Duration, Instant};

use ndo_smc_host::pipe::{PipeEnd, pair};
use ndo_smc_host::protocol::{
    DriveState, EncoderWire, FaultFlags, GainsWire, ParamGroup, Params, ParamsSource, Rejection,
    TelemetryWire,
};
use ndo_smc_host::sim::SimBoard;
use ndo_smc_host::{Client, ClientOptions, HostError};

fn start() -> (Client<PipeEnd>, thread::JoinHandle<()>) {
    let (host, mut board_end) = pair();
    let board = thread::spawn(move || {
        let mut board = SimBoard::new();
        board
            .serve(&mut board_end, 1.0, Some(Duration::from_secs(60)))
            .unwrap();
    });
    let options = ClientOptions {
        record: true,
        ..ClientOptions::default()
    };
    let (client, identity) = Client::connect(host, options).unwrap();
    assert_eq!(identity.board.as_str(), "simulated");
    assert_eq!(identity.control_hz, 1000);
    assert_eq!(identity.params, ParamsSource::DefaultsBlank);
    (client, board)
}

/// Sends `w` every 10 ms for `seconds`, returning the last telemetry.
fn drive(
    client: &mut Client<PipeEnd>,
    w: [f32; 2],
    seconds: f64,
) -> ndo_smc_host::protocol::Telemetry {
    let start = Instant::now();
    while start.elapsed().as_secs_f64() < seconds {
        client.write(w, [0.0, 0.0]).unwrap();
        thread::sleep(Duration::from_millis(10));
        client.read().unwrap();
    }
    client.next_telemetry(Duration::from_secs(1)).unwrap()
}

#[test]
fn parameters_drive_telemetry_and_link_loss_over_the_loopback() {
    let (mut client, board) = start();

    // Set and read back.
    let gains = GainsWire {
        lambda: 20.0,
        switching_gain: 10.0,
        boundary_layer: 0.2,
        law: ndo_smc_host::protocol::LawWire::BoundaryLayer,
    };
    client.set(Params::Gains(gains)).unwrap();
    assert_eq!(client.get(ParamGroup::Gains).unwrap(), Params::Gains(gains));

    // A bad value: rejected by name, nothing changed.
    let Params::Robot(mut robot) = client.get(ParamGroup::Robot).unwrap() else {
        panic!()
    };
    let good_robot = robot;
    robot.track_width = 0.0;
    match client.set(Params::Robot(robot)) {
        Err(HostError::Rejected {
            reason: Rejection::Invalid(r),
            ..
        }) => {
            assert!(r.contains("track_width"), "{r}");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(
        client.get(ParamGroup::Robot).unwrap(),
        Params::Robot(good_robot)
    );

    // Telemetry at 200 Hz: samples 5 ms apart on the board clock.
    client
        .set(Params::Telemetry(TelemetryWire { rate_hz: 200 }))
        .unwrap();
    let a = client.next_telemetry(Duration::from_secs(1)).unwrap();
    let b = client.next_telemetry(Duration::from_secs(1)).unwrap();
    assert_eq!(b.t_us.wrapping_sub(a.t_us), 5000);
    assert_eq!(a.state, DriveState::Disarmed);

    // Not armed: references are refused and counted on both sides.
    client.write([3.0, 3.0], [0.0, 0.0]).unwrap();
    thread::sleep(Duration::from_millis(50));
    client.read().unwrap();
    assert_eq!(client.counters().references_refused, 1);

    // A command timeout of 0.5 s: the simulated board runs in real time, and a loaded
    // test machine may stall this thread for longer than the default 100 ms.
    let Params::Safety(mut safety) = client.get(ParamGroup::Safety).unwrap() else {
        panic!()
    };
    safety.command_timeout_s = 0.5;
    client.set(Params::Safety(safety)).unwrap();

    // Arm and drive: the wheels follow.
    client.arm().unwrap();
    let t = drive(&mut client, [5.0, 4.0], 1.0);
    assert_eq!(t.state, DriveState::Running);
    assert!(
        (t.w[0] - 5.0).abs() < 0.3 && (t.w[1] - 4.0).abs() < 0.3,
        "{:?}",
        t.w
    );
    assert_eq!(t.w_ref, [5.0, 4.0]);
    assert!(t.command_age_ms <= 200, "{}", t.command_age_ms);

    // Silence: the timeout (0.5 s, set above), 5 rad/s at 20 rad/s² (250 ms), then
    // stopped; timed on the board by the command age of the first stopped sample.
    let silent = Instant::now();
    client.take_telemetry();
    let stopped = loop {
        client.pump(Duration::from_millis(20)).unwrap();
        if let Some(t) = client
            .take_telemetry()
            .into_iter()
            .find(|t| t.state != DriveState::Running)
        {
            break t;
        }
        assert!(silent.elapsed() < Duration::from_secs(5), "never stopped");
    };
    assert_eq!(stopped.state, DriveState::LinkLost);
    assert!(
        (750..=775).contains(&stopped.command_age_ms),
        "{} ms",
        stopped.command_age_ms
    );
    // A late reference does not move it.
    let t = drive(&mut client, [5.0, 5.0], 0.2);
    assert_eq!(t.state, DriveState::LinkLost);
    assert_eq!(t.w_ref, [0.0, 0.0]);

    // A flood of junk and corrupted frames changes nothing.
    let before = client.next_telemetry(Duration::from_secs(1)).unwrap();
    let mut junk = Vec::new();
    let mut x: u32 = 0x1234_5678;
    for _ in 0..20_000 {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        junk.push(x.to_le_bytes()[0]);
    }
    ndo_smc_host::Transport::send(client.transport_mut(), &junk).unwrap();
    thread::sleep(Duration::from_millis(100));
    let after = client.next_telemetry(Duration::from_secs(1)).unwrap();
    assert!(
        after.link.dropped > before.link.dropped + 50,
        "{:?}",
        after.link
    );
    assert_eq!(after.link.accepted, before.link.accepted);
    assert_eq!(after.state, DriveState::LinkLost);
    assert_eq!(client.get(ParamGroup::Gains).unwrap(), Params::Gains(gains));

    // Save while stopped.
    assert_eq!(client.save().unwrap(), 1);

    // The host restarts: new session, sequence numbers from 1 again. It is not
    // silently ignored: identify opens the new session, and arming works.
    let transport = client.into_transport();
    let (mut client, identity) = Client::connect(transport, ClientOptions::default()).unwrap();
    assert_eq!(identity.protocol, ndo_smc_host::protocol::PROTOCOL_VERSION);
    client.arm().unwrap();
    let t = drive(&mut client, [2.0, 2.0], 0.3);
    assert_eq!(t.state, DriveState::Running);

    drop(client);
    board.join().unwrap();
}

#[test]
fn read_says_how_old_the_sample_is_and_whether_it_is_new() {
    let (mut client, _board) = start();
    // The simulated board streams at its default telemetry rate (50 Hz): wait for one.
    client.next_telemetry(Duration::from_secs(1)).unwrap();
    let first = client.read().unwrap().unwrap();
    assert!(first.sequence >= 1);
    assert!(first.age < Duration::from_millis(500), "{:?}", first.age);
    // Nothing taken in between two immediate reads: the same sample, no younger.
    let again = client.read().unwrap().unwrap();
    assert_eq!(again.sequence, first.sequence);
    assert_eq!(again.telemetry, first.telemetry);
    assert!(again.age >= first.age);
    // After 100 ms (five periods) newer samples have come, with later board stamps.
    thread::sleep(Duration::from_millis(100));
    let later = client.read().unwrap().unwrap();
    assert!(
        later.sequence > first.sequence,
        "{} {}",
        later.sequence,
        first.sequence
    );
    assert_ne!(later.telemetry.t_us, first.telemetry.t_us);
    assert!(later.age < Duration::from_millis(100), "{:?}", later.age);
}

/// `encoder` with its polarity confirmed: the flag cleared with the new invert, then set
/// (`ndo-smc-ctl set encoder.polarity_confirmed=true` after the invert).
fn confirm_by_hand(client: &mut Client<PipeEnd>, encoder: &mut EncoderWire) {
    encoder.polarity_confirmed = false;
    client.set(Params::Encoder(*encoder)).unwrap();
    encoder.polarity_confirmed = true;
    client.set(Params::Encoder(*encoder)).unwrap();
}

#[test]
fn a_wrongly_set_encoder_polarity_latches_a_fault_that_only_clear_removes() {
    let (mut client, _board) = start();
    let before = client.faults().unwrap();
    assert_eq!(before.first, None);
    assert_eq!(before.counts, [0; 8]);
    // The board told the right encoder is mirrored, which it is not: the loop closes the
    // wrong way, the wheel speeds up against its torque, and the direction check latches
    // (the runaway would never reach the over-speed limit: the motor's no-load speed on
    // the 24 V supply is 24 rad/s, the limit 40).
    let Params::Encoder(mut encoder) = client.get(ParamGroup::Encoder).unwrap() else {
        panic!()
    };
    encoder.invert[0] = !encoder.invert[0];
    client.set(Params::Encoder(encoder)).unwrap();
    // The change cleared the confirmation: closed loop is refused until commissioning ...
    assert!(matches!(
        client.arm(),
        Err(HostError::Rejected {
            reason: Rejection::WrongState(_),
            ..
        })
    ));
    // ... or a confirmation by hand, which is what this wrong wiring gets here.
    confirm_by_hand(&mut client, &mut encoder);
    client.arm().unwrap();
    let start = Instant::now();
    let t = loop {
        client.write([2.0, 2.0], [0.0, 0.0]).unwrap();
        thread::sleep(Duration::from_millis(10));
        if let Some(s) = client.read().unwrap()
            && s.telemetry.state == DriveState::Faulted
        {
            break s.telemetry;
        }
        assert!(start.elapsed() < Duration::from_secs(5), "no fault");
    };
    assert!(t.faults.has(FaultFlags::DIRECTION_RIGHT), "{:?}", t.faults);
    assert!(t.w[0].abs() < 10.0, "caught early: {:?}", t.w);
    let r = client.faults().unwrap();
    let first = r.first.unwrap();
    assert_eq!(first.flag, FaultFlags::DIRECTION_RIGHT);
    assert!(first.t_us <= t.t_us, "{} {}", first.t_us, t.t_us);
    assert_eq!(r.counts, [0, 0, 0, 0, 0, 0, 1, 0]);
    // Arming does not clear it.
    match client.arm() {
        Err(HostError::Rejected {
            reason: Rejection::WrongState(why),
            ..
        }) => assert!(why.contains("clear it first"), "{why}"),
        other => panic!("{other:?}"),
    }
    // Clear, fix the parameter, arm: it drives, and the register kept the count.
    client.clear_faults().unwrap();
    encoder.invert[0] = !encoder.invert[0];
    confirm_by_hand(&mut client, &mut encoder);
    client.arm().unwrap();
    let r = client.faults().unwrap();
    assert_eq!((r.first, r.counts[6]), (None, 1));
    assert!(!r.latched.has(FaultFlags::DIRECTION_RIGHT));
    client.disarm().unwrap();
}

#[test]
fn reboot_keeps_the_stored_parameters_and_factory_reset_erases_them() {
    let (mut client, _board) = start();
    let gains = GainsWire {
        lambda: 21.0,
        switching_gain: 10.0,
        boundary_layer: 0.2,
        law: ndo_smc_host::protocol::LawWire::BoundaryLayer,
    };
    client.set(Params::Gains(gains)).unwrap();
    assert_eq!(client.save().unwrap(), 1);
    // Refused while the drive runs.
    client.arm().unwrap();
    assert!(matches!(
        client.reboot(),
        Err(HostError::Rejected {
            reason: Rejection::WrongState(_),
            ..
        })
    ));
    client.disarm().unwrap();
    client.reboot().unwrap();
    // The restarted board no longer knows this session: identify again.
    let id = client.identify().unwrap();
    assert_eq!(id.params, ParamsSource::Stored { generation: 1 });
    assert_eq!(client.get(ParamGroup::Gains).unwrap(), Params::Gains(gains));
    assert_eq!(
        client.faults().unwrap().reset_cause,
        ndo_smc_host::protocol::ResetCause::Software
    );
    client.factory_reset().unwrap();
    let id = client.identify().unwrap();
    assert_eq!(id.params, ParamsSource::DefaultsBlank);
    assert_ne!(client.get(ParamGroup::Gains).unwrap(), Params::Gains(gains));
}

#[test]
fn a_corrupted_frame_is_answered_with_one_nack_and_the_link_goes_on() {
    use ndo_smc_host::Transport;
    use ndo_smc_host::protocol::{HostMessage, Request, encode_host};
    let (mut client, _board) = start();
    let frame = encode_host(&HostMessage {
        session: client.session(),
        seq: 1000,
        request: Request::Disarm,
    })
    .unwrap();
    let mut bad = vec![0u8];
    bad.extend_from_slice(&frame);
    bad[3] ^= 0x10; // one bit flipped inside the frame: its CRC fails
    // Two corrupted frames in a row, then noise: one NACK for the run.
    client.transport_mut().send(&bad).unwrap();
    client.transport_mut().send(&bad).unwrap();
    client.transport_mut().send(&[0x55; 300]).unwrap();
    client.transport_mut().send(&[0]).unwrap();
    thread::sleep(Duration::from_millis(100));
    client.read().unwrap();
    assert_eq!(client.counters().nacks, 1);
    // A good request in between re-arms the NACK.
    assert!(client.get(ParamGroup::Gains).is_ok());
    client.transport_mut().send(&bad).unwrap();
    thread::sleep(Duration::from_millis(100));
    client.read().unwrap();
    assert_eq!(client.counters().nacks, 2);
}
