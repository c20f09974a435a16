//! `<image> flood <schedule> <output> <tick|link|none>`: the board's two link-facing
//! tasks, interleaved deterministically in one loop, on the bytes a host schedule
//! lists per control period.
//!
//! Each period: the simulated wheels move; the **link** part runs every received byte
//! through the board's `ndo_smc_protocol::link::Receiver` and queues the requests and
//! session refusals (what the board's UART task does: frames dropped unread are counted,
//! by kind, and not queued; queue overflow counted); the **control** part is the
//! board's control period (`ndo_smc_app::link::swap_prepared`, then
//! `ndo_smc_app::link::control_period`: a built change swapped in, the queue under the
//! bounded-work rule, tick, telemetry). Between periods the idle task's part runs
//! unmeasured (`period::drain`: answers encoded, changes built). The probe argument
//! picks which part lies between the instruction-count markers, one window per period.
//! The UART task cannot preempt the control task on the board (lower priority), so the
//! control period's own cost depends on the flood only through what it dequeues: that
//! is what this run measures, not interrupt latency.
//!
//! Output: `ndo_smc_pil_kernel::flood` (per period the tick record and the link words,
//! then the trailer).

use crate::drive::SimDrive;
use crate::period::{self, BUILT_SLOT, OUTGOING_QUEUE, PeriodError, REQUEST_QUEUE};
use crate::probe::measure;
use crate::semihost::{Console, HostError, HostFile, Mode};
use crate::stack;
use heapless::spsc::{Consumer, Producer, Queue};
use ndo_smc_app::link::{Built, Outgoing, Service};
use ndo_smc_app::{DriveOutput, Fault, Mode as DriveMode, Side, TickRecord, Wheels};
use ndo_smc_pil_kernel::flood::{MAX_PERIOD_BYTES, PERIOD_WORDS, TRAILER_WORDS, trailer, word};
use ndo_smc_protocol::link::{Incoming, LinkCounters, LinkError, Receiver};
use ufmt::uwriteln;

/// What lies between the probe markers.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Probe {
    Tick,
    Link,
    Nothing,
}

/// Why a flood run stopped.
enum FloodError {
    /// A host file, or the service's construction.
    Setup(PeriodError),
    /// A truncated schedule entry or one longer than the buffer.
    Schedule,
}

impl From<HostError> for FloodError {
    fn from(e: HostError) -> Self {
        Self::Setup(PeriodError::Host(e))
    }
}

/// Runs the flood; returns whether it completed.
pub fn run(schedule: &str, output: &str, probe: &str, console: &mut Console) -> bool {
    let probe = match probe {
        "tick" => Probe::Tick,
        "link" => Probe::Link,
        "none" => Probe::Nothing,
        _ => {
            let _ = uwriteln!(
                console,
                "ndo-smc-pil: flood: probe `{}` is not tick|link|none",
                probe
            );
            return false;
        }
    };
    match flood(schedule, output, probe) {
        Ok((periods, used)) => {
            let _ = uwriteln!(console, "ndo-smc-pil: flood ran {} periods", periods);
            stack::report(console, "flood loop", used);
            true
        }
        Err(e) => {
            let why = match e {
                FloodError::Setup(s) => s.as_str(),
                FloodError::Schedule => "schedule: truncated entry or more than 255 bytes",
            };
            let _ = uwriteln!(console, "ndo-smc-pil: flood failed: {}", why);
            false
        }
    }
}

/// The board's UART task's counters beyond the receiver's own.
#[derive(Default)]
struct UartCounts {
    /// Requests lost to a full queue.
    queue_full: u32,
    /// Frames dropped unread, by kind ([`drop_kind`]).
    drops: [u32; trailer::DROP_KINDS],
}

/// Runs the schedule; returns the periods run and the stack the period loop used below
/// its own frame \[bytes\].
fn flood(schedule: &str, output: &str, probe: Probe) -> Result<(u32, Option<u32>), FloodError> {
    let mut src = HostFile::open(schedule, Mode::ReadBinary)?;
    let mut dst = HostFile::open(output, Mode::WriteBinary)?;
    let (mut service, mut sim) = period::drive().map_err(FloodError::Setup)?;
    let mut receiver = Receiver::new();
    let mut requests: Queue<Incoming, REQUEST_QUEUE> = Queue::new();
    let mut outgoing: Queue<Outgoing, OUTGOING_QUEUE> = Queue::new();
    let (mut requests_out, mut requests_in) = requests.split();
    let (mut out, mut transmitted) = outgoing.split();
    let mut built: Queue<Built, BUILT_SLOT> = Queue::new();
    let (mut built_in, mut built_out) = built.split();
    let mut counts = UartCounts::default();
    let mut done = 0u32;
    let mut bytes = [0u8; MAX_PERIOD_BYTES];
    let mut periods = 0u32;
    let painted = stack::paint();
    loop {
        let mut head = [0u8; 4];
        match src.read(&mut head)? {
            0 => break,
            4 => {}
            _ => return Err(FloodError::Schedule),
        }
        let n = u32::from_le_bytes(head) as usize;
        let received = bytes.get_mut(..n).ok_or(FloodError::Schedule)?;
        if src.read(received)? != n {
            return Err(FloodError::Schedule);
        }
        let received: &[u8] = received;
        sim.advance();

        let mut uart = |received: &[u8]| {
            uart_task(&mut receiver, &mut requests_out, &mut counts, received);
        };
        if probe == Probe::Link {
            measure(received, uart);
        } else {
            uart(received);
        }

        let mut link = receiver.counters();
        link.queue_full = counts.queue_full;
        let mut control = |()| {
            control_task(
                &mut service,
                &mut sim,
                &mut requests_in,
                &mut out,
                &mut built_out,
                link,
            )
        };
        let tick = if probe == Probe::Tick {
            measure((), control)
        } else {
            control(())
        };
        done = done.saturating_add(period::drain(&mut transmitted, &mut built_in).done);
        let mut words = [0u32; PERIOD_WORDS];
        record(&tick, &mut words);
        let set = |words: &mut [u32; PERIOD_WORDS], i: usize, v: u32| {
            if let Some(w) = words.get_mut(i) {
                *w = v;
            }
        };
        set(
            &mut words,
            word::REJECTED,
            service.state().rejected_commands(),
        );
        set(&mut words, word::ACCEPTED, link.accepted);
        set(&mut words, word::QUEUE_FULL, counts.queue_full);
        let speed = sim.speed();
        set(&mut words, word::SIM_SPEED, speed.right.to_bits());
        set(&mut words, word::SIM_SPEED + 1, speed.left.to_bits());
        #[allow(clippy::cast_possible_truncation)] // at most 7
        set(&mut words, word::QUEUED, requests_in.len() as u32);
        write_words(&mut dst, &words)?;
        periods += 1;
    }
    let c = receiver.counters();
    let mut words = [0u32; TRAILER_WORDS];
    let head = [c.accepted, c.dropped, c.refused, counts.queue_full, done];
    for (w, v) in words.iter_mut().zip(head.iter().chain(&counts.drops)) {
        *w = *v;
    }
    let used = stack::used(painted);
    write_words(&mut dst, &words)?;
    Ok((periods, used))
}

/// The trailer's index of a drop (`ndo_smc_pil_kernel::flood::trailer::DROPS` order).
fn drop_kind(e: LinkError) -> usize {
    match e {
        LinkError::Oversize => 0,
        LinkError::Line => 1,
        LinkError::Cobs => 2,
        LinkError::Truncated => 3,
        LinkError::Checksum => 4,
        LinkError::Version { .. } => 5,
        LinkError::Payload => 6,
        LinkError::NonFinite => 7,
    }
}

// The two tasks are out of line so that their frames lie below the stack pointer the
// period loop painted from (inlined, they would sit in the loop's own frame).

/// The board's UART task on one period's bytes: requests and refusals queued, drops
/// counted by kind, the requests the full queue loses counted.
#[inline(never)]
fn uart_task(
    receiver: &mut Receiver,
    requests_out: &mut Producer<'_, Incoming, REQUEST_QUEUE>,
    counts: &mut UartCounts,
    received: &[u8],
) {
    for &byte in received {
        let incoming = match receiver.push(byte) {
            None => continue,
            Some(Incoming::Dropped(e)) => {
                if let Some(n) = counts.drops.get_mut(drop_kind(e)) {
                    *n = n.saturating_add(1);
                }
                continue;
            }
            Some(incoming) => incoming,
        };
        if requests_out.enqueue(incoming).is_err() {
            counts.queue_full = counts.queue_full.saturating_add(1);
        }
    }
}

/// The board's control task: a built change swapped in, then the control period.
#[inline(never)]
fn control_task(
    service: &mut Service,
    sim: &mut SimDrive,
    requests_in: &mut Consumer<'_, Incoming, REQUEST_QUEUE>,
    out: &mut Producer<'_, Outgoing, OUTGOING_QUEUE>,
    built: &mut Consumer<'_, Built, BUILT_SLOT>,
    link: LinkCounters,
) -> TickRecord {
    ndo_smc_app::link::swap_prepared(service, built, out);
    ndo_smc_app::link::control_period(service, sim, requests_in, out, || link).record
}

/// The tick record as words (layout: `ndo_smc_pil_kernel::flood::word`).
fn record(t: &TickRecord, words: &mut [u32; PERIOD_WORDS]) {
    let side = |s: Side| match s {
        Side::Right => 0,
        Side::Left => 1,
    };
    let mode = match t.mode {
        DriveMode::Disarmed => 0,
        DriveMode::Running => 1,
        DriveMode::Faulted(Fault::OverSpeed(s)) => 2 + side(s),
        DriveMode::Faulted(Fault::EncoderStale(s)) => 4 + side(s),
        DriveMode::Faulted(Fault::Timing) => 6,
        DriveMode::Faulted(Fault::Direction(s)) => 7 + side(s),
        DriveMode::OpenLoop => 9,
    };
    let (output, duty) = match t.output {
        DriveOutput::Run(d) => (0, d),
        DriveOutput::Brake => (1, Wheels::splat(0.0)),
        DriveOutput::Coast => (2, Wheels::splat(0.0)),
    };
    let pairs = [
        t.w,
        t.w_ref,
        t.w_ref_dot,
        t.s,
        t.d_hat,
        t.torque,
        t.torque_applied,
        t.duty,
    ];
    let flags = u32::from(t.duty_saturated.right)
        | u32::from(t.duty_saturated.left) << 1
        | u32::from(t.command_timed_out) << 8;
    let mut it = words.iter_mut();
    let mut put = |v: u32| {
        if let Some(w) = it.next() {
            *w = v;
        }
    };
    put(mode);
    put(t.period_us);
    for p in pairs {
        put(p.right.to_bits());
        put(p.left.to_bits());
    }
    put(flags);
    put(output);
    put(duty.right.to_bits());
    put(duty.left.to_bits());
}

fn write_words(dst: &mut HostFile, words: &[u32]) -> Result<(), HostError> {
    let mut buf = [0u8; 4 * PERIOD_WORDS];
    let (chunks, _) = buf.as_chunks_mut::<4>();
    for (c, w) in chunks.iter_mut().zip(words) {
        *c = w.to_le_bytes();
    }
    dst.write_all(buf.get(..4 * words.len()).unwrap_or_default())
}
