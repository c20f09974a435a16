//! The board's client: acknowledged requests, and a read/write pair for control loops.

use std::collections::VecDeque;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use ndo_smc_protocol::link::{
    Ack, BoardMessage, BoardReader, FaultReport, Identity, PROTOCOL_VERSION, ParamGroup, Params,
    Rejection, Request, Telemetry,
};

use crate::{HostError, Transport};

mod exchange;

use exchange::unexpected;

/// How long [`Client::pump`] goes on draining a backlog after its wait.
const DRAIN_LIMIT: Duration = Duration::from_millis(20);

/// Identify attempts before [`Client::connect`] reports a timeout.
const CONNECT_ATTEMPTS: u32 = 3;

/// How the client waits and identifies itself.
#[derive(Clone, Copy, Debug)]
pub struct ClientOptions {
    /// How long a request waits for its answer.
    pub timeout: Duration,
    /// The session number; `None` picks one from the clock and the process id, so a
    /// restarted host never reuses its predecessor's.
    pub session: Option<u32>,
    /// Keep every telemetry sample for [`Client::take_telemetry`] (logging), not only
    /// the latest.
    pub record: bool,
}

impl Default for ClientOptions {
    fn default() -> Self {
        Self {
            timeout: Duration::from_millis(500),
            session: None,
            record: false,
        }
    }
}

/// Frames the host dropped (a noisy line, or a board of another version).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct HostCounters {
    /// Board frames decoded.
    pub frames: u64,
    /// Board frames dropped unread.
    pub dropped: u64,
    /// References the board refused (not armed, stopped after a link loss, …).
    pub references_refused: u64,
    /// NACKs: frames of this host the board dropped unread (a corrupted line).
    pub nacks: u64,
}

/// The newest telemetry sample, with how old it is and its place in the stream, so a
/// control loop can tell a fresh sample from one it has seen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// What the board sent.
    pub telemetry: Telemetry,
    /// Samples received on this connection up to and including this one (1 for the
    /// first): unchanged between two reads means nothing new arrived.
    pub sequence: u64,
    /// Time since it was taken off the link \[s\] (the board's own clock stamps it too:
    /// `telemetry.t_us`).
    pub age: Duration,
}

/// A connection to one board.
pub struct Client<T> {
    transport: T,
    reader: BoardReader,
    session: u32,
    seq: u32,
    options: ClientOptions,
    latest: Option<Telemetry>,
    /// When the latest sample was taken off the link, and how many came before and with it.
    latest_at: Option<Instant>,
    received: u64,
    recorded: VecDeque<Telemetry>,
    counters: HostCounters,
    last_reference_refusal: Option<Rejection>,
    other_version: Option<u8>,
}

impl<T: Transport> Client<T> {
    /// Opens a session on `transport` and identifies the board.
    ///
    /// # Errors
    /// [`HostError::Incompatible`] if the board speaks another protocol version;
    /// [`HostError::Timeout`] if it does not answer; transport errors.
    pub fn connect(transport: T, options: ClientOptions) -> Result<(Self, Identity), HostError> {
        let session = options.session.unwrap_or_else(fresh_session);
        let mut client = Self {
            transport,
            reader: BoardReader::new(),
            session,
            seq: 0,
            options,
            latest: None,
            latest_at: None,
            received: 0,
            recorded: VecDeque::new(),
            counters: HostCounters::default(),
            last_reference_refusal: None,
            other_version: None,
        };
        // A board that is still starting (or was reset by the connection, as USB
        // adapters do) misses the first frame: ask again before giving up.
        let mut attempt = 0;
        let identity = loop {
            attempt += 1;
            match client.identify() {
                Err(HostError::Timeout { .. }) if attempt < CONNECT_ATTEMPTS => {}
                other => break other?,
            }
        };
        Ok((client, identity))
    }

    /// Re-opens the session and asks who the board is.
    ///
    /// # Errors
    /// As [`connect`](Self::connect).
    pub fn identify(&mut self) -> Result<Identity, HostError> {
        match self.request("identify", Request::Identify)? {
            Ack::Identity(id) if id.protocol == PROTOCOL_VERSION => Ok(id),
            Ack::Identity(id) => Err(HostError::Incompatible {
                board: id.protocol,
                host: PROTOCOL_VERSION,
            }),
            other => Err(unexpected("identify", &other)),
        }
    }

    /// Enables the drive from a zero reference.
    ///
    /// # Errors
    /// [`HostError::Rejected`] (e.g. a fault still latched), timeouts, I/O.
    pub fn arm(&mut self) -> Result<(), HostError> {
        self.done("arm", Request::Arm)
    }

    /// Stops driving (the configured safe output).
    ///
    /// # Errors
    /// Timeouts, I/O.
    pub fn disarm(&mut self) -> Result<(), HostError> {
        self.done("disarm", Request::Disarm)
    }

    /// Stops driving and brakes.
    ///
    /// # Errors
    /// Timeouts, I/O.
    pub fn brake(&mut self) -> Result<(), HostError> {
        self.done("brake", Request::Brake)
    }

    /// Clears a latched fault or a link-loss stop (stays disarmed).
    ///
    /// # Errors
    /// Timeouts, I/O.
    pub fn clear_faults(&mut self) -> Result<(), HostError> {
        self.done("clear faults", Request::ClearFaults)
    }

    /// Reads the board's fault register: what is latched, the first fault since the last
    /// clear and when, how often each latched since start-up, and the reset cause.
    ///
    /// # Errors
    /// Timeout, I/O, or an unexpected answer.
    pub fn faults(&mut self) -> Result<FaultReport, HostError> {
        match self.request("read faults", Request::ReadFaults)? {
            Ack::Faults(r) => Ok(r),
            other => Err(unexpected("read faults", &other)),
        }
    }

    /// Restarts the board (refused while the drive runs or a save is running). The board
    /// answers, then restarts; the next request re-opens the session.
    ///
    /// # Errors
    /// [`HostError::Rejected`] with the reason; timeout; I/O.
    pub fn reboot(&mut self) -> Result<(), HostError> {
        self.done("reboot", Request::Reboot)
    }

    /// Erases the board's stored parameters and restarts it on the defaults (refused while
    /// the drive runs or a save is running).
    ///
    /// # Errors
    /// As [`reboot`](Self::reboot).
    pub fn factory_reset(&mut self) -> Result<(), HostError> {
        self.done("factory reset", Request::FactoryReset)
    }

    /// Drives the bridges open loop at the duty of `torque` `[right, left]` \[N m\] at
    /// standstill (commissioning): accepted while disarmed and not faulted, clamped and
    /// time-limited by the board; repeat it faster than the board's command timeout.
    ///
    /// # Errors
    /// [`HostError::Rejected`] (armed, a fault latched, a save running), timeouts, I/O.
    pub fn open_loop(&mut self, torque: [f32; 2]) -> Result<(), HostError> {
        self.done("open loop", Request::OpenLoop { torque })
    }

    /// Keeps every telemetry sample for [`take_telemetry`](Self::take_telemetry) from now
    /// on (`true`), or only the latest (`false`, which also drops what was kept).
    pub fn record(&mut self, on: bool) {
        self.options.record = on;
        if !on {
            self.recorded.clear();
        }
    }

    /// `true` while every telemetry sample is kept ([`record`](Self::record)).
    pub fn recording(&self) -> bool {
        self.options.record
    }

    /// Reads one parameter group.
    ///
    /// # Errors
    /// Timeouts, I/O.
    pub fn get(&mut self, group: ParamGroup) -> Result<Params, HostError> {
        let what = format!("get {group:?}");
        match self.request(&what, Request::GetParams(group))? {
            Ack::Params(p) if p.group() == group => Ok(p),
            other => Err(unexpected(&what, &other)),
        }
    }

    /// Replaces one parameter group.
    ///
    /// # Errors
    /// [`HostError::Rejected`] with the field and reason if the board's builder refuses
    /// it (nothing changed on the board); timeouts, I/O.
    pub fn set(&mut self, params: Params) -> Result<(), HostError> {
        let what = format!("set {:?}", params.group());
        self.done(&what, Request::SetParams(params))
    }

    /// Saves the running parameters on the board; returns the record's generation.
    ///
    /// # Errors
    /// [`HostError::Rejected`] while the drive runs or if the store fails.
    pub fn save(&mut self) -> Result<u32, HostError> {
        // Erasing a flash sector takes up to a few seconds on the STM32F4.
        let timeout = self.options.timeout.max(Duration::from_secs(5));
        match self.request_with("save", Request::SaveParams, timeout)? {
            Ack::Saved { generation } => Ok(generation),
            other => Err(unexpected("save", &other)),
        }
    }

    /// Sends a wheel-speed reference w_d `[right, left]` [rad/s] with its derivative
    /// [rad/s²]. Not acknowledged: call it at the command rate, faster than the board's
    /// command timeout. A refusal shows in [`counters`](Self::counters) and
    /// [`last_reference_refusal`](Self::last_reference_refusal).
    ///
    /// # Errors
    /// [`HostError::Encode`] for a NaN or infinite value; I/O.
    pub fn write(&mut self, w_ref: [f32; 2], w_ref_dot: [f32; 2]) -> Result<(), HostError> {
        self.send("reference", Request::Reference { w_ref, w_ref_dot })
            .map(|_| ())
    }

    /// Takes in what has arrived without waiting and returns the newest telemetry sample
    /// with its age and sequence number (`None` before the first). The same sample comes
    /// back, older, until a new one arrives: compare `sequence`.
    ///
    /// # Errors
    /// [`HostError::Incompatible`] if the board speaks another version; I/O.
    pub fn read(&mut self) -> Result<Option<Sample>, HostError> {
        for answer in self.pump(Duration::ZERO)? {
            self.note_stray(answer);
        }
        Ok(self
            .latest
            .zip(self.latest_at)
            .map(|(telemetry, at)| Sample {
                telemetry,
                sequence: self.received,
                age: at.elapsed(),
            }))
    }

    /// An answer nobody waits for: a refused reference (references are not waited for).
    fn note_stray(&mut self, answer: BoardMessage) {
        if let BoardMessage::Rejected { reason, .. } = answer {
            self.counters.references_refused += 1;
            self.last_reference_refusal = Some(reason);
        }
    }

    /// Waits up to `timeout` for the next telemetry sample.
    ///
    /// # Errors
    /// [`HostError::Timeout`] if none comes; I/O.
    pub fn next_telemetry(&mut self, timeout: Duration) -> Result<Telemetry, HostError> {
        self.latest = None;
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            self.pump(left.min(Duration::from_millis(20)))?;
            if let Some(t) = self.latest {
                return Ok(t);
            }
            if left.is_zero() {
                return Err(HostError::Timeout {
                    what: "telemetry".to_owned(),
                    ms: timeout.as_millis(),
                });
            }
        }
    }

    /// Every sample received since the last call (with `ClientOptions::record`).
    pub fn take_telemetry(&mut self) -> Vec<Telemetry> {
        self.recorded.drain(..).collect()
    }

    /// Frames and refusals counted on this side.
    pub fn counters(&self) -> HostCounters {
        self.counters
    }

    /// The reason the board gave for the last refused reference.
    pub fn last_reference_refusal(&self) -> Option<&Rejection> {
        self.last_reference_refusal.as_ref()
    }

    /// This client's session number.
    pub fn session(&self) -> u32 {
        self.session
    }

    /// The transport (to inject bytes in tests).
    pub fn transport_mut(&mut self) -> &mut T {
        &mut self.transport
    }

    /// Ends the client, returning its transport (a host restart in tests).
    pub fn into_transport(self) -> T {
        self.transport
    }
}

/// A session number from the wall clock and the process id: different at every start.
fn fresh_session() -> u32 {
    let nanos = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_nanos())
        .unwrap_or(0);
    #[allow(clippy::cast_possible_truncation)] // mixing bits, truncation intended
    let mixed = (nanos as u64) ^ (u64::from(std::process::id()) << 32);
    #[allow(clippy::cast_possible_truncation)]
    let folded = (mixed ^ (mixed >> 32)) as u32;
    folded
}
