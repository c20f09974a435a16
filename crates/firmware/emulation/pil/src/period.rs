//! `<image> period <output>`: the board's control period with the two-way link on, as
//! the STM32F405 image's control interrupt runs it: `ndo_smc_app::link::swap_prepared`
//! (a parameter change the idle task built, adopted and answered), then
//! `ndo_smc_app::link::control_period` (the queued requests under the bounded-work rule:
//! a `SetParams` handed to the idle task, the requests that read the settings held until
//! it is adopted, answers queued; one `Service::tick`; `Service::telemetry`, a sample
//! queued on the periods the telemetry rate picks). Plus what the board does in its idle
//! task: the build of a `SetParams` candidate (`Built::new`: `AppConfig::new`) and the
//! frame encoding of the largest telemetry sample.
//!
//! Each window lies between the probe markers; for every window the output file gets
//! three little-endian words: its [`Window`] kind, the answers it produced (for `Build`:
//! whether the build succeeded; for `Swap` and `FullQueue`: the `Done` answers), and
//! whether it built a telemetry sample (or, for the encoding, whether the frame had the
//! largest telemetry frame's length). Between windows the image does the idle task's
//! part unmeasured ([`drain`]: answers encoded, changes built into the slot). The host (`pil-host/src/period.rs`) groups the plugin's counts by kind and
//! checks the words.

use crate::drive::SimDrive;
use crate::probe::measure;
use crate::semihost::{HostError, HostFile, Mode};
use heapless::spsc::{Consumer, Producer, Queue};
use ndo_smc_app::Hardware as _;
use ndo_smc_app::link::{
    Answer, BoardInfo, Built, Deferred, Outgoing, Period, Service, Settings, group_of,
    swap_prepared,
};
use ndo_smc_protocol::link::{
    Ack, BoardMessage, FaultFlags, Incoming, LinkCounters, ParamGroup, Request, TELEMETRY_WIRE_MAX,
    Telemetry, encode_board,
};

/// The board's request queue (`REQUEST_QUEUE` = 8 slots, 7 usable).
pub const REQUEST_QUEUE: usize = 8;
/// The board's outgoing queue (`OUTGOING_QUEUE`).
pub const OUTGOING_QUEUE: usize = 8;
/// The board's slot for a built parameter change (`BUILT_SLOT`: 2 slots, 1 usable).
pub const BUILT_SLOT: usize = 2;
/// The board's three queues, sized as its `main.rs` sizes them.
pub struct Queues {
    requests: Queue<Incoming, REQUEST_QUEUE>,
    outgoing: Queue<Outgoing, OUTGOING_QUEUE>,
    built: Queue<Built, BUILT_SLOT>,
}

/// Both ends of each of the board's queues.
pub struct Ends<'q> {
    /// Where the UART task queues requests.
    pub requests_out: Producer<'q, Incoming, REQUEST_QUEUE>,
    /// Where the control task takes them.
    pub requests_in: Consumer<'q, Incoming, REQUEST_QUEUE>,
    /// Where the control task queues answers and work for the idle task.
    pub out: Producer<'q, Outgoing, OUTGOING_QUEUE>,
    /// Where the idle task (the transmitter) takes them.
    pub transmitted: Consumer<'q, Outgoing, OUTGOING_QUEUE>,
    /// Where the idle task puts a built change.
    pub built_in: Producer<'q, Built, BUILT_SLOT>,
    /// Where the control task takes it.
    pub built_out: Consumer<'q, Built, BUILT_SLOT>,
}

impl Queues {
    /// Three empty queues.
    pub const fn new() -> Self {
        Self {
            requests: Queue::new(),
            outgoing: Queue::new(),
            built: Queue::new(),
        }
    }

    /// Their ends.
    pub fn split(&mut self) -> Ends<'_> {
        let (requests_out, requests_in) = self.requests.split();
        let (out, transmitted) = self.outgoing.split();
        let (built_in, built_out) = self.built.split();
        Ends {
            requests_out,
            requests_in,
            out,
            transmitted,
            built_in,
            built_out,
        }
    }
}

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
    /// The idle task's build of one `SetParams` candidate (`Built::new`: the telemetry
    /// rule and `AppConfig::new`).
    Build = 1,
    /// One of the 8 periods that work off a full request queue of `SetParams` of one
    /// group: the change built since the last period swapped in and answered (not in the
    /// first), the next handed out (not in the last), tick, telemetry.
    FullQueue = 2,
    /// `encode_board` of the largest telemetry sample (the board's idle task).
    EncodeTelemetry = 3,
    /// A full request queue of one `SetParams` and six light requests (`Identify`,
    /// `GetParams`, which wait for the change): the first period hands the `SetParams`
    /// out, the second swaps it in and answers it and as many light requests as the
    /// outgoing queue has room for (five), the third the last one; tick, telemetry.
    Mixed = 4,
    /// The period after a `Build`: the change swapped in and answered, tick, telemetry.
    Swap = 5,
}

/// Light requests queued behind the `SetParams` of a [`Window::Mixed`] queue.
const LIGHT: u32 = REQUEST_QUEUE as u32 - 2;

/// Why a period run stopped.
pub enum PeriodError {
    /// A host file.
    Host(HostError),
    /// `Service::start` rejected the board's defaults.
    Config,
    /// `Service::handle(SetParams)` answered without handing out the change.
    NotHandedOut,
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
            Self::NotHandedOut => "Service::handle(SetParams) did not hand out the change",
        }
    }
}

/// Runs every window; returns how many were measured.
pub fn run(output: &str) -> Result<u32, PeriodError> {
    let mut dst = HostFile::open(output, Mode::WriteBinary)?;
    let (mut service, mut sim) = drive()?;
    let mut queues = Queues::new();
    let mut q = queues.split();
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
        let _ = q.requests_out.enqueue(incoming(next_seq(), reference));
        let (sampled, drained) = period(&mut service, &mut sim, &mut q);
        let answered = drained.answers;
        record(&mut dst, Window::Streaming, answered, sampled)?;
    }

    // Each group's SetParams on its own, with the running values (accepted, so the
    // whole adoption runs): the idle task's build of the candidate, then the period that
    // swaps it in (the observer's retune, the copy, the answer).
    for group in ParamGroup::ALL {
        let request = Request::SetParams(group_of(service.settings(), group));
        let s = next_seq();
        let Answer::Defer(Deferred::Apply { seq, candidate }) = service.handle(s, request) else {
            return Err(PeriodError::NotHandedOut);
        };
        let prepared = measure(&candidate, |c| Built::new(seq, c, CONTROL_HZ));
        record(
            &mut dst,
            Window::Build,
            u32::from(prepared.result.is_ok()),
            false,
        )?;
        let _ = q.built_in.enqueue(prepared);
        let (sampled, drained) = period(&mut service, &mut sim, &mut q);
        let done = drained.done;
        record(&mut dst, Window::Swap, done, sampled)?;
    }

    // A full request queue of one group's SetParams, worked off one per period.
    for group in ParamGroup::ALL {
        let params = group_of(service.settings(), group);
        while q
            .requests_out
            .enqueue(incoming(next_seq(), Request::SetParams(params)))
            .is_ok()
        {}
        while q.requests_in.ready() || service.applying() {
            let (sampled, drained) = period(&mut service, &mut sim, &mut q);
            let done = drained.done;
            record(&mut dst, Window::FullQueue, done, sampled)?;
        }
    }

    // A full request queue of one SetParams and light requests behind it.
    for group in ParamGroup::ALL {
        let params = group_of(service.settings(), group);
        let _ = q
            .requests_out
            .enqueue(incoming(next_seq(), Request::SetParams(params)));
        for i in 0..LIGHT {
            let light = if i % 2 == 0 {
                Request::Identify
            } else {
                Request::GetParams(group)
            };
            let _ = q.requests_out.enqueue(incoming(next_seq(), light));
        }
        while q.requests_in.ready() || service.applying() {
            let (sampled, drained) = period(&mut service, &mut sim, &mut q);
            let answered = drained.answers;
            record(&mut dst, Window::Mixed, answered, sampled)?;
        }
    }

    // The largest telemetry frame (every varint at its longest).
    let message = BoardMessage::Telemetry(Telemetry::longest());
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

/// The board's control period (`ndo_smc_app::link::swap_prepared`, then
/// `ndo_smc_app::link::control_period`, as the board's `main.rs` calls them, without the
/// watchdog feed; the link counters are zero); returns
/// whether a telemetry sample was built. Out of line, so that the window holds one call;
/// it returns only the flag, as the board uses only one (materialising the whole
/// [`Period`] with its tick record for `black_box` would add a copy the board does not
/// make).
#[inline(never)]
pub fn control_period(
    service: &mut Service,
    hw: &mut SimDrive,
    requests_in: &mut Consumer<'_, Incoming, REQUEST_QUEUE>,
    out: &mut Producer<'_, Outgoing, OUTGOING_QUEUE>,
    built: &mut Consumer<'_, Built, BUILT_SLOT>,
) -> bool {
    swap_prepared(service, built, out);
    let period: Period =
        ndo_smc_app::link::control_period(service, hw, requests_in, out, LinkCounters::default);
    period.sampled
}

/// The plant moved on by one period, then [`control_period`] inside the measured window;
/// returns whether a telemetry sample was built.
pub fn next_period(service: &mut Service, sim: &mut SimDrive, q: &mut Ends<'_>) -> bool {
    sim.advance();
    let Ends {
        requests_in,
        out,
        built_out,
        ..
    } = q;
    measure((), |()| {
        control_period(service, sim, requests_in, out, built_out)
    })
}

/// [`next_period`], then the idle task's part ([`drain`]): whether a telemetry sample
/// was built, and what the transmitter took.
fn period(service: &mut Service, sim: &mut SimDrive, q: &mut Ends<'_>) -> (bool, Drained) {
    let sampled = next_period(service, sim, q);
    (sampled, drain(&mut q.transmitted, &mut q.built_in))
}

/// What the transmitter took off the outgoing queue.
#[derive(Clone, Copy, Default)]
pub struct Drained {
    /// Answers (acks and rejections; telemetry not counted).
    pub answers: u32,
    /// Of them, `Done` acks.
    pub done: u32,
}

/// What the board's idle task does with the outgoing queue (not measured): answers
/// encoded, parameter changes built into the slot for the next period's swap.
pub fn drain(
    transmitted: &mut Consumer<'_, Outgoing, OUTGOING_QUEUE>,
    built: &mut Producer<'_, Built, BUILT_SLOT>,
) -> Drained {
    let mut d = Drained::default();
    while let Some(next) = transmitted.dequeue() {
        if let Outgoing::Defer(Deferred::Apply { seq, candidate }) = &next {
            // The slot is empty: no second change is handed out before this one is taken.
            let _ = built.enqueue(Built::new(*seq, candidate, CONTROL_HZ));
        }
        if let Outgoing::Message(m) = next {
            let answer = !matches!(m, BoardMessage::Telemetry(_));
            d.answers += u32::from(answer);
            d.done += u32::from(matches!(m, BoardMessage::Ack { ack: Ack::Done, .. }));
            core::hint::black_box(encode_board(&m).is_ok());
        }
    }
    d
}

fn incoming(seq: u32, request: Request) -> Incoming {
    Incoming::Request { seq, request }
}

fn write_words(dst: &mut HostFile, words: &[u32; 3]) -> Result<(), HostError> {
    let mut buf = [0u8; 12];
    let (chunks, _) = buf.as_chunks_mut::<4>();
    for (c, w) in chunks.iter_mut().zip(words) {
        *c = w.to_le_bytes();
    }
    dst.write_all(&buf)
}
