//! `<image> flood <schedule> <output> <tick|link|none>`: the board's two link-facing
//! tasks, interleaved deterministically in one loop, on the bytes a host schedule
//! lists per control period.
//!
//! Each period: the simulated wheels move; the **link** part runs every received byte
//! through the real `ndo_smc_protocol::Decoder` and queues accepted commands (what the
//! board's UART task does, queue overflow counted); the **control** part runs the
//! real `AppConfig::tick`, draining the queue (what the board's control task does).
//! The probe argument picks which part lies between the instruction-count markers,
//! one window per period. The UART task cannot preempt the control task on the board
//! (lower priority), so the tick's own cost depends on the flood only through what it
//! dequeues: that is what this run measures, not interrupt latency.

use crate::drive::Drive;
use crate::probe::measure;
use crate::semihost::{Console, HostError, HostFile, Mode};
use crate::stack;
use heapless::spsc::{Consumer, Producer, Queue};
use ndo_smc_app::{Command, DriveOutput, Fault, Mode as DriveMode, Side, TickRecord, Wheels};
use ndo_smc_pil_kernel::flood::{MAX_PERIOD_BYTES, PERIOD_WORDS, TRAILER_WORDS, word};
use ndo_smc_protocol::Decoder;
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
    Host(HostError),
    Schedule,
    Config,
}

impl From<HostError> for FloodError {
    fn from(e: HostError) -> Self {
        Self::Host(e)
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
                FloodError::Host(h) => h.as_str(),
                FloodError::Schedule => "schedule: truncated entry or more than 255 bytes",
                FloodError::Config => "AppConfig rejected the board's parameters",
            };
            let _ = uwriteln!(console, "ndo-smc-pil: flood failed: {}", why);
            false
        }
    }
}

/// Runs the schedule; returns the periods run and the stack the period loop used below
/// its own frame \[bytes\].
fn flood(schedule: &str, output: &str, probe: Probe) -> Result<(u32, Option<u32>), FloodError> {
    let mut src = HostFile::open(schedule, Mode::ReadBinary)?;
    let mut dst = HostFile::open(output, Mode::WriteBinary)?;
    let mut drive = Drive::new().map_err(|_| FloodError::Config)?;
    let mut decoder = Decoder::new();
    // The board's command queue (`COMMAND_QUEUE` = 8 slots, 7 usable).
    let mut queue: Queue<Command, 8> = Queue::new();
    let (mut commands_out, mut commands_in) = queue.split();
    let mut queue_full = 0u32;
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
        drive.sim.advance();

        let mut uart = |received: &[u8]| {
            uart_task(&mut decoder, &mut commands_out, &mut queue_full, received);
        };
        if probe == Probe::Link {
            measure(received, uart);
        } else {
            uart(received);
        }

        let d = &mut drive;
        let mut control = |()| control_task(d, &mut commands_in);
        let tick = if probe == Probe::Tick {
            measure((), control)
        } else {
            control(())
        };
        let mut words = [0u32; PERIOD_WORDS];
        record(&tick, &mut words);
        let set = |words: &mut [u32; PERIOD_WORDS], i: usize, v: u32| {
            if let Some(w) = words.get_mut(i) {
                *w = v;
            }
        };
        set(&mut words, word::REJECTED, drive.state.rejected_commands());
        set(&mut words, word::ACCEPTED, decoder.stats().accepted);
        set(&mut words, word::QUEUE_FULL, queue_full);
        let speed = drive.sim.speed();
        set(&mut words, word::SIM_SPEED, speed.right.to_bits());
        set(&mut words, word::SIM_SPEED + 1, speed.left.to_bits());
        #[allow(clippy::cast_possible_truncation)] // at most 7
        set(&mut words, word::QUEUED, commands_in.len() as u32);
        write_words(&mut dst, &words)?;
        periods += 1;
    }
    let s = decoder.stats();
    let trailer: [u32; TRAILER_WORDS] = [
        s.accepted,
        s.oversize,
        s.line,
        s.cobs,
        s.truncated,
        s.checksum,
        s.payload,
        s.non_finite,
        s.replayed,
        queue_full,
    ];
    let used = stack::used(painted);
    write_words(&mut dst, &trailer)?;
    Ok((periods, used))
}

// The two tasks are out of line so that their frames lie below the stack pointer the
// period loop painted from (inlined, they would sit in the loop's own frame).

/// The board's UART task on one period's bytes: decode, queue accepted commands,
/// count the ones the full queue drops.
#[inline(never)]
fn uart_task(
    decoder: &mut Decoder,
    commands_out: &mut Producer<'_, Command, 8>,
    queue_full: &mut u32,
    received: &[u8],
) {
    for &byte in received {
        if let Some(Ok(message)) = decoder.push(byte)
            && commands_out.enqueue(Command::from(&message)).is_err()
        {
            *queue_full = queue_full.saturating_add(1);
        }
    }
}

/// The board's control task: one tick, draining the queue.
#[inline(never)]
fn control_task(drive: &mut Drive, commands_in: &mut Consumer<'_, Command, 8>) -> TickRecord {
    drive.config.tick(
        &mut drive.state,
        &mut drive.sim,
        core::iter::from_fn(|| commands_in.dequeue()),
    )
}

/// The tick record as words (layout: `ndo_smc_pil_kernel::flood::word`).
pub fn record(t: &TickRecord, words: &mut [u32; PERIOD_WORDS]) {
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

pub fn write_words(dst: &mut HostFile, words: &[u32]) -> Result<(), HostError> {
    let mut buf = [0u8; 4 * PERIOD_WORDS];
    let (chunks, _) = buf.as_chunks_mut::<4>();
    for (c, w) in chunks.iter_mut().zip(words) {
        *c = w.to_le_bytes();
    }
    dst.write_all(buf.get(..4 * words.len()).unwrap_or_default())
}
