//! Requests → drive, drive → answers and telemetry.

use ndo_smc_protocol::link::{
    Ack, BoardMessage, DriveState, FaultFlags, Identity, LinkCounters, PROTOCOL_VERSION,
    ParamsSource, Reason, Rejection, Request, ResetCause, Telemetry,
};

use super::prepared::{reason, telemetry_every};
use super::{Answer, Deferred, FaultLog, Prepared, Settings, apply_group, group_of};
use crate::{AppConfig, AppError, AppState, Command, Fault, Hardware, Mode, Side, TickRecord};

/// Fixed facts about the board, for `Identify`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BoardInfo {
    /// Board name (at most 24 bytes).
    pub board: &'static str,
    /// Firmware version (at most 16 bytes).
    pub firmware: &'static str,
    /// Control rate \[Hz\].
    pub control_hz: u32,
}

/// The drive and everything the link needs around it.
#[derive(Clone, Debug)]
pub struct Service {
    settings: Settings,
    config: AppConfig<f32>,
    state: AppState<f32>,
    info: BoardInfo,
    source: ParamsSource,
    start_faults: FaultFlags,
    fault_log: FaultLog,
    /// A save was handed to the caller and its result is not in yet.
    saving: bool,
    /// A parameter change was handed out with [`Deferred::Apply`] and is not adopted yet.
    applying: bool,
    /// A NACK went out since the last readable frame: further dropped frames get none.
    nacked: bool,
    every: u32,
    decimation: u32,
    /// The last reference was refused: further refusals go unanswered until one is
    /// taken, so a host streaming references to a stopped drive does not get one answer
    /// per reference on the line (the telemetry's state says why).
    refusing_references: bool,
}

impl Service {
    /// Starts the drive with `stored` settings if the store had valid ones that the
    /// configuration builder accepts, otherwise with `defaults` (and the
    /// [`FaultFlags::DEFAULT_PARAMS`] flag). `source` says what the store held;
    /// `start_faults` carries the board's start-up flags (watchdog reset, crystal).
    ///
    /// # Errors
    /// [`AppError`] if the defaults themselves are invalid (a build error).
    pub fn start(
        stored: Option<(Settings, u32)>,
        blank: bool,
        defaults: &Settings,
        info: BoardInfo,
        start_faults: FaultFlags,
        counts: crate::Wheels<u16>,
        now_us: u32,
    ) -> Result<Self, AppError> {
        let candidate = stored.and_then(|(s, generation)| {
            let config = AppConfig::new(&s.params).ok()?;
            telemetry_every(info.control_hz, s.telemetry_hz).ok()?;
            Some((s, config, generation))
        });
        let (settings, config, source) = match candidate {
            Some((s, config, generation)) => (s, config, ParamsSource::Stored { generation }),
            None => {
                let source = match (stored, blank) {
                    (Some(_), _) => ParamsSource::DefaultsInvalid,
                    (None, true) => ParamsSource::DefaultsBlank,
                    (None, false) => ParamsSource::DefaultsCorrupt,
                };
                (*defaults, AppConfig::new(&defaults.params)?, source)
            }
        };
        let start_faults = if matches!(source, ParamsSource::Stored { .. }) {
            start_faults
        } else {
            start_faults.with(FaultFlags::DEFAULT_PARAMS)
        };
        // The defaults' telemetry rate is a build constant; fall back to every tick's
        // 50th if even that does not divide (checked at build time on the board).
        let every = telemetry_every(info.control_hz, settings.telemetry_hz).unwrap_or(1);
        Ok(Self {
            state: AppState::new(&config, counts, now_us),
            settings,
            config,
            info,
            source,
            start_faults,
            fault_log: FaultLog::default(),
            saving: false,
            applying: false,
            nacked: false,
            every,
            decimation: 0,
            refusing_references: false,
        })
    }

    /// The answer to a frame the receiver dropped unread: a NACK naming why, for the
    /// first dropped frame after a readable one (a burst of noise gets one NACK).
    pub fn dropped(&mut self, error: ndo_smc_protocol::link::LinkError) -> Option<BoardMessage> {
        if self.nacked {
            return None;
        }
        self.nacked = true;
        Some(BoardMessage::Nack(error))
    }

    /// A readable frame arrived (a request, or one the session rule refused): the next
    /// dropped frame is answered again.
    pub fn readable(&mut self) {
        self.nacked = false;
    }

    /// Carries out one admitted request (see `ndo_smc_protocol::link::Receiver`).
    pub fn handle(&mut self, seq: u32, request: Request) -> Answer {
        self.readable();
        let done = || {
            Answer::Reply(BoardMessage::Ack {
                seq,
                ack: Ack::Done,
            })
        };
        let refuse = |reason| Answer::Reply(BoardMessage::Rejected { seq, reason });
        match request {
            Request::Reference { w_ref, w_ref_dot } => {
                let command = Command::Reference {
                    w_ref: w_ref.into(),
                    w_ref_dot: w_ref_dot.into(),
                };
                match self.config.command(&mut self.state, command) {
                    Ok(()) => {
                        self.refusing_references = false;
                        Answer::Silent
                    }
                    Err(_) if self.refusing_references => Answer::Silent,
                    Err(r) => {
                        self.refusing_references = true;
                        refuse(Rejection::WrongState(reason(&r)))
                    }
                }
            }
            Request::Identify => Answer::Reply(BoardMessage::Ack {
                seq,
                ack: Ack::Identity(self.identity()),
            }),
            Request::Arm | Request::OpenLoop { .. } if self.saving => refuse(
                Rejection::WrongState(reason(&"a parameter save is running (wait for its answer)")),
            ),
            Request::Arm | Request::Disarm | Request::Brake | Request::ClearFaults => {
                let command = match request {
                    Request::Arm => Command::Arm,
                    Request::Disarm => Command::Disarm,
                    Request::Brake => Command::Brake,
                    _ => Command::ClearFaults,
                };
                match self.config.command(&mut self.state, command) {
                    Ok(()) => {
                        if command == Command::ClearFaults {
                            self.fault_log.cleared();
                        }
                        done()
                    }
                    Err(r) => refuse(Rejection::WrongState(reason(&r))),
                }
            }
            Request::OpenLoop { torque } => {
                match self.config.command(
                    &mut self.state,
                    Command::OpenLoop {
                        torque: torque.into(),
                    },
                ) {
                    Ok(()) => done(),
                    Err(r) => refuse(Rejection::WrongState(reason(&r))),
                }
            }
            Request::ReadFaults => Answer::Reply(BoardMessage::Ack {
                seq,
                ack: Ack::Faults(self.fault_log.report(self.latched_now())),
            }),
            Request::GetParams(group) => Answer::Reply(BoardMessage::Ack {
                seq,
                ack: Ack::Params(group_of(&self.settings, group)),
            }),
            // `serve_requests` holds a second change back; a caller without that rule
            // gets a refusal rather than a candidate built on settings about to change.
            Request::SetParams(_) if self.applying => refuse(Rejection::WrongState(reason(
                &"a parameter change is being applied (wait for its answer)",
            ))),
            Request::SetParams(params) => {
                let candidate = confirm_rule(&self.settings, apply_group(&self.settings, &params));
                self.applying = true;
                Answer::Defer(Deferred::Apply { seq, candidate })
            }
            Request::SaveParams => {
                if let Some(why) = self.not_idle() {
                    refuse(Rejection::WrongState(reason(&format_args!("saving {why}"))))
                } else {
                    self.saving = true;
                    Answer::Defer(Deferred::Save {
                        seq,
                        settings: self.settings,
                    })
                }
            }
            Request::Reboot | Request::FactoryReset => {
                let erase = request == Request::FactoryReset;
                let what = if erase { "factory reset" } else { "reboot" };
                match self.not_idle() {
                    Some(why) => {
                        refuse(Rejection::WrongState(reason(&format_args!("{what} {why}"))))
                    }
                    None => Answer::Defer(Deferred::Restart {
                        ack: BoardMessage::Ack {
                            seq,
                            ack: Ack::Done,
                        },
                        erase,
                    }),
                }
            }
        }
    }

    /// Why the board may not stall for the store or restart now, if it may not: the
    /// bridges driven (running, or holding zero after a link loss), or a save running.
    fn not_idle(&self) -> Option<&'static str> {
        if self.config.drives(&self.state) {
            Some("while the drive runs (disarm first)")
        } else if self.saving {
            Some("while a save is running")
        } else if self.applying {
            Some("while a parameter change is being applied")
        } else {
            None
        }
    }

    /// Whether `request` must wait for the pending parameter change (one handed out with
    /// [`Deferred::Apply`] and not adopted yet): the requests that read or change the
    /// settings, so that they see the change as they did when it was adopted at once.
    /// Commands, references and `ReadFaults` never wait.
    pub fn holds(&self, request: &Request) -> bool {
        self.applying
            && matches!(
                request,
                Request::SetParams(_)
                    | Request::GetParams(_)
                    | Request::Identify
                    | Request::SaveParams
                    | Request::Reboot
                    | Request::FactoryReset
            )
    }

    /// A parameter change is handed out and not adopted yet.
    pub fn applying(&self) -> bool {
        self.applying
    }

    /// Adopts the change that [`Deferred::Apply`] handed out, built by [`Prepared::build`]
    /// (`result`), and gives the answer to request `seq`: `Done`, or `Invalid` with the
    /// build's reason and nothing changed. Only the cheap part: the observer's retune (no
    /// bump in the law's output) and the swap. Never fails.
    pub fn adopt_prepared(&mut self, seq: u32, result: Result<Prepared, Reason>) -> BoardMessage {
        self.applying = false;
        match result {
            Ok(prepared) => {
                self.state.retune(&self.config, &prepared.config);
                self.config = prepared.config;
                self.settings = prepared.settings;
                self.every = prepared.every;
                BoardMessage::Ack {
                    seq,
                    ack: Ack::Done,
                }
            }
            Err(why) => BoardMessage::Rejected {
                seq,
                reason: Rejection::Invalid(why),
            },
        }
    }

    /// [`Prepared::build`] and [`Service::adopt_prepared`] at once, for callers with no
    /// second context (the host's simulated boards, tests): the answer to the `SetParams`
    /// that gave [`Deferred::Apply`] `{ seq, candidate }`.
    pub fn apply_now(&mut self, seq: u32, candidate: &Settings) -> BoardMessage {
        let result = Prepared::build(candidate, self.info.control_hz);
        self.adopt_prepared(seq, result)
    }

    /// The answer to a save the caller carried out (`result`: the generation written,
    /// or the store's error text).
    pub fn saved(seq: u32, result: Result<u32, super::StoreError>) -> BoardMessage {
        match result {
            Ok(generation) => BoardMessage::Ack {
                seq,
                ack: Ack::Saved { generation },
            },
            Err(e) => BoardMessage::Rejected {
                seq,
                reason: Rejection::Store(reason(&e)),
            },
        }
    }

    /// The board last reset for `cause` (read from its reset register at start-up; a
    /// simulated board leaves it unknown): reported by `ReadFaults`.
    #[must_use]
    pub fn with_reset_cause(mut self, cause: ResetCause) -> Self {
        self.fault_log = FaultLog::new(cause);
        self
    }

    /// One control period. Never fails.
    pub fn tick<H: Hardware>(&mut self, hw: &mut H) -> TickRecord {
        let record = self.config.tick(&mut self.state, hw, None);
        self.fault_log
            .note(self.faults(&record), self.state.now_us());
        record
    }

    /// What the telemetry's flags say now, from the drive's state between ticks.
    fn latched_now(&self) -> FaultFlags {
        self.flags(self.state.mode(), self.state.link_lost())
    }

    /// The telemetry of `record` if this tick is one the telemetry rate samples.
    /// `link` carries the board's counters.
    pub fn telemetry(&mut self, record: &TickRecord, link: LinkCounters) -> Option<Telemetry> {
        self.decimation += 1;
        if self.decimation < self.every {
            return None;
        }
        self.decimation = 0;
        Some(self.sample(record, link))
    }

    /// The telemetry sample of `record` (undecimated).
    pub fn sample(&self, record: &TickRecord, link: LinkCounters) -> Telemetry {
        let now = self.state.now_us();
        let age_ms = self.state.reference().age_us(now) / 1000;
        Telemetry {
            t_us: now,
            state: match record.mode {
                Mode::Running => DriveState::Running,
                Mode::Faulted(_) => DriveState::Faulted,
                Mode::Disarmed if record.link_lost => DriveState::LinkLost,
                Mode::Disarmed => DriveState::Disarmed,
                Mode::OpenLoop => DriveState::OpenLoop,
            },
            faults: self.faults(record),
            w: record.w.into(),
            counts: self.state.counts().into(),
            w_ref: record.w_ref.into(),
            torque: record.torque.into(),
            duty: record.duty.into(),
            d_hat: record.d_hat.into(),
            s: record.s.into(),
            command_age_ms: u16::try_from(age_ms).unwrap_or(u16::MAX),
            link,
        }
    }

    fn faults(&self, record: &TickRecord) -> FaultFlags {
        self.flags(record.mode, record.link_lost)
    }

    /// The start-up flags with the fault of `mode` and the link-loss stop.
    fn flags(&self, mode: Mode, link_lost: bool) -> FaultFlags {
        let mut f = self.start_faults;
        if let Mode::Faulted(fault) = mode {
            f = f.with(flag_of(fault));
        }
        if link_lost {
            f = f.with(FaultFlags::LINK_LOST);
        }
        f
    }

    fn identity(&self) -> Identity {
        let mut firmware = heapless::String::new();
        let _ = firmware.push_str(self.info.firmware);
        let mut board = heapless::String::new();
        let _ = board.push_str(self.info.board);
        Identity {
            protocol: PROTOCOL_VERSION,
            firmware,
            board,
            control_hz: self.info.control_hz,
            telemetry_hz: self.settings.telemetry_hz,
            params: self.source,
            faults: self.start_faults,
        }
    }

    /// The running settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// The drive's state.
    pub fn state(&self) -> &AppState<f32> {
        &self.state
    }

    /// Where the settings come from (start-up, or the last successful save).
    pub fn source(&self) -> ParamsSource {
        self.source
    }

    /// The save handed out with [`Deferred::Save`] is done: `Ok(generation)` if the store
    /// now holds the running settings (and `Identify` says so, not the defaults the board
    /// started with), `Err(())` if it failed. `Arm` is accepted again.
    pub fn save_finished(&mut self, result: Result<u32, ()>) {
        self.saving = false;
        if let Ok(generation) = result {
            self.source = ParamsSource::Stored { generation };
        }
    }
}

/// `candidate` (the running settings `old` with one group replaced) with
/// `encoder.polarity_confirmed` cleared where a `motor.invert` or `encoder.invert` changed
/// and the same request did not set the flag itself: a confirmation holds for the wiring
/// it was made with. Commissioning clears the flag first, then sends the new
/// `encoder.invert` with the flag set. (Not applied when the store's record is read: that
/// was saved as one whole.)
pub fn confirm_rule(old: &Settings, mut candidate: Settings) -> Settings {
    let (o, c) = (&old.params, &mut candidate.params);
    let rewired = o.motor.invert != c.motor.invert || o.encoder.invert != c.encoder.invert;
    if rewired && o.encoder.polarity_confirmed == c.encoder.polarity_confirmed {
        c.encoder.polarity_confirmed = false;
    }
    candidate
}

/// The telemetry bit of `fault`.
fn flag_of(fault: Fault) -> u16 {
    match fault {
        Fault::OverSpeed(Side::Right) => FaultFlags::OVER_SPEED_RIGHT,
        Fault::OverSpeed(Side::Left) => FaultFlags::OVER_SPEED_LEFT,
        Fault::EncoderStale(Side::Right) => FaultFlags::ENCODER_STALE_RIGHT,
        Fault::EncoderStale(Side::Left) => FaultFlags::ENCODER_STALE_LEFT,
        Fault::Direction(Side::Right) => FaultFlags::DIRECTION_RIGHT,
        Fault::Direction(Side::Left) => FaultFlags::DIRECTION_LEFT,
        Fault::Timing => FaultFlags::TIMING,
    }
}
