//! The board's three tasks around a `Service`, in one thread: the UART task's request
//! queue, the control task's period (`swap_prepared`, then `control_period`) and the idle
//! task's transmitter, which builds each `Deferred::Apply` into the one-change slot.

use super::Bench;
use heapless::spsc::Queue;
use ndo_smc_app::Wheels;
use ndo_smc_app::link::{
    BoardInfo, Built, Deferred, Outgoing, Period, Service, Settings, control_period, swap_prepared,
};
use ndo_smc_protocol::link::{BoardMessage, FaultFlags, Incoming, LinkCounters, Request};

/// The board's queue depths (`REQUEST_QUEUE`, `OUTGOING_QUEUE`: 8 slots, 7 usable).
pub const DEPTH: usize = 8;
/// The board's `BUILT_SLOT` (1 usable).
pub const SLOT: usize = 2;

pub const INFO: BoardInfo = BoardInfo {
    board: "test-bench",
    firmware: "0.1.0",
    control_hz: 1000,
};

/// What the idle task took off the outgoing queue.
#[derive(Debug, Default)]
pub struct Sent {
    /// Answers (not telemetry), in order.
    pub answers: Vec<(u32, BoardMessage)>,
    /// Builds run (`Deferred::Apply`), by sequence number.
    pub built: Vec<u32>,
    /// Saves asked for, by sequence number.
    pub saves: Vec<(u32, ndo_smc_app::link::Settings)>,
    /// Restarts asked for, with their acknowledgement's sequence number.
    pub restarts: Vec<u32>,
}

pub struct LinkBoard {
    pub s: Service,
    pub hw: Bench,
    pub requests: Queue<Incoming, DEPTH>,
    pub outgoing: Queue<Outgoing, DEPTH>,
    pub built: Queue<Built, SLOT>,
}

/// A service started on a blank store with the default settings at 1 kHz, disarmed,
/// and its bench.
pub fn started() -> (Service, Bench) {
    let hw = Bench::new();
    let s = Service::start(
        None,
        true,
        &Settings::defaults(0.001),
        INFO,
        FaultFlags::default(),
        hw.counts,
        hw.now,
    )
    .unwrap();
    (s, hw)
}

impl LinkBoard {
    /// The default settings at 1 kHz, disarmed.
    pub fn new() -> Self {
        let (s, hw) = started();
        Self {
            s,
            hw,
            requests: Queue::new(),
            outgoing: Queue::new(),
            built: Queue::new(),
        }
    }

    /// The UART task queues `request` as `seq`.
    pub fn queue(&mut self, seq: u32, request: Request) {
        self.requests
            .enqueue(Incoming::Request { seq, request })
            .unwrap();
    }

    /// One control period, 1 ms later: a built change swapped in, then the board's
    /// `control_period`; returns whether a change was swapped in and the period.
    pub fn period(&mut self) -> (bool, Period) {
        self.hw.advance(Wheels::new(0, 0), 1000);
        let (_, mut requests) = self.requests.split();
        let (mut out, _) = self.outgoing.split();
        let (_, mut built) = self.built.split();
        let swapped = swap_prepared(&mut self.s, &mut built, &mut out);
        let p = control_period(&mut self.s, &mut self.hw, &mut requests, &mut out, || {
            LinkCounters::default()
        });
        (swapped, p)
    }

    /// The idle task works off the outgoing queue: answers sent, changes built into the
    /// slot (panics if the slot is taken: a second change handed out).
    pub fn idle(&mut self) -> Sent {
        let mut sent = Sent::default();
        let (_, mut outgoing) = self.outgoing.split();
        let (mut slot, _) = self.built.split();
        while let Some(o) = outgoing.dequeue() {
            match o {
                Outgoing::Message(BoardMessage::Telemetry(_) | BoardMessage::Nack(_)) => {}
                Outgoing::Message(m @ BoardMessage::Ack { seq, .. })
                | Outgoing::Message(m @ BoardMessage::Rejected { seq, .. }) => {
                    sent.answers.push((seq, m));
                }
                Outgoing::Defer(Deferred::Apply { seq, candidate }) => {
                    let built = Built::new(seq, &candidate, INFO.control_hz);
                    assert!(slot.enqueue(built).is_ok(), "change {seq}: slot taken");
                    sent.built.push(seq);
                }
                Outgoing::Defer(Deferred::Save { seq, settings }) => {
                    sent.saves.push((seq, settings))
                }
                Outgoing::Defer(Deferred::Restart { ack, .. }) => match ack {
                    BoardMessage::Ack { seq, .. } => sent.restarts.push(seq),
                    other => panic!("{other:?}"),
                },
            }
        }
        sent
    }
}
