//! One control period of the board with the link on: a prepared parameter change swapped
//! in, a bounded share of the queued requests, one tick, the telemetry. The board's
//! control interrupt and the PIL image's `period` measurement both run [`swap_prepared`]
//! and then [`control_period`].
//!
//! **Parameter changes are built outside the period.** A `SetParams` is answered with
//! [`Deferred::Apply`]: the board's idle task builds the candidate
//! ([`super::Built::new`], `AppConfig::new`: tens of thousands of instructions of f64
//! soft-float on the M4F, longer than a 10 kHz period) and hands the result back; the
//! next period's [`swap_prepared`] adopts it (a retune and a copy) and queues the answer.
//!
//! **The bounded-work rule.** Requests are taken in the order they arrived, as long as
//!
//! - no parameter change is pending for a request that reads or changes the settings
//!   (`SetParams`, `GetParams`, `Identify`, `SaveParams`, `Reboot`, `FactoryReset`:
//!   [`Service::holds`]); such a request waits at the head of the queue until the change
//!   is adopted, so its answer sees the change, as when changes were adopted at once;
//!   commands, references and `ReadFaults` are served meanwhile,
//! - no more than [`SET_PARAMS_PER_PERIOD`] `SetParams` has been handled this period
//!   (implied by the rule above, kept as the bound the budget states), and
//! - the outgoing queue has room for the request's answer and still one slot for the
//!   period's telemetry sample (a request that would find no room for its answer stays
//!   queued instead of being answered into a full queue and lost; a built change waits
//!   in its slot on the same condition).
//!
//! Every request is still answered, in order, and each change is adopted once; a burst
//! only delays the later answers by whole periods. The tick runs every period, whatever
//! is queued.

use heapless::spsc::{Consumer, Producer};
use ndo_smc_protocol::link::{BoardMessage, Incoming, LinkCounters, Request};

use super::{Answer, Built, Deferred, Service};
use crate::{Hardware, TickRecord};

/// Most `SetParams` requests one control period handles.
pub const SET_PARAMS_PER_PERIOD: u32 = 1;

/// Outgoing-queue slots the request handling leaves free for the period's telemetry.
pub const TELEMETRY_RESERVE: usize = 1;

/// From the control task to the transmitter (the board's idle task).
#[derive(Clone, Debug, PartialEq)]
pub enum Outgoing {
    /// A frame to send.
    Message(BoardMessage),
    /// Work a request handed out ([`Answer::Defer`]).
    Defer(Deferred),
}

/// What one control period did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Period {
    /// Requests (and session refusals) taken from the request queue.
    pub requests: u32,
    /// Of them, `SetParams`.
    pub set_params: u32,
    /// The tick's record.
    pub record: TickRecord,
    /// The telemetry rate sampled this period.
    pub sampled: bool,
    /// The sample found the outgoing queue full and was dropped.
    pub telemetry_dropped: bool,
}

/// Whether `incoming` is a `SetParams` request.
fn is_set_params(incoming: &Incoming) -> bool {
    matches!(
        incoming,
        Incoming::Request {
            request: Request::SetParams(_),
            ..
        }
    )
}

/// The requests of one period under the bounded-work rule (module docs); returns how many
/// were taken and how many of them were `SetParams`.
pub fn serve_requests<const R: usize, const O: usize>(
    service: &mut Service,
    requests: &mut Consumer<'_, Incoming, R>,
    out: &mut Producer<'_, Outgoing, O>,
) -> (u32, u32) {
    let mut taken = 0u32;
    let mut set_params = 0u32;
    loop {
        let free = out.capacity().saturating_sub(out.len());
        if free <= TELEMETRY_RESERVE {
            break;
        }
        let Some(next) = requests.peek() else {
            break;
        };
        let heavy = is_set_params(next);
        if heavy && set_params >= SET_PARAMS_PER_PERIOD {
            break;
        }
        if let Incoming::Request { request, .. } = next
            && service.holds(request)
        {
            break;
        }
        let Some(incoming) = requests.dequeue() else {
            break;
        };
        taken = taken.saturating_add(1);
        set_params = set_params.saturating_add(u32::from(heavy));
        let answer = match incoming {
            Incoming::Request { seq, request } => match service.handle(seq, request) {
                Answer::Reply(message) => Some(Outgoing::Message(message)),
                Answer::Silent => None,
                Answer::Defer(work) => Some(Outgoing::Defer(work)),
            },
            Incoming::Refused { seq, reason } => {
                service.readable();
                Some(Outgoing::Message(BoardMessage::Rejected { seq, reason }))
            }
            Incoming::Dropped(error) => service.dropped(error).map(Outgoing::Message),
        };
        if let Some(answer) = answer {
            // Room was checked above and only this task fills the queue.
            let _ = out.enqueue(answer);
        }
    }
    (taken, set_params)
}

/// Adopts the change the idle task built, if one is back in `built` and the outgoing
/// queue has room for its answer besides the telemetry's slot (else it waits there for
/// the next period); the answer is queued. Returns whether a change was taken. Runs at
/// the start of the period, before [`control_period`], so that a `SetParams` waiting
/// behind the change is served in the same period. Never fails.
pub fn swap_prepared<const P: usize, const O: usize>(
    service: &mut Service,
    built: &mut Consumer<'_, Built, P>,
    out: &mut Producer<'_, Outgoing, O>,
) -> bool {
    if out.capacity().saturating_sub(out.len()) <= TELEMETRY_RESERVE {
        return false;
    }
    let Some(Built { seq, result }) = built.dequeue() else {
        return false;
    };
    let answer = service.adopt_prepared(seq, result);
    // Room was checked above and only this task fills the queue.
    let _ = out.enqueue(Outgoing::Message(answer));
    true
}

/// One control period: the requests the bounded-work rule admits (so a reference acts
/// this period), one tick, then `after_tick` (the board feeds its watchdog there and
/// returns the link counters for the telemetry), then the telemetry sample if the rate
/// picks this period. Never fails.
pub fn control_period<H: Hardware, const R: usize, const O: usize>(
    service: &mut Service,
    hw: &mut H,
    requests: &mut Consumer<'_, Incoming, R>,
    out: &mut Producer<'_, Outgoing, O>,
    after_tick: impl FnOnce() -> LinkCounters,
) -> Period {
    let (taken, set_params) = serve_requests(service, requests, out);
    let record = service.tick(hw);
    let counters = after_tick();
    let sample = service.telemetry(&record, counters);
    let sampled = sample.is_some();
    let telemetry_dropped = match sample {
        Some(t) => out
            .enqueue(Outgoing::Message(BoardMessage::Telemetry(t)))
            .is_err(),
        None => false,
    };
    Period {
        requests: taken,
        set_params,
        record,
        sampled,
        telemetry_dropped,
    }
}
