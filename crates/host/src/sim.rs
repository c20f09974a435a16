//! A simulated board: the firmware's own link service, receiver and parameter store
//! logic on the host, driving two simulated wheels, behind any [`Transport`]-like byte
//! pipe. For trying `ndo-smc-ctl` without hardware and for the loopback tests.
//!
//! Stand-ins: the wheels (a first-order model below, not the plant crate), the clock
//! (simulated at 1 µs resolution), the store (RAM, forgotten when the process ends).
//! Everything between the bytes and the bridges is the shipped code.

use std::io;
use std::time::{Duration, Instant};

use ndo_smc_app::link::{
    Answer, BoardInfo, Loaded, ParamStore, RECORD_MAX, RamFlash, Service, Settings,
};
use ndo_smc_app::{DriveOutput, Hardware, Wheels};
use ndo_smc_protocol::link::{
    BoardMessage, FaultFlags, Incoming, LinkCounters, Receiver, encode_board,
};

/// Control rate of the simulated board \[Hz\].
pub const CONTROL_HZ: u32 = 1000;

/// Two wheels of the default robot: M·ẇ = τ − b·w − τ_load with the coupled wheel-space
/// inertia of the controller's model, τ from the duty through the default motor
/// (1 N m/V at the wheel, 1 N m s/rad back-EMF, 24 V), encoders at the default 163 840
/// counts per wheel revolution (`encoder.counts_per_rev`).
#[derive(Clone, Debug)]
pub struct SimWheels {
    /// Wheel speeds [rad/s].
    pub w: [f64; 2],
    /// Wheel angles [rad].
    pub angle: [f64; 2],
    /// Load torque per wheel [N m] (a slope, a push).
    pub load: [f64; 2],
    now_us: u32,
    duty: [f64; 2],
}

impl Default for SimWheels {
    fn default() -> Self {
        Self::new()
    }
}

/// M⁻¹ [1/(kg m²)] of the paper's 15 kg robot: M = Tᵀ·diag(m, I)·T + I_w·I₂, T = [[r/2,
/// r/2], [r/b, −r/b]] = [[0.286875, −0.260625], [−0.260625, 0.286875]] kg m².
const INERTIA_INV: [[f64; 2]; 2] = [
    [19.960_861_056_751_42, 18.134_377_038_486_58],
    [18.134_377_038_486_58, 19.960_861_056_751_42],
];
/// Viscous friction [N m s/rad].
const B: f64 = 0.005;
/// Counts per wheel radian: 163 840 counts per wheel revolution / 2π.
const COUNTS_PER_RAD: f64 = 163_840.0 / std::f64::consts::TAU;

impl SimWheels {
    /// At rest.
    pub fn new() -> Self {
        Self {
            w: [0.0; 2],
            angle: [0.0; 2],
            load: [0.0; 2],
            now_us: 0,
            duty: [0.0; 2],
        }
    }

    /// Advances the wheels by one control period `dt_us` \[µs\] (10 Euler substeps).
    pub fn advance(&mut self, dt_us: u32) {
        let dt = f64::from(dt_us) * 1e-6 / 10.0;
        // Wheel coordinates: the left bridge is mirrored (`motor.invert.left`).
        let duty = [self.duty[0], -self.duty[1]];
        for _ in 0..10 {
            let net = [0, 1].map(|i| 24.0 * duty[i] - self.w[i] - B * self.w[i] - self.load[i]);
            let acc = INERTIA_INV.map(|row| row[0] * net[0] + row[1] * net[1]);
            for ((w, angle), acc) in self.w.iter_mut().zip(&mut self.angle).zip(acc) {
                *w += acc * dt;
                *angle += *w * dt;
            }
        }
        self.now_us = self.now_us.wrapping_add(dt_us);
    }
}

impl Hardware for SimWheels {
    fn read_encoders(&mut self) -> Wheels<u16> {
        // The left encoder is mirrored (`encoder.invert.left`).
        #[allow(clippy::cast_possible_truncation)] // wrapping 16-bit counter
        let count = |a: f64| (a * COUNTS_PER_RAD).round() as i64 as u16;
        Wheels::new(count(self.angle[0]), count(-self.angle[1]))
    }

    fn write_outputs(&mut self, output: DriveOutput) {
        self.duty = match output {
            DriveOutput::Run(d) => [f64::from(d.right), f64::from(d.left)],
            // Braking shorts the motor: zero volts, the back-EMF damps.
            DriveOutput::Brake => [0.0; 2],
            // Coasting: no current at all (approximated by zero duty minus the
            // back-EMF term, which `advance` adds back).
            DriveOutput::Coast => [self.w[0] / 24.0, -self.w[1] / 24.0],
        };
    }

    fn now_us(&mut self) -> u32 {
        self.now_us
    }
}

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

/// The simulated board: service, receiver, store and wheels.
pub struct SimBoard {
    /// The drive service (the firmware's).
    pub service: Service,
    /// The link receiver (the firmware's).
    pub receiver: Receiver,
    /// The wheels.
    pub wheels: SimWheels,
    store: ParamStore<RamFlash<RECORD_MAX>>,
    telemetry_sent: u64,
}

impl SimBoard {
    /// A board with a blank store.
    ///
    /// # Panics
    /// Never: the compiled-in defaults are valid (tested).
    pub fn new() -> Self {
        let defaults = Settings::defaults(1.0 / 1000.0);
        let (store, loaded) = ParamStore::open(RamFlash::new(), &defaults);
        let (stored, blank) = match loaded {
            Loaded::Stored {
                settings,
                generation,
            } => (Some((settings, generation)), false),
            Loaded::Blank => (None, true),
            Loaded::Corrupt => (None, false),
        };
        let mut wheels = SimWheels::new();
        let counts = wheels.read_encoders();
        #[allow(clippy::expect_used)] // the defaults are a build constant
        let service = Service::start(
            stored,
            blank,
            &defaults,
            BoardInfo {
                board: "simulated",
                firmware: env!("CARGO_PKG_VERSION"),
                control_hz: CONTROL_HZ,
            },
            FaultFlags::default(),
            counts,
            0,
        )
        .expect("the default settings are valid");
        Self {
            service,
            receiver: Receiver::new(),
            wheels,
            store,
            telemetry_sent: 0,
        }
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
                    Answer::Save { seq, settings } => {
                        Some(Service::saved(seq, self.store.save(&settings)))
                    }
                },
                Incoming::Refused { seq, reason } => Some(BoardMessage::Rejected { seq, reason }),
                Incoming::Dropped(_) => None,
            };
            if let Some(frame) = reply.and_then(|m| encode_board(&m).ok()) {
                out.push(frame.to_vec());
            }
        }
        out
    }

    /// One control period; the telemetry frame if this period is sampled.
    pub fn tick(&mut self) -> Option<Vec<u8>> {
        self.wheels.advance(1_000_000 / CONTROL_HZ);
        let record = self.service.tick(&mut self.wheels);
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
