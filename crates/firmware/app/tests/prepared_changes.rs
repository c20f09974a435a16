//! A `SetParams` built off the control task (`Deferred::Apply` → the idle task's
//! `Built::new` → `swap_prepared` → `Service::adopt_prepared`): answered only once the
//! build is back and swapped in, one change pending at a time, an invalid candidate
//! refused with nothing changed, saves and restarts held behind a pending change, and
//! `Service::apply_now` (the simulated boards') giving the answers the two halves give.

// Tests index, unwrap and panic freely: a panic is a test failure.
#![allow(clippy::indexing_slicing, clippy::unwrap_used, clippy::panic)]

mod common;

use common::link::{INFO, LinkBoard};
use ndo_smc_app::link::{Answer, Deferred, Prepared, group_of};
use ndo_smc_protocol::link::{
    Ack, BoardMessage, ParamGroup, Params, Rejection, Request, TelemetryWire,
};

fn set_gain(b: &LinkBoard, k: f32) -> Request {
    let Params::Gains(mut gains) = group_of(b.s.settings(), ParamGroup::Gains) else {
        panic!()
    };
    gains.switching_gain = k;
    Request::SetParams(Params::Gains(gains))
}

fn bad_mass(b: &LinkBoard) -> Request {
    let Params::Robot(mut robot) = group_of(b.s.settings(), ParamGroup::Robot) else {
        panic!()
    };
    robot.mass = -1.0;
    Request::SetParams(Params::Robot(robot))
}

fn done(seq: u32) -> (u32, BoardMessage) {
    (
        seq,
        BoardMessage::Ack {
            seq,
            ack: Ack::Done,
        },
    )
}

#[test]
fn a_change_is_answered_only_after_its_build_comes_back_and_a_period_swaps_it_in() {
    let mut b = LinkBoard::new();
    let before = *b.s.settings();
    b.queue(1, set_gain(&b, 4.5));
    let (swapped, p) = b.period();
    assert!(!swapped);
    assert_eq!(p.set_params, 1);
    assert!(b.s.applying());
    assert_eq!(
        *b.s.settings(),
        before,
        "not adopted in the period that took it"
    );
    // The idle task has not run yet: the following periods tick on the old settings
    // and answer nothing.
    for _ in 0..3 {
        let (swapped, _) = b.period();
        assert!(!swapped);
    }
    assert_eq!(*b.s.settings(), before);
    let sent = b.idle();
    assert!(sent.answers.is_empty(), "{:?}", sent.answers);
    assert_eq!(sent.built, [1]);
    assert_eq!(*b.s.settings(), before, "built, not yet swapped in");
    let (swapped, _) = b.period();
    assert!(swapped);
    assert!(!b.s.applying());
    assert_eq!(b.s.settings().params.gains.switching_gain, 4.5);
    assert_eq!(b.idle().answers, [done(1)]);
}

#[test]
fn a_second_change_waits_at_the_head_while_commands_behind_the_first_are_served() {
    let mut b = LinkBoard::new();
    b.queue(1, set_gain(&b, 2.0));
    b.queue(2, Request::ReadFaults);
    b.queue(3, set_gain(&b, 3.0));
    b.queue(4, Request::ReadFaults);
    let (_, p) = b.period();
    assert_eq!(
        (p.requests, p.set_params),
        (2, 1),
        "ReadFaults served meanwhile"
    );
    let sent = b.idle();
    assert_eq!(sent.answers.iter().map(|a| a.0).collect::<Vec<_>>(), [2]);
    assert_eq!(sent.built, [1]);
    // The second change, its candidate made from the adopted first, hands out only
    // after the swap; the slot never holds two (the idle emulation asserts it).
    let (swapped, p) = b.period();
    assert!(swapped);
    assert_eq!((p.requests, p.set_params), (2, 1));
    let sent = b.idle();
    assert_eq!(sent.answers[0], done(1));
    assert_eq!(sent.answers[1].0, 4);
    assert_eq!(sent.built, [3]);
    let (swapped, _) = b.period();
    assert!(swapped);
    assert_eq!(b.idle().answers, [done(3)]);
    assert_eq!(b.s.settings().params.gains.switching_gain, 3.0);
}

#[test]
fn an_invalid_candidate_is_refused_after_its_build_with_nothing_changed() {
    let mut b = LinkBoard::new();
    let before = *b.s.settings();
    b.queue(1, bad_mass(&b));
    b.queue(2, Request::GetParams(ParamGroup::Robot));
    b.period();
    assert!(b.idle().answers.is_empty());
    let (swapped, _) = b.period();
    assert!(swapped);
    assert!(!b.s.applying());
    let sent = b.idle();
    match &sent.answers[0] {
        (
            1,
            BoardMessage::Rejected {
                reason: Rejection::Invalid(r),
                ..
            },
        ) => assert!(r.contains("mass"), "{r}"),
        other => panic!("{other:?}"),
    }
    assert_eq!(
        sent.answers[1].0, 2,
        "the GetParams behind it answered next"
    );
    assert_eq!(*b.s.settings(), before);
}

#[test]
fn a_built_change_waits_for_room_for_its_answer() {
    let mut b = LinkBoard::new();
    b.queue(1, set_gain(&b, 2.5));
    b.period();
    assert_eq!(b.idle().built, [1]);
    // The transmitter falls behind: only the telemetry's slot is free.
    for seq in 100..106 {
        b.outgoing
            .enqueue(ndo_smc_app::link::Outgoing::Message(BoardMessage::Ack {
                seq,
                ack: Ack::Done,
            }))
            .unwrap();
    }
    let (swapped, _) = b.period();
    assert!(
        !swapped,
        "no room for the answer: the change stays in its slot"
    );
    assert!(b.s.applying());
    let sent = b.idle();
    assert_eq!(
        sent.answers.len(),
        6,
        "the queued answers, and nothing lost"
    );
    let (swapped, _) = b.period();
    assert!(swapped);
    assert_eq!(b.idle().answers, [done(1)]);
}

#[test]
fn a_save_or_restart_behind_a_pending_change_waits_for_it_and_sees_it() {
    let mut b = LinkBoard::new();
    b.queue(1, set_gain(&b, 5.0));
    b.queue(2, Request::SaveParams);
    let (_, p) = b.period();
    assert_eq!(p.requests, 1, "the save waits behind the change");
    let sent = b.idle();
    assert!(sent.saves.is_empty());
    b.period();
    let sent = b.idle();
    assert_eq!(sent.answers, [done(1)]);
    assert_eq!(sent.saves.len(), 1);
    assert_eq!(sent.saves[0].0, 2);
    assert_eq!(
        sent.saves[0].1.params.gains.switching_gain, 5.0,
        "saves the change"
    );
    b.s.save_finished(Ok(1));

    b.queue(3, set_gain(&b, 6.0));
    b.queue(4, Request::Reboot);
    b.period();
    assert!(
        b.idle().restarts.is_empty(),
        "the reboot waits behind the change"
    );
    b.period();
    let sent = b.idle();
    assert_eq!(sent.answers, [done(3)]);
    assert_eq!(sent.restarts, [4]);
}

#[test]
fn a_service_called_without_the_rule_refuses_a_second_change_and_a_save_while_one_is_pending() {
    let mut b = LinkBoard::new();
    let first = set_gain(&b, 2.0);
    let Answer::Defer(Deferred::Apply { seq, candidate }) = b.s.handle(1, first) else {
        panic!()
    };
    assert!(b.s.holds(&Request::SaveParams));
    assert!(!b.s.holds(&Request::Arm));
    for (n, request) in [
        (2, set_gain(&b, 3.0)),
        (3, Request::SaveParams),
        (4, Request::FactoryReset),
    ] {
        match b.s.handle(n, request) {
            Answer::Reply(BoardMessage::Rejected {
                reason: Rejection::WrongState(r),
                ..
            }) => assert!(r.contains("parameter change"), "{n}: {r}"),
            other => panic!("{n}: {other:?}"),
        }
    }
    assert_eq!(b.s.apply_now(seq, &candidate), done(1).1);
    assert!(!b.s.holds(&Request::SaveParams));
}

#[test]
fn apply_now_answers_as_the_build_and_the_swap_do() {
    let requests = |b: &LinkBoard| {
        [
            set_gain(b, 3.5),
            bad_mass(b),
            Request::SetParams(Params::Telemetry(TelemetryWire { rate_hz: 300 })),
            Request::SetParams(Params::Telemetry(TelemetryWire { rate_hz: 100 })),
        ]
    };
    let mut now = LinkBoard::new();
    let mut split = LinkBoard::new();
    for (i, (a, b)) in requests(&now).into_iter().zip(requests(&split)).enumerate() {
        let seq = u32::try_from(i).unwrap() + 1;
        let (
            Answer::Defer(Deferred::Apply { candidate: ca, .. }),
            Answer::Defer(Deferred::Apply { candidate: cb, .. }),
        ) = (now.s.handle(seq, a), split.s.handle(seq, b))
        else {
            panic!()
        };
        assert_eq!(ca, cb);
        let by_now = now.s.apply_now(seq, &ca);
        let by_split = split
            .s
            .adopt_prepared(seq, Prepared::build(&cb, INFO.control_hz));
        assert_eq!(by_now, by_split, "request {seq}");
        assert_eq!(now.s.settings(), split.s.settings(), "request {seq}");
    }
    assert_eq!(now.s.settings().telemetry_hz, 100);
    assert_eq!(now.s.settings().params.gains.switching_gain, 3.5);
}
