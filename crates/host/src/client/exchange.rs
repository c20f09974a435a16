//! The client's side of the link below its requests: sending a frame, reading and
//! decoding what comes back, matching answers to requests, retries and timeouts.

use std::time::{Duration, Instant};

use ndo_smc_protocol::link::{
    Ack, BoardMessage, HostMessage, LinkError, PROTOCOL_VERSION, Rejection, Request, encode_host,
};

use super::{Client, DRAIN_LIMIT};
use crate::{HostError, Transport};

impl<T: Transport> Client<T> {
    /// Reads and decodes for up to `wait`.
    ///
    /// # Errors
    /// I/O; [`HostError::Incompatible`].
    pub fn pump(&mut self, wait: Duration) -> Result<Vec<BoardMessage>, HostError> {
        let mut answers = Vec::new();
        // Room for a backlog of many telemetry frames in one read.
        let mut buf = [0u8; 4096];
        // The first read waits up to `wait`, the next ones take only what is there (a
        // transport's zero timeout does not block), until the line is quiet. A backlog
        // is drained for at most DRAIN_LIMIT more, so a board that streams faster than
        // this loop reads cannot hold the caller.
        let deadline = Instant::now() + wait + DRAIN_LIMIT;
        let mut wait = wait;
        loop {
            let n = self.transport.receive(&mut buf, wait)?;
            if n == 0 {
                break;
            }
            for &byte in &buf[..n] {
                match self.reader.push(byte) {
                    None => {}
                    Some(Ok(message)) => {
                        self.counters.frames += 1;
                        self.take(message, &mut answers);
                    }
                    Some(Err(LinkError::Version { got })) => {
                        self.counters.dropped += 1;
                        self.other_version = Some(got);
                    }
                    Some(Err(_)) => self.counters.dropped += 1,
                }
            }
            if Instant::now() >= deadline {
                break;
            }
            wait = Duration::ZERO;
        }
        if let Some(board) = self.other_version
            && self.counters.frames == 0
        {
            return Err(HostError::Incompatible {
                board,
                host: PROTOCOL_VERSION,
            });
        }
        Ok(answers)
    }

    pub(super) fn take(&mut self, message: BoardMessage, answers: &mut Vec<BoardMessage>) {
        match message {
            BoardMessage::Nack(_) => {
                // Counted whoever reads it; an exchange in progress may resend on it.
                self.counters.nacks += 1;
                answers.push(message);
            }
            BoardMessage::Telemetry(t) => {
                self.latest = Some(t);
                self.latest_at = Some(Instant::now());
                self.received += 1;
                if self.options.record {
                    self.recorded.push_back(t);
                }
            }
            other => answers.push(other),
        }
    }

    pub(super) fn done(&mut self, what: &str, request: Request) -> Result<(), HostError> {
        match self.request(what, request)? {
            Ack::Done => Ok(()),
            other => Err(unexpected(what, &other)),
        }
    }

    pub(super) fn request(&mut self, what: &str, request: Request) -> Result<Ack, HostError> {
        let timeout = self.options.timeout;
        self.request_with(what, request, timeout)
    }

    /// Sends `request` and waits for its answer. If the board no longer knows the
    /// session (it restarted), identifies again and resends once.
    pub(super) fn request_with(
        &mut self,
        what: &str,
        request: Request,
        timeout: Duration,
    ) -> Result<Ack, HostError> {
        match self.exchange(what, request.clone(), timeout) {
            Err(HostError::Rejected {
                reason: Rejection::UnknownSession,
                ..
            }) if request != Request::Identify => {
                self.exchange("identify", Request::Identify, timeout)?;
                self.exchange(what, request, timeout)
            }
            other => other,
        }
    }

    pub(super) fn exchange(
        &mut self,
        what: &str,
        request: Request,
        timeout: Duration,
    ) -> Result<Ack, HostError> {
        let first = self.send(what, request.clone())?;
        let mut seq = first;
        // Requests that do the same when carried out twice may be sent again when the
        // board NACKs a frame (perhaps this one); a save or a restart is not.
        let mut may_resend = !matches!(
            request,
            Request::SaveParams | Request::Reboot | Request::FactoryReset
        );
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            for answer in self.pump(left.min(Duration::from_millis(20)))? {
                match answer {
                    // Sent again at once (once), rather than waiting for the timeout; the
                    // answer to either copy is the answer.
                    BoardMessage::Nack(_) if may_resend => {
                        may_resend = false;
                        seq = self.send(what, request.clone())?;
                    }
                    BoardMessage::Ack { seq: s, ack } if s == seq || s == first => return Ok(ack),
                    BoardMessage::Rejected { seq: s, reason } if s == seq || s == first => {
                        return Err(HostError::Rejected {
                            what: what.to_owned(),
                            reason,
                        });
                    }
                    other => self.note_stray(other),
                }
            }
            if let Some(board) = self.other_version
                && self.counters.frames == 0
            {
                return Err(HostError::Incompatible {
                    board,
                    host: PROTOCOL_VERSION,
                });
            }
            if left.is_zero() {
                return Err(HostError::Timeout {
                    what: what.to_owned(),
                    ms: timeout.as_millis(),
                });
            }
        }
    }

    pub(super) fn send(&mut self, what: &str, request: Request) -> Result<u32, HostError> {
        self.seq = self.seq.wrapping_add(1);
        let frame = encode_host(&HostMessage {
            session: self.session,
            seq: self.seq,
            request,
        })
        .map_err(|reason| HostError::Encode {
            what: what.to_owned(),
            reason,
        })?;
        // A leading delimiter ends whatever the line carried before (noise, a frame
        // cut short), so this frame is never glued to junk; the board ignores empty
        // frames.
        let mut bytes = Vec::with_capacity(frame.len() + 1);
        bytes.push(0);
        bytes.extend_from_slice(&frame);
        self.transport.send(&bytes)?;
        Ok(self.seq)
    }
}

pub(super) fn unexpected(what: &str, ack: &Ack) -> HostError {
    HostError::Unexpected {
        what: what.to_owned(),
        answer: format!("{ack:?}"),
    }
}
