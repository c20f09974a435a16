//! The control period's bounded-work rule (`link::control_period`): a `SetParams` handed
//! to the idle task and the requests that read the settings held until it is swapped in,
//! answers only into an outgoing queue with room, every request answered in order, the
//! tick every period.

// Tests index, unwrap and panic freely: a panic is a test failure.
#![allow(clippy::indexing_slicing, clippy::unwrap_used, clippy::panic)]

mod common;

use common::link::{DEPTH, LinkBoard, started};
use ndo_smc_app::link::{
    Deferred, Outgoing, SET_PARAMS_PER_PERIOD, Service, control_period, group_of,
};
use ndo_smc_protocol::link::{
    Ack, BoardMessage, Incoming, LinkCounters, ParamGroup, Params, Request,
};

use heapless::spsc::{Consumer, Queue};

/// A gains `SetParams` with switching gain `k` (valid for every k in 1..=7).
fn set_gain(s: &Service, k: f32) -> Request {
    let Params::Gains(mut gains) = group_of(s.settings(), ParamGroup::Gains) else {
        panic!()
    };
    gains.switching_gain = k;
    Request::SetParams(Params::Gains(gains))
}

/// The sequence numbers of the answers (not telemetry) in `out`, in order.
fn answers(out: &mut Consumer<'_, Outgoing, DEPTH>) -> Vec<(u32, BoardMessage)> {
    let mut v = Vec::new();
    while let Some(o) = out.dequeue() {
        match o {
            Outgoing::Message(BoardMessage::Telemetry(_) | BoardMessage::Nack(_)) => {}
            Outgoing::Message(m @ BoardMessage::Ack { seq, .. })
            | Outgoing::Message(m @ BoardMessage::Rejected { seq, .. }) => v.push((seq, m)),
            Outgoing::Defer(Deferred::Save { seq, .. }) => panic!("save {seq} not requested"),
            Outgoing::Defer(Deferred::Apply { seq, .. }) => panic!("change {seq} not requested"),
            Outgoing::Defer(Deferred::Restart { ack, .. }) => {
                panic!("restart not requested: {ack:?}")
            }
        }
    }
    v
}

#[test]
fn seven_queued_set_params_are_built_one_at_a_time_each_acked_in_order_with_a_tick_each() {
    let mut b = LinkBoard::new();
    let before = b.s.settings().params.gains.switching_gain;
    for seq in 1..=7u32 {
        #[allow(clippy::cast_precision_loss)] // seq ≤ 7
        let request = set_gain(&b.s, seq as f32);
        b.queue(seq, request);
    }
    assert!(b.requests.is_full(), "the request queue is full");
    let mut acked = Vec::new();
    // Period k swaps in change k − 1 (built by the idle task in between) and hands out
    // change k; the eighth swaps in the last.
    for period in 1..=8u32 {
        let writes = b.hw.writes;
        let (swapped, p) = b.period();
        assert_eq!(b.hw.writes, writes + 1, "period {period}: the tick ran");
        assert_eq!(swapped, period > 1, "period {period}");
        let handed_out = u32::from(period <= 7);
        assert_eq!(p.set_params, handed_out, "period {period}");
        assert!(p.set_params <= SET_PARAMS_PER_PERIOD);
        assert_eq!(p.requests, handed_out, "period {period}");
        #[allow(clippy::cast_precision_loss)] // period ≤ 8
        let expected = if period == 1 {
            before
        } else {
            (period - 1) as f32
        };
        assert_eq!(
            b.s.settings().params.gains.switching_gain,
            expected,
            "period {period}: applied in order, one period after its request"
        );
        assert_eq!(b.s.applying(), period <= 7, "period {period}");
        let sent = b.idle();
        assert_eq!(
            sent.answers.len(),
            usize::from(period > 1),
            "period {period}"
        );
        assert_eq!(sent.built, if period <= 7 { vec![period] } else { vec![] });
        acked.extend(sent.answers);
    }
    assert_eq!(
        acked,
        (1..=7)
            .map(|seq| (
                seq,
                BoardMessage::Ack {
                    seq,
                    ack: Ack::Done
                }
            ))
            .collect::<Vec<_>>()
    );
    // Nothing left: the next period handles nothing and still ticks.
    let writes = b.hw.writes;
    let (swapped, p) = b.period();
    assert_eq!(
        (swapped, p.requests, p.set_params, b.hw.writes),
        (false, 0, 0, writes + 1)
    );
}

#[test]
fn requests_that_read_the_settings_wait_for_the_pending_change_and_keep_their_order() {
    let mut b = LinkBoard::new();
    let queued = [
        Request::Identify,
        set_gain(&b.s, 2.0),
        Request::GetParams(ParamGroup::Gains),
        set_gain(&b.s, 3.0),
        Request::GetParams(ParamGroup::Gains),
    ];
    for (seq, request) in (1..).zip(queued) {
        b.queue(seq, request);
    }
    // Identify answered, the first change handed out; the GetParams behind it waits.
    let (swapped, first) = b.period();
    assert!(!swapped);
    assert_eq!((first.requests, first.set_params), (2, 1));
    let sent = b.idle();
    assert_eq!(seqs(&sent.answers), [1]);
    assert_eq!(sent.built, [2]);
    // The change adopted and answered; the GetParams reads the value it set; the second
    // change handed out, the last GetParams waits for it.
    let (swapped, second) = b.period();
    assert!(swapped);
    assert_eq!((second.requests, second.set_params), (2, 1));
    let sent = b.idle();
    assert_eq!(seqs(&sent.answers), [2, 3]);
    assert_eq!(gain_of(&sent.answers[1].1), 2.0);
    assert_eq!(sent.built, [4]);
    let (swapped, third) = b.period();
    assert!(swapped);
    assert_eq!((third.requests, third.set_params), (1, 0));
    let sent = b.idle();
    assert_eq!(seqs(&sent.answers), [4, 5]);
    assert_eq!(gain_of(&sent.answers[1].1), 3.0);
}

fn seqs(answers: &[(u32, BoardMessage)]) -> Vec<u32> {
    answers.iter().map(|(q, _)| *q).collect()
}

fn gain_of(m: &BoardMessage) -> f32 {
    match m {
        BoardMessage::Ack {
            ack: Ack::Params(Params::Gains(g)),
            ..
        } => g.switching_gain,
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_full_outgoing_queue_holds_requests_back_instead_of_losing_their_answers() {
    let (mut s, mut hw) = started();
    let mut requests: Queue<Incoming, DEPTH> = Queue::new();
    let mut outgoing: Queue<Outgoing, DEPTH> = Queue::new();
    let (mut req_in, mut req_out) = requests.split();
    let (mut out_in, mut out_out) = outgoing.split();
    // The transmitter is behind: 5 of the 7 outgoing slots are taken.
    for seq in 100..105 {
        out_in
            .enqueue(Outgoing::Message(BoardMessage::Ack {
                seq,
                ack: Ack::Done,
            }))
            .unwrap();
    }
    for seq in 1..=3 {
        req_in
            .enqueue(Incoming::Request {
                seq,
                request: Request::Identify,
            })
            .unwrap();
    }
    let p = control_period(&mut s, &mut hw, &mut req_out, &mut out_in, || {
        LinkCounters::default()
    });
    // One answer fits with a slot left for the telemetry; the other two wait.
    assert_eq!(p.requests, 1);
    assert!(!p.telemetry_dropped);
    let a = answers(&mut out_out);
    assert_eq!(
        a.iter().map(|(q, _)| *q).collect::<Vec<_>>(),
        [100, 101, 102, 103, 104, 1]
    );
    let p = control_period(&mut s, &mut hw, &mut req_out, &mut out_in, || {
        LinkCounters::default()
    });
    assert_eq!(p.requests, 2);
    let a = answers(&mut out_out);
    assert_eq!(a.iter().map(|(q, _)| *q).collect::<Vec<_>>(), [2, 3]);
}

#[test]
fn a_full_outgoing_queue_still_ticks_and_counts_the_lost_telemetry() {
    let (mut s, mut hw) = started();
    let mut requests: Queue<Incoming, DEPTH> = Queue::new();
    let mut outgoing: Queue<Outgoing, DEPTH> = Queue::new();
    let (mut req_in, mut req_out) = requests.split();
    let (mut out_in, _out_out) = outgoing.split();
    while out_in
        .enqueue(Outgoing::Message(BoardMessage::Ack {
            seq: 0,
            ack: Ack::Done,
        }))
        .is_ok()
    {}
    req_in
        .enqueue(Incoming::Request {
            seq: 1,
            request: Request::Identify,
        })
        .unwrap();
    let mut dropped = 0;
    // The default 50 Hz telemetry samples one period in 20.
    for _ in 0..20 {
        let writes = hw.writes;
        let p = control_period(&mut s, &mut hw, &mut req_out, &mut out_in, || {
            LinkCounters::default()
        });
        assert_eq!(hw.writes, writes + 1);
        assert_eq!(p.requests, 0, "the request waits for room");
        dropped += u32::from(p.telemetry_dropped);
        assert_eq!(p.telemetry_dropped, p.sampled);
    }
    assert_eq!(dropped, 1);
    assert!(req_out.ready(), "the request is still queued");
}
