//! The board's session rule: which requests are new, and who may send them.

use super::{HostMessage, HostReader, LinkCounters, LinkError, Rejection, Request};
use crate::SequenceFilter;

/// The open session and its sequence numbers.
///
/// Rule: a host picks a session number at every start (random, or from a clock) and
/// opens it with [`Request::Identify`], which is accepted whatever its sequence number
/// and resets the sequence rule. Inside the open session a request must be newer than
/// the last accepted one (serial-number arithmetic); a duplicate or late frame is
/// refused as [`Rejection::Replayed`]. A request of any other session is refused as
/// [`Rejection::UnknownSession`]. Every refusal is answered, so a host that restarted
/// and reuses small sequence numbers learns it at its first request instead of having
/// its commands silently dropped, and a board that restarted (and forgot the session)
/// tells the host to identify again.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Session {
    open: Option<u32>,
    sequence: SequenceFilter,
}

impl Session {
    /// No session open.
    pub const fn new() -> Self {
        Self {
            open: None,
            sequence: SequenceFilter::new(),
        }
    }

    /// Admits `message` under the rule above.
    ///
    /// # Errors
    /// [`Rejection::UnknownSession`] or [`Rejection::Replayed`]; nothing is remembered.
    pub fn admit(&mut self, message: &HostMessage) -> Result<(), Rejection> {
        if message.request == Request::Identify {
            self.open = Some(message.session);
            self.sequence.reset();
            // The first number after a reset is always accepted.
            let _ = self.sequence.accept(message.seq);
            return Ok(());
        }
        match self.open {
            Some(open) if open == message.session => self
                .sequence
                .accept(message.seq)
                .map_err(|last| Rejection::Replayed { last }),
            _ => Err(Rejection::UnknownSession),
        }
    }

    /// The open session, if any.
    pub fn open(&self) -> Option<u32> {
        self.open
    }
}

/// What one received frame amounts to.
#[derive(Clone, Debug, PartialEq)]
pub enum Incoming {
    /// A request to carry out (and answer, unless it is a `Reference`).
    Request {
        /// Its sequence number, for the answer.
        seq: u32,
        /// The request.
        request: Request,
    },
    /// A readable request the session rule refused: answer with this rejection.
    Refused {
        /// Its sequence number.
        seq: u32,
        /// Why.
        reason: Rejection,
    },
    /// A frame dropped unread (counted; no answer is possible).
    Dropped(LinkError),
}

/// The board's receiving side: frames, the session rule and the counters.
#[derive(Clone, Debug, Default)]
pub struct Receiver {
    reader: HostReader,
    session: Session,
    counters: LinkCounters,
}

impl Receiver {
    /// No session open, nothing counted.
    pub const fn new() -> Self {
        Self {
            reader: HostReader::new(),
            session: Session::new(),
            counters: LinkCounters {
                accepted: 0,
                dropped: 0,
                refused: 0,
                queue_full: 0,
                telemetry_dropped: 0,
                uart_overrun: 0,
                uart_framing: 0,
                uart_noise: 0,
                dma_laps: 0,
            },
        }
    }

    /// Feeds one received byte; `Some` at the end of each non-empty frame.
    pub fn push(&mut self, byte: u8) -> Option<Incoming> {
        let incoming = match self.reader.push(byte)? {
            Err(e) => {
                self.counters.dropped = self.counters.dropped.saturating_add(1);
                Incoming::Dropped(e)
            }
            Ok(message) => match self.session.admit(&message) {
                Ok(()) => {
                    self.counters.accepted = self.counters.accepted.saturating_add(1);
                    Incoming::Request {
                        seq: message.seq,
                        request: message.request,
                    }
                }
                Err(reason) => {
                    self.counters.refused = self.counters.refused.saturating_add(1);
                    Incoming::Refused {
                        seq: message.seq,
                        reason,
                    }
                }
            },
        };
        Some(incoming)
    }

    /// The frame being received lost or garbled a byte (UART error).
    pub fn line_error(&mut self) {
        self.reader.line_error();
    }

    /// Accepted, dropped and refused so far (the queue, telemetry, UART and DMA counters
    /// are the board's and stay zero here).
    pub fn counters(&self) -> LinkCounters {
        self.counters
    }

    /// The session rule's state.
    pub fn session(&self) -> &Session {
        &self.session
    }
}
