//! The link service: requests answered, parameters validated and applied or rejected
//! with nothing changed, telemetry at its rate.

// Tests index, unwrap and panic freely: a panic is a test failure.
#![allow(clippy::indexing_slicing, clippy::unwrap_used, clippy::panic)]

mod common;

use common::Bench;
use common::link::{INFO, started};
use ndo_smc_app::Wheels;
use ndo_smc_app::link::{Answer, Deferred, Service, Settings, StoreError, group_of};
use ndo_smc_protocol::link::{
    Ack, BoardMessage, DriveState, FaultFlags, LinkCounters, ParamGroup, Params, ParamsSource,
    Rejection, Request, TelemetryWire,
};

/// `handle`, with a parameter change built and adopted at once (`Service::apply_now`, the
/// simulated board's path): the answer the board gives once the change is swapped in.
fn handle_now(s: &mut Service, seq: u32, request: Request) -> Answer {
    match s.handle(seq, request) {
        Answer::Defer(Deferred::Apply { seq, candidate }) => {
            Answer::Reply(s.apply_now(seq, &candidate))
        }
        other => other,
    }
}

fn reply(answer: Answer) -> BoardMessage {
    match answer {
        Answer::Reply(m) => m,
        other => panic!("{other:?}"),
    }
}

fn rejection(answer: Answer) -> Rejection {
    match reply(answer) {
        BoardMessage::Rejected { reason, .. } => reason,
        other => panic!("{other:?}"),
    }
}

#[test]
fn identify_reports_the_defaults_and_why() {
    let (mut s, _) = started();
    match reply(s.handle(1, Request::Identify)) {
        BoardMessage::Ack {
            seq: 1,
            ack: Ack::Identity(id),
        } => {
            assert_eq!(id.board.as_str(), "test-bench");
            assert_eq!(id.control_hz, 1000);
            assert_eq!(id.params, ParamsSource::DefaultsBlank);
            assert!(id.faults.has(FaultFlags::DEFAULT_PARAMS));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn after_a_save_identify_reports_the_stored_generation() {
    let (mut s, _) = started();
    s.save_finished(Ok(4));
    match reply(s.handle(1, Request::Identify)) {
        BoardMessage::Ack {
            ack: Ack::Identity(id),
            ..
        } => assert_eq!(id.params, ParamsSource::Stored { generation: 4 }),
        other => panic!("{other:?}"),
    }
}

#[test]
fn an_invalid_parameter_is_rejected_by_name_and_nothing_changes() {
    let (mut s, _) = started();
    let before = *s.settings();
    let Params::Robot(mut robot) = group_of(&before, ParamGroup::Robot) else {
        panic!()
    };
    robot.mass = -1.0;
    match rejection(handle_now(
        &mut s,
        2,
        Request::SetParams(Params::Robot(robot)),
    )) {
        Rejection::Invalid(r) => assert!(r.contains("mass"), "{r}"),
        other => panic!("{other:?}"),
    }
    assert_eq!(*s.settings(), before);
    // A telemetry rate that does not divide 1 kHz.
    let bad = Params::Telemetry(TelemetryWire { rate_hz: 300 });
    match rejection(handle_now(&mut s, 3, Request::SetParams(bad))) {
        Rejection::Invalid(r) => assert!(r.contains("rate_hz"), "{r}"),
        other => panic!("{other:?}"),
    }
    assert_eq!(*s.settings(), before);
}

/// The encoder group carries the estimator: a bad bandwidth is refused naming
/// `encoder.bandwidth` and changes nothing; a good one reads back.
#[test]
fn the_estimator_is_set_through_the_encoder_group() {
    use ndo_smc_protocol::link::EstimatorWire;
    let (mut s, _) = started();
    let before = *s.settings();
    let Params::Encoder(mut encoder) = group_of(&before, ParamGroup::Encoder) else {
        panic!()
    };
    assert_eq!(encoder.estimator, EstimatorWire::Observer);
    // The core's recommended bandwidth for the default resolution at 1 kHz.
    let recommended = ndo_smc::EstimatorParams::recommended(163_840, 1e-3).bandwidth;
    assert_eq!(
        (encoder.counts_per_rev, encoder.bandwidth),
        (163_840, recommended)
    );
    encoder.bandwidth = -3.0;
    match rejection(handle_now(
        &mut s,
        2,
        Request::SetParams(Params::Encoder(encoder)),
    )) {
        Rejection::Invalid(r) => assert!(r.contains("encoder.bandwidth"), "{r}"),
        other => panic!("{other:?}"),
    }
    assert_eq!(*s.settings(), before);
    encoder.bandwidth = 60.0;
    encoder.estimator = EstimatorWire::Pll;
    encoder.counts_per_rev = 1440;
    let done = reply(handle_now(
        &mut s,
        3,
        Request::SetParams(Params::Encoder(encoder)),
    ));
    assert!(
        matches!(done, BoardMessage::Ack { ack: Ack::Done, .. }),
        "{done:?}"
    );
    assert_eq!(
        group_of(s.settings(), ParamGroup::Encoder),
        Params::Encoder(encoder)
    );
    assert_eq!(
        s.settings().params.encoder.estimator,
        ndo_smc::EstimatorKind::Pll
    );
}

#[test]
fn a_valid_parameter_is_applied_and_reads_back() {
    let (mut s, _) = started();
    let Params::Gains(mut gains) = group_of(s.settings(), ParamGroup::Gains) else {
        panic!()
    };
    gains.switching_gain = 7.5;
    let done = reply(handle_now(
        &mut s,
        4,
        Request::SetParams(Params::Gains(gains)),
    ));
    assert_eq!(
        done,
        BoardMessage::Ack {
            seq: 4,
            ack: Ack::Done
        }
    );
    assert_eq!(
        reply(s.handle(5, Request::GetParams(ParamGroup::Gains))),
        BoardMessage::Ack {
            seq: 5,
            ack: Ack::Params(Params::Gains(gains))
        }
    );
    assert_eq!(s.settings().params.gains.switching_gain, 7.5);
}

#[test]
fn telemetry_comes_at_the_set_rate_and_says_what_the_drive_does() {
    let (mut s, mut hw) = started();
    let rate = Params::Telemetry(TelemetryWire { rate_hz: 250 });
    assert!(matches!(
        reply(handle_now(&mut s, 1, Request::SetParams(rate))),
        BoardMessage::Ack { .. }
    ));
    assert!(matches!(
        reply(s.handle(2, Request::Arm)),
        BoardMessage::Ack { .. }
    ));
    let r = Request::Reference {
        w_ref: [2.0, 2.0],
        w_ref_dot: [0.0, 0.0],
    };
    assert_eq!(s.handle(3, r.clone()), Answer::Silent);
    let mut samples = vec![];
    for _ in 0..1000 {
        hw.advance(Wheels::new(1, -1), 1000);
        let record = s.tick(&mut hw);
        if let Some(t) = s.telemetry(&record, LinkCounters::default()) {
            samples.push(t);
        }
    }
    assert_eq!(samples.len(), 250);
    assert_eq!(samples[0].state, DriveState::Running);
    assert_eq!(samples[0].w_ref, [2.0, 2.0]);
    // No reference after the first: stopped after the timeout and the ramp.
    let last = samples.last().unwrap();
    assert_eq!(last.state, DriveState::LinkLost);
    assert!(last.faults.has(FaultFlags::LINK_LOST));
    assert!(last.command_age_ms > 900, "{}", last.command_age_ms);
    // A reference now is refused and answered, once: the next ones until one is taken
    // are refused silently (the line stays free; the telemetry says link_lost).
    let refused = |a: Answer| matches!(a, Answer::Reply(BoardMessage::Rejected { .. }));
    assert!(refused(s.handle(9, r.clone())));
    assert_eq!(s.handle(10, r.clone()), Answer::Silent);
    assert_eq!(s.handle(11, r.clone()), Answer::Silent);
    reply(s.handle(12, Request::Arm));
    assert_eq!(s.handle(13, r.clone()), Answer::Silent, "taken");
    reply(s.handle(14, Request::Disarm));
    assert!(refused(s.handle(15, r)));
}

#[test]
fn saving_is_refused_while_running_and_answered_after() {
    let (mut s, _) = started();
    reply(s.handle(1, Request::Arm));
    assert!(matches!(
        rejection(s.handle(2, Request::SaveParams)),
        Rejection::WrongState(_)
    ));
    reply(s.handle(3, Request::Disarm));
    match s.handle(4, Request::SaveParams) {
        Answer::Defer(Deferred::Save { seq: 4, settings }) => assert_eq!(settings, *s.settings()),
        other => panic!("{other:?}"),
    }
    assert_eq!(
        Service::saved(4, Ok(7)),
        BoardMessage::Ack {
            seq: 4,
            ack: Ack::Saved { generation: 7 }
        }
    );
    assert!(matches!(
        Service::saved(4, Err(StoreError::Flash)),
        BoardMessage::Rejected {
            reason: Rejection::Store(_),
            ..
        }
    ));
}

/// A save stalls the flash for seconds: while it runs nothing may start the drive or
/// another stall; once its result is in, arming works again. A save, a reboot or a
/// factory reset is refused while the loop drives the bridges, also when it only holds
/// zero after a link loss.
#[test]
fn nothing_arms_or_restarts_while_a_save_runs_and_nothing_stalls_a_driving_loop() {
    let (mut s, _) = started();
    assert!(matches!(
        s.handle(1, Request::SaveParams),
        Answer::Defer(Deferred::Save { .. })
    ));
    for (seq, r) in [
        (2, Request::Arm),
        (3, Request::SaveParams),
        (4, Request::Reboot),
    ] {
        match rejection(s.handle(seq, r)) {
            Rejection::WrongState(why) => assert!(why.contains("save"), "{why}"),
            other => panic!("{other:?}"),
        }
    }
    s.save_finished(Err(()));
    reply(s.handle(5, Request::Arm));
    for (seq, r) in [
        (6, Request::SaveParams),
        (7, Request::Reboot),
        (8, Request::FactoryReset),
    ] {
        match rejection(s.handle(seq, r)) {
            Rejection::WrongState(why) => assert!(why.contains("drive runs"), "{why}"),
            other => panic!("{other:?}"),
        }
    }
    reply(s.handle(9, Request::Disarm));
    match s.handle(10, Request::FactoryReset) {
        Answer::Defer(Deferred::Restart {
            ack: BoardMessage::Ack { seq: 10, .. },
            erase: true,
        }) => {}
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        s.handle(11, Request::Reboot),
        Answer::Defer(Deferred::Restart { erase: false, .. })
    ));
}

#[test]
fn stored_settings_the_builder_rejects_fall_back_to_the_defaults() {
    let hw = Bench::new();
    let mut bad = Settings::defaults(0.001);
    bad.params.motor.resistance = 0.0;
    let s = Service::start(
        Some((bad, 3)),
        false,
        &Settings::defaults(0.001),
        INFO,
        FaultFlags::default().with(FaultFlags::WATCHDOG_RESET),
        hw.counts,
        hw.now,
    )
    .unwrap();
    assert_eq!(s.source(), ParamsSource::DefaultsInvalid);
    assert_eq!(*s.settings(), Settings::defaults(0.001));
    let t = s.sample(
        &ndo_smc_app::TickRecord {
            command_timed_out: true,
            ..ndo_smc_app::TickRecord::at_rest(
                ndo_smc_app::Mode::Disarmed,
                1000,
                ndo_smc_app::DriveOutput::Brake,
            )
        },
        LinkCounters::default(),
    );
    assert!(t.faults.has(FaultFlags::WATCHDOG_RESET) && t.faults.has(FaultFlags::DEFAULT_PARAMS));
}

#[test]
fn a_new_observer_gain_while_running_does_not_bump_the_estimate() {
    let (mut s, mut hw) = started();
    reply(s.handle(1, Request::Arm));
    let r = Request::Reference {
        w_ref: [3.0, 3.0],
        w_ref_dot: [0.0, 0.0],
    };
    // The wheels creep at a constant speed far below the reference: the law pushes
    // and the observer builds up an estimate.
    for k in 0..300u32 {
        if k % 20 == 0 {
            s.handle(2 + k, r.clone());
        }
        hw.advance(Wheels::new(2, -2), 1000);
        s.tick(&mut hw);
    }
    let mut same = s.clone();
    let mut hw_same = Bench::new();
    (hw_same.counts, hw_same.now) = (hw.counts, hw.now);
    let Params::Observer(mut observer) = group_of(s.settings(), ParamGroup::Observer) else {
        panic!()
    };
    observer.gain = 80.0;
    let answer = reply(handle_now(
        &mut s,
        400,
        Request::SetParams(Params::Observer(observer)),
    ));
    assert_eq!(
        answer,
        BoardMessage::Ack {
            seq: 400,
            ack: Ack::Done
        }
    );
    hw.advance(Wheels::new(2, -2), 1000);
    hw_same.advance(Wheels::new(2, -2), 1000);
    let retuned = s.tick(&mut hw);
    let unchanged = same.tick(&mut hw_same);
    assert!(unchanged.d_hat.right.abs() > 0.1, "{:?}", unchanged.d_hat);
    let jump = (retuned.d_hat.right - unchanged.d_hat.right).abs();
    assert!(
        jump < 1e-4,
        "d_hat {:?} vs {:?}",
        retuned.d_hat,
        unchanged.d_hat
    );
    assert_eq!(retuned.mode, ndo_smc_app::Mode::Running);
}
