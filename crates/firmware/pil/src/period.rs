//! `<image> period <output>`: the board's control period with the two-way link on, as
//! the STM32F405 image's control interrupt runs it (`board-stm32f405/src/main.rs`,
//! `control_period`): the queued requests through `ndo_smc_app::link::Service::handle`
//! (answers queued), one `Service::tick`, then `Service::telemetry` (a sample queued on
//! the periods the telemetry rate picks). Plus the frame encoding of the largest
//! telemetry sample, which the board does in its idle task.
//!
//! Each window lies between the probe markers; for every window the output file gets
//! three little-endian words: its [`Window`] kind, the `Done` answers it produced, and
//! whether it built a telemetry sample (or, for the encoding, whether the frame had
//! the largest telemetry frame's length). The host (`pil-host/src/period.rs`) groups
//! the plugin's counts by kind and checks the words.

use crate::drive::SimDrive;
use crate::probe::measure;
use crate::semihost::{HostError, HostFile, Mode};
use heapless::spsc::{Consumer, Producer, Queue};
use ndo_smc_app::Hardware as _;
use ndo_smc_app::TickRecord;
use ndo_smc_app::link::{Answer, BoardInfo, Service, Settings, group_of};
use ndo_smc_protocol::link::{
    Ack, BoardMessage, DriveState, FaultFlags, Incoming, LinkCounters, ParamGroup, Request,
    TELEMETRY_WIRE_MAX, Telemetry, encode_board,
};

/// The board's request queue (`REQUEST_QUEUE` = 8 slots, 7 usable).
pub const REQUEST_QUEUE: usize = 8;
/// The board's outgoing queue (`OUTGOING_QUEUE`).
pub const OUTGOING_QUEUE: usize = 8;
/// The board's control rate \[Hz\].
const CONTROL_HZ: u32 = 1000;
/// The highest telemetry rate \[Hz\]: a sample every second period.
const TELEMETRY_HZ: u16 = 500;
/// Streaming periods measured (a reference queued in each).
const STREAMING_PERIODS: u32 = 200;

/// What a window holds (the first word of its output record).
#[derive(Clone, Copy)]
#[repr(u32)]
enum Window {
    /// One period with one `Reference` request queued: handle, tick, telemetry.
    Streaming = 0,
    /// One `SetParams` request alone through `Service::handle` (runs `AppConfig::new`).
    SetParams = 1,
    /// One period with a full request queue (7 `SetParams` of one group), tick, telemetry.
    FullQueue = 2,
    /// `encode_board` of the largest telemetry sample (the board's idle task).
    EncodeTelemetry = 3,
}

/// From the control task to the transmitter, as on the board (`link::Outgoing`; a
/// save is never requested here).
pub enum Outgoing {
    /// A frame to send.
    Message(BoardMessage),
    /// A save to carry out.
    Save,
}

/// Why a period run stopped.
pub enum PeriodError {
    /// A host file.
    Host(HostError),
    /// `Service::start` rejected the board's defaults.
    Config,
}

impl From<HostError> for PeriodError {
    fn from(e: HostError) -> Self {
        Self::Host(e)
    }
}

impl PeriodError {
    /// A short text for the console.
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::Host(h) => h.as_str(),
            Self::Config => "Service::start rejected the board's default settings",
        }
    }
}

/// Runs every window; returns how many were measured.
pub fn run(output: &str) -> Result<u32, PeriodError> {
    let mut dst = HostFile::open(output, Mode::WriteBinary)?;
    let (mut service, mut sim) = drive()?;
    let mut requests: Queue<Incoming, REQUEST_QUEUE> = Queue::new();
    let mut outgoing: Queue<Outgoing, OUTGOING_QUEUE> = Queue::new();
    let (mut requests_out, mut requests_in) = requests.split();
    let (mut out, mut transmitted) = outgoing.split();
    let mut seq = 0u32;
    let mut next_seq = || {
        seq = seq.wrapping_add(1);
        seq
    };
    let mut windows = 0u32;
    let mut record = |dst: &mut HostFile, w: Window, done: u32, flag: bool| {
        windows += 1;
        write_words(dst, &[w as u32, done, u32::from(flag)])
    };

    // Armed and streaming references: the ordinary running period.
    let _ = service.handle(next_seq(), Request::Arm);
    for i in 0..STREAMING_PERIODS {
        #[allow(clippy::cast_precision_loss)] // i < 200
        let w = 2.0 + 0.01 * i as f32;
        let reference = Request::Reference {
            w_ref: [w, -w],
            w_ref_dot: [0.5, -0.5],
        };
        let _ = requests_out.enqueue(incoming(next_seq(), reference));
        sim.advance();
        let (done, sampled) = measure((), |()| {
            control_period(
                &mut service,
                &mut sim,
                &mut requests_in,
                &mut out,
                LinkCounters::default(),
                |_| {},
            )
        });
        drain(&mut transmitted);
        record(&mut dst, Window::Streaming, done, sampled)?;
    }

    // Each group's SetParams on its own, with the running values (accepted, so the
    // whole adoption runs: AppConfig::new and the observer's retune).
    for group in ParamGroup::ALL {
        let request = Request::SetParams(group_of(service.settings(), group));
        let s = next_seq();
        let answer = measure(request, |r| service.handle(s, r));
        record(
            &mut dst,
            Window::SetParams,
            u32::from(is_done(&answer)),
            false,
        )?;
    }

    // A full request queue of one group's SetParams, in two consecutive periods (one of
    // them samples the telemetry at 500 Hz).
    for group in ParamGroup::ALL {
        for _ in 0..2 {
            let params = group_of(service.settings(), group);
            while requests_out
                .enqueue(incoming(next_seq(), Request::SetParams(params)))
                .is_ok()
            {}
            sim.advance();
            let (done, sampled) = measure((), |()| {
                control_period(
                    &mut service,
                    &mut sim,
                    &mut requests_in,
                    &mut out,
                    LinkCounters::default(),
                    |_| {},
                )
            });
            drain(&mut transmitted);
            record(&mut dst, Window::FullQueue, done, sampled)?;
        }
    }

    // The largest telemetry frame (every varint at its longest).
    let message = BoardMessage::Telemetry(largest_telemetry());
    let frame = measure(&message, encode_board);
    let full = frame.is_ok_and(|f| f.len() == TELEMETRY_WIRE_MAX);
    record(&mut dst, Window::EncodeTelemetry, 0, full)?;
    Ok(windows)
}

/// The link service on the board's defaults (1 kHz, telemetry at 500 Hz) and a
/// simulated drive at rest, disarmed.
pub fn drive() -> Result<(Service, SimDrive), PeriodError> {
    let mut settings = Settings::defaults(1.0 / CONTROL_HZ as f32);
    settings.telemetry_hz = TELEMETRY_HZ;
    let mut sim = SimDrive::new(&settings.params);
    let info = BoardInfo {
        board: "stm32f405-pil",
        firmware: "0.1.0",
        control_hz: CONTROL_HZ,
    };
    let service = Service::start(
        None,
        true,
        &settings,
        info,
        FaultFlags(0),
        sim.read_encoders(),
        sim.now_us(),
    )
    .map_err(|_| PeriodError::Config)?;
    Ok((service, sim))
}

/// The board's control period (`control_period` in the board's `main.rs`, without the
/// watchdog feed); hands the tick's record to `keep`; returns the `Done` answers
/// queued and whether a telemetry sample was built. Out of line, so that the window holds one call.
#[inline(never)]
pub fn control_period(
    service: &mut Service,
    hw: &mut SimDrive,
    requests_in: &mut Consumer<'_, Incoming, REQUEST_QUEUE>,
    out: &mut Producer<'_, Outgoing, OUTGOING_QUEUE>,
    link: LinkCounters,
    mut keep: impl FnMut(&TickRecord),
) -> (u32, bool) {
    let mut done = 0u32;
    while let Some(incoming) = requests_in.dequeue() {
        let next = match incoming {
            Incoming::Request { seq, request } => match service.handle(seq, request) {
                Answer::Reply(message) => {
                    done += u32::from(matches!(message, BoardMessage::Ack { ack: Ack::Done, .. }));
                    Some(Outgoing::Message(message))
                }
                Answer::Silent => None,
                Answer::Save { .. } => Some(Outgoing::Save),
            },
            Incoming::Refused { seq, reason } => {
                Some(Outgoing::Message(BoardMessage::Rejected { seq, reason }))
            }
            Incoming::Dropped(_) => None,
        };
        if let Some(next) = next {
            let _ = out.enqueue(next);
        }
    }
    let record = service.tick(hw);
    let sample = service.telemetry(&record, link);
    let sampled = sample.is_some();
    // A full outgoing queue drops the sample, as on the board (counted there).
    if let Some(t) = sample {
        let _ = out.enqueue(Outgoing::Message(BoardMessage::Telemetry(t)));
    }
    keep(&record);
    (done, sampled)
}

/// What the transmitter would send (not measured: the board's idle task).
pub fn drain(transmitted: &mut Consumer<'_, Outgoing, OUTGOING_QUEUE>) {
    while let Some(next) = transmitted.dequeue() {
        if let Outgoing::Message(m) = next {
            core::hint::black_box(encode_board(&m).is_ok());
        }
    }
}

fn incoming(seq: u32, request: Request) -> Incoming {
    Incoming::Request { seq, request }
}

fn is_done(answer: &Answer) -> bool {
    matches!(
        answer,
        Answer::Reply(BoardMessage::Ack { ack: Ack::Done, .. })
    )
}

/// A sample with every varint at its longest (the protocol's `TELEMETRY_WIRE_MAX`).
fn largest_telemetry() -> Telemetry {
    Telemetry {
        t_us: u32::MAX,
        state: DriveState::LinkLost,
        faults: FaultFlags(u16::MAX),
        w: [f32::MAX; 2],
        counts: [u16::MAX; 2],
        w_ref: [-1.0; 2],
        torque: [1.0; 2],
        duty: [1.0; 2],
        d_hat: [1.0; 2],
        s: [1.0; 2],
        command_age_ms: u16::MAX,
        link: LinkCounters {
            accepted: u32::MAX,
            dropped: u32::MAX,
            refused: u32::MAX,
            queue_full: u32::MAX,
            telemetry_dropped: u32::MAX,
        },
    }
}

fn write_words(dst: &mut HostFile, words: &[u32; 3]) -> Result<(), HostError> {
    let mut buf = [0u8; 12];
    let (chunks, _) = buf.as_chunks_mut::<4>();
    for (c, w) in chunks.iter_mut().zip(words) {
        *c = w.to_le_bytes();
    }
    dst.write_all(&buf)
}
