//! `<image> link-flood <schedule> <output> <tick|none>`: the flood of `flood.rs` on the
//! two-way link (protocol version 2), as the board runs it: every received byte through
//! `ndo_smc_protocol::link::Receiver`, requests and refusals to the request queue, frames
//! dropped unread counted and not queued (the board's UART task); then the control
//! period of `period.rs` (`ndo_smc_app::link::swap_prepared` and
//! `ndo_smc_app::link::control_period`: a built change swapped in, the queue under the
//! bounded-work rule, tick, telemetry). With `tick`
//! the control period lies between the probe markers, one window per period.
//!
//! Output: per period the tick record (`ndo_smc_pil_kernel::flood::word` layout, the
//! `word::ACCEPTED`.. words left zero), then the trailer: the receiver's accepted,
//! dropped and refused counts, the requests the full queue lost, and the `Done` answers.

use crate::flood::{record, write_words};
use crate::period::{self, BUILT_SLOT, OUTGOING_QUEUE, PeriodError, REQUEST_QUEUE};
use crate::probe::measure;
use crate::semihost::{HostError, HostFile, Mode};
use heapless::spsc::Queue;
use ndo_smc_app::link::{Built, Outgoing};
use ndo_smc_pil_kernel::flood::{MAX_PERIOD_BYTES, PERIOD_WORDS};
use ndo_smc_protocol::link::{Incoming, Receiver};

/// Why a link flood stopped.
pub enum LinkFloodError {
    /// A host file, or the drive's construction.
    Setup(PeriodError),
    /// A truncated schedule entry or one longer than the buffer.
    Schedule,
}

impl From<HostError> for LinkFloodError {
    fn from(e: HostError) -> Self {
        Self::Setup(PeriodError::Host(e))
    }
}

impl LinkFloodError {
    /// A short text for the console.
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::Setup(e) => e.as_str(),
            Self::Schedule => "schedule: truncated entry or more than 255 bytes",
        }
    }
}

/// Runs the schedule; returns the periods run. `probed`: the control period between
/// the markers.
pub fn run(schedule: &str, output: &str, probed: bool) -> Result<u32, LinkFloodError> {
    let mut src = HostFile::open(schedule, Mode::ReadBinary)?;
    let mut dst = HostFile::open(output, Mode::WriteBinary)?;
    let (mut service, mut sim) = period::drive().map_err(LinkFloodError::Setup)?;
    let mut receiver = Receiver::new();
    let mut requests: Queue<Incoming, REQUEST_QUEUE> = Queue::new();
    let mut outgoing: Queue<Outgoing, OUTGOING_QUEUE> = Queue::new();
    let (mut requests_out, mut requests_in) = requests.split();
    let (mut out, mut transmitted) = outgoing.split();
    let mut built: Queue<Built, BUILT_SLOT> = Queue::new();
    let (mut built_in, mut built_out) = built.split();
    let mut queue_full = 0u32;
    let mut done = 0u32;
    let mut bytes = [0u8; MAX_PERIOD_BYTES];
    let mut periods = 0u32;
    loop {
        let mut head = [0u8; 4];
        match src.read(&mut head)? {
            0 => break,
            4 => {}
            _ => return Err(LinkFloodError::Schedule),
        }
        let n = u32::from_le_bytes(head) as usize;
        let received = bytes.get_mut(..n).ok_or(LinkFloodError::Schedule)?;
        if src.read(received)? != n {
            return Err(LinkFloodError::Schedule);
        }
        sim.advance();
        // The board's UART task.
        for &byte in received.iter() {
            match receiver.push(byte) {
                None | Some(Incoming::Dropped(_)) => {}
                Some(incoming) => {
                    if requests_out.enqueue(incoming).is_err() {
                        queue_full = queue_full.saturating_add(1);
                    }
                }
            }
        }
        let mut link = receiver.counters();
        link.queue_full = queue_full;
        // The board's control task.
        let mut control = |()| {
            ndo_smc_app::link::swap_prepared(&mut service, &mut built_out, &mut out);
            ndo_smc_app::link::control_period(
                &mut service,
                &mut sim,
                &mut requests_in,
                &mut out,
                || link,
            )
        };
        let period = if probed {
            measure((), control)
        } else {
            control(())
        };
        done = done.saturating_add(period::drain(&mut transmitted, &mut built_in).done);
        let mut words = [0u32; PERIOD_WORDS];
        record(&period.record, &mut words);
        write_words(&mut dst, &words)?;
        periods += 1;
    }
    let c = receiver.counters();
    write_words(
        &mut dst,
        &[c.accepted, c.dropped, c.refused, queue_full, done],
    )?;
    Ok(periods)
}
