//! A simulated board: the firmware's own link service, receiver and parameter store
//! logic on the host, driving the plant crate's robot ([`robot`]), behind any
//! [`Transport`](crate::Transport)-like byte pipe. `ndo-smc-ctl sim`, the ROS 2 node's
//! `sim` backend and the loopback tests all run this one board.
//!
//! Stand-ins: the robot, motors and encoders (the plant crate's, built from the robot,
//! motor and encoder parameters the board holds, so a log recorded from it identifies
//! the robot that was loaded), the clock (simulated at 1 µs resolution), the store (RAM,
//! forgotten when the process ends). Everything between the bytes and the bridges is the
//! shipped code.

pub mod robot;

use std::io;
use std::time::{Duration, Instant};

use ndo_smc_app::Hardware;
use ndo_smc_app::link::{
    Answer, BoardInfo, Deferred, Loaded, ParamStore, RECORD_MAX, RamFlash, Service, Settings,
};
use ndo_smc_protocol::link::{
    BoardMessage, FaultFlags, Incoming, LinkCounters, Receiver, ResetCause, encode_board,
};

pub use robot::{SimRobot, SimWorld, Wiring};

/// The service as the board starts it: from the store's record if it has a valid one,
/// else the defaults.
fn start_service(
    defaults: &Settings,
    loaded: Loaded,
    robot: &mut SimRobot,
    cause: ResetCause,
) -> Service {
    let (stored, blank) = loaded.for_start();
    let counts = robot.read_encoders();
    #[allow(clippy::expect_used)] // the defaults are a build constant
    Service::start(
        stored,
        blank,
        defaults,
        BoardInfo {
            board: "simulated",
            firmware: env!("CARGO_PKG_VERSION"),
            control_hz: CONTROL_HZ,
        },
        FaultFlags::default(),
        counts,
        robot.now_us(),
    )
    .expect("the default settings are valid")
    .with_reset_cause(cause)
}

/// Control rate of the simulated board \[Hz\].
pub const CONTROL_HZ: u32 = 1000;

/// A byte pipe the simulated board can serve.
pub trait BoardPort {
    /// Bytes received from the host, without waiting.
    ///
    /// # Errors
    /// The pipe's (a closed connection ends the simulation).
    fn poll(&mut self, buf: &mut [u8]) -> io::Result<usize>;
    /// Sends bytes to the host.
    ///
    /// # Errors
    /// The pipe's.
    fn send(&mut self, bytes: &[u8]) -> io::Result<()>;
}

impl BoardPort for crate::pipe::PipeEnd {
    fn poll(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        self.try_receive(buf)
    }
    fn send(&mut self, bytes: &[u8]) -> io::Result<()> {
        crate::Transport::send(self, bytes)
    }
}

impl BoardPort for std::net::TcpStream {
    fn poll(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        use std::io::Read;
        self.set_nonblocking(true)?;
        let r = match self.read(buf) {
            Ok(0) => Err(io::Error::new(io::ErrorKind::UnexpectedEof, "host closed")),
            Ok(n) => Ok(n),
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => Ok(0),
            Err(e) => Err(e),
        };
        self.set_nonblocking(false)?;
        r
    }
    fn send(&mut self, bytes: &[u8]) -> io::Result<()> {
        use std::io::Write;
        self.write_all(bytes)
    }
}

/// The simulated board: service, receiver, store and robot.
pub struct SimBoard {
    /// The drive service (the firmware's).
    pub service: Service,
    /// The link receiver (the firmware's).
    pub receiver: Receiver,
    /// The robot, its motors and encoders.
    pub robot: SimRobot,
    store: ParamStore<RamFlash<RECORD_MAX>>,
    telemetry_sent: u64,
}

impl SimBoard {
    /// A board with a blank store on a flat floor without rolling resistance.
    pub fn new() -> Self {
        Self::on(SimWorld::default())
    }

    /// A board with a blank store in `world`.
    ///
    /// # Panics
    /// Never: the compiled-in defaults are valid (tested).
    pub fn on(world: SimWorld) -> Self {
        let defaults = Settings::defaults(1.0 / 1000.0);
        let (store, loaded) = ParamStore::open(RamFlash::new(), &defaults);
        #[allow(clippy::expect_used)] // the defaults are a build constant
        let mut robot = SimRobot::new(world, &defaults.params, 1.0 / f64::from(CONTROL_HZ))
            .expect("the default parameters make a valid plant");
        let service = start_service(&defaults, loaded, &mut robot, ResetCause::PowerOn);
        Self {
            service,
            receiver: Receiver::new(),
            robot,
            store,
            telemetry_sent: 0,
        }
    }

    /// Restarts the board's firmware as a reset would: the service from what the store
    /// holds, a fresh receiver (the host must identify again); the robot, a physical
    /// thing, keeps moving as it was.
    fn restart(&mut self) {
        let defaults = Settings::defaults(1.0 / 1000.0);
        let flash = std::mem::replace(self.store.flash_mut(), RamFlash::new());
        let (store, loaded) = ParamStore::open(flash, &defaults);
        self.store = store;
        self.service = start_service(&defaults, loaded, &mut self.robot, ResetCause::Software);
        self.receiver = Receiver::new();
    }

    /// Takes in `bytes` from the host; returns the frames to send back.
    pub fn receive(&mut self, bytes: &[u8]) -> Vec<Vec<u8>> {
        let mut out = Vec::new();
        for &b in bytes {
            let Some(incoming) = self.receiver.push(b) else {
                continue;
            };
            let reply = match incoming {
                Incoming::Request { seq, request } => match self.service.handle(seq, request) {
                    Answer::Reply(m) => Some(m),
                    Answer::Silent => None,
                    // No second context here: built and adopted at once, as the board
                    // did before its idle task built changes.
                    Answer::Defer(Deferred::Apply { seq, candidate }) => {
                        Some(self.service.apply_now(seq, &candidate))
                    }
                    Answer::Defer(Deferred::Save { seq, settings }) => {
                        let result = self.store.save(&settings);
                        self.service.save_finished(result.map_err(|_| ()));
                        Some(Service::saved(seq, result))
                    }
                    Answer::Defer(Deferred::Restart { ack, erase }) => {
                        if erase {
                            let _ = self.store.erase_all();
                        }
                        if let Ok(frame) = encode_board(&ack) {
                            out.push(frame.to_vec());
                        }
                        self.restart();
                        // What else came in these bytes went to the board before it
                        // restarted.
                        return out;
                    }
                },
                Incoming::Refused { seq, reason } => {
                    self.service.readable();
                    Some(BoardMessage::Rejected { seq, reason })
                }
                Incoming::Dropped(error) => self.service.dropped(error),
            };
            if let Some(frame) = reply.and_then(|m| encode_board(&m).ok()) {
                out.push(frame.to_vec());
            }
        }
        out
    }

    /// One control period; the telemetry frame if this period is sampled.
    pub fn tick(&mut self) -> Option<Vec<u8>> {
        self.robot.follow(&self.service.settings().params);
        self.robot.advance(1_000_000 / CONTROL_HZ);
        let record = self.service.tick(&mut self.robot);
        let t = self.service.telemetry(&record, self.counters())?;
        self.telemetry_sent += 1;
        encode_board(&BoardMessage::Telemetry(t))
            .ok()
            .map(|f| f.to_vec())
    }

    fn counters(&self) -> LinkCounters {
        self.receiver.counters()
    }

    /// Telemetry frames sent so far.
    pub fn telemetry_sent(&self) -> u64 {
        self.telemetry_sent
    }

    /// Serves `port` until it closes or `run_for` (if any) has passed, `speedup` times
    /// faster than real time.
    ///
    /// # Errors
    /// The port's, except the host closing it (the normal end).
    pub fn serve(
        &mut self,
        port: &mut impl BoardPort,
        speedup: f64,
        run_for: Option<Duration>,
    ) -> io::Result<()> {
        let start = Instant::now();
        let mut ticks: u64 = 0;
        let mut buf = [0u8; 512];
        loop {
            let elapsed = start.elapsed();
            if run_for.is_some_and(|d| elapsed >= d) {
                return Ok(());
            }
            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // ticks due
            let due = (elapsed.as_secs_f64() * speedup * f64::from(CONTROL_HZ)) as u64;
            if ticks >= due {
                if !self.take_in(port, &mut buf)? {
                    return Ok(());
                }
                std::thread::sleep(Duration::from_micros(200));
                continue;
            }
            // Catching up after a stall: what arrived is taken in before every tick,
            // as the board's UART interrupt would.
            while ticks < due {
                if !self.take_in(port, &mut buf)? {
                    return Ok(());
                }
                ticks += 1;
                if let Some(frame) = self.tick() {
                    port.send(&frame)?;
                }
            }
        }
    }

    /// Takes in and answers what has arrived; `false` once the host closed the pipe.
    fn take_in(&mut self, port: &mut impl BoardPort, buf: &mut [u8]) -> io::Result<bool> {
        loop {
            match port.poll(buf) {
                Ok(0) => return Ok(true),
                Ok(n) => {
                    for frame in self.receive(&buf[..n]) {
                        port.send(&frame)?;
                    }
                }
                Err(e) if e.kind() == io::ErrorKind::UnexpectedEof => return Ok(false),
                Err(e) => return Err(e),
            }
        }
    }
}

impl Default for SimBoard {
    fn default() -> Self {
        Self::new()
    }
}
