//! `<image> watchdog hang <N>` / `<image> watchdog fed <M>` (mps2-an386 only): the
//! board's watchdog policy on QEMU's model of the CMSDK APB watchdog.
//!
//! The control interrupt (SysTick at the application's 1 kHz) runs the board's
//! `AppConfig::tick` on the simulated drive and then feeds the watchdog, as the
//! board's TIM7 task feeds its IWDG; nothing else feeds it. `hang N` feeds for N
//! periods, then the control interrupt hangs (stops feeding): the watchdog must reset
//! the machine, and the rebooted image finds the marker it left in `.uninit` (RAM that
//! neither the start-up code nor QEMU's reset reloads), prints
//! `watchdog reset after N fed periods` and exits 0. If no reset comes within
//! [`HANG_LIMIT_PERIODS`], the hung handler exits 1. `fed M` keeps feeding for M
//! periods (10 reset timeouts for M = 200) and must see neither the watchdog's
//! early-warning NMI nor a reset.
//!
//! QEMU 7.2's `mps2-an386` maps the watchdog at 0x4000_8000, clocks it with the
//! 25 MHz system clock and wires its interrupt to NMI (hw/arm/mps2.c). The CMSDK
//! watchdog counts LOAD down to zero, raises its interrupt, reloads, and resets the
//! system when it reaches zero a second time with the interrupt still pending; so
//! LOAD is half the reset timeout.

use crate::drive::SimDrive;
use crate::semihost::{self, Console};
use crate::stack;
use core::mem::MaybeUninit;
use core::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::exception;
use ndo_smc_app::{AppConfig, AppError, AppParams, AppState, Command, Hardware as _, Mode, Wheels};
use ufmt::uwriteln;

/// The board's application on a simulated drive, disarmed.
pub struct Drive {
    /// The validated configuration (`AppParams::default()`).
    pub config: AppConfig<f32>,
    /// The application's state.
    pub state: AppState<f32>,
    /// The simulated hardware.
    pub sim: SimDrive,
}

impl Drive {
    /// Builds the board's configuration and a disarmed drive at rest.
    pub fn new() -> Result<Self, AppError> {
        let params = AppParams::default();
        let config = AppConfig::new(&params)?;
        let mut sim = SimDrive::new(&params);
        let state = AppState::new(&config, sim.read_encoders(), sim.now_us());
        Ok(Self { config, state, sim })
    }
}

/// System (and watchdog, and SysTick) clock of mps2-an386 \[Hz\].
const SYSCLK_HZ: u32 = 25_000_000;
/// Reset timeout \[ms\]: the board's `WATCHDOG_MS` (its IWDG), 20 control periods.
const RESET_TIMEOUT_MS: u32 = 20;
/// WDOGLOAD: the interrupt after half the timeout, the reset after the whole.
const LOAD: u32 = SYSCLK_HZ / 1000 * RESET_TIMEOUT_MS / 2;
/// How long the hung handler waits for the reset before it reports failure
/// \[periods\]: three reset timeouts (more only slows the failing case: QEMU runs the
/// polling loop at ~20 M instructions per second of host time).
pub const HANG_LIMIT_PERIODS: u32 = 3 * RESET_TIMEOUT_MS;

/// The CMSDK APB watchdog's registers (DDI 0479, "APB watchdog").
mod reg {
    pub const BASE: usize = 0x4000_8000;
    pub const LOAD: usize = BASE;
    pub const CONTROL: usize = BASE + 0x8;
    pub const INTCLR: usize = BASE + 0xC;
    pub const LOCK: usize = BASE + 0xC00;
    /// WDOGCONTROL: INTEN (bit 0, also enables the counter) | RESEN (bit 1).
    pub const INTEN_RESEN: u32 = 0b11;
    /// Writing this to WDOGLOCK enables register writes; anything else disables them.
    pub const UNLOCK: u32 = 0x1ACC_E551;
}

fn write(addr: usize, value: u32) {
    // SAFETY: `addr` is one of the watchdog's word registers on mps2-an386 (a device
    // region, no Rust object lives there); a volatile word store is the access it takes.
    unsafe { core::ptr::write_volatile(addr as *mut u32, value) };
}

/// Starts the watchdog: interrupt after [`LOAD`] clocks, reset after twice that.
fn arm() {
    write(reg::LOCK, reg::UNLOCK);
    write(reg::LOAD, LOAD);
    write(reg::CONTROL, reg::INTEN_RESEN);
    write(reg::LOCK, 0);
}

/// Feeds the watchdog: clears the interrupt and reloads the counter.
fn feed() {
    write(reg::LOCK, reg::UNLOCK);
    write(reg::INTCLR, 1);
    write(reg::LOCK, 0);
}

/// What the run was doing, kept in `.uninit` across the watchdog's system reset.
#[derive(Clone, Copy)]
#[repr(C)]
struct Marker {
    phase: u32,
    fed: u32,
    nmi: u32,
    /// 1 if the drive was running (armed, no fault) at the last tick.
    running: u32,
}

impl Marker {
    const CLEAR: Self = Self {
        phase: 0,
        fed: 0,
        nmi: 0,
        running: 0,
    };
}

/// `phase` values; RAM reads 0 at QEMU's start, which is none of them.
const FEEDING: u32 = 0x4645_4544; // "FEED"
const HUNG: u32 = 0x4855_4E47; // "HUNG"

#[unsafe(link_section = ".uninit.watchdog")]
static mut MARKER: MaybeUninit<Marker> = MaybeUninit::uninit();

fn marker() -> Marker {
    // SAFETY: a plain-old-data read of a static that only this module touches, with
    // every bit pattern valid; volatile, because a reset changes it behind our back.
    unsafe { core::ptr::read_volatile((&raw const MARKER).cast::<Marker>()) }
}

fn set_marker(m: Marker) {
    // SAFETY: see `marker`; main writes it only while SysTick is stopped, the handlers
    // run to completion or preempt each other only at whole-word stores.
    unsafe { core::ptr::write_volatile((&raw mut MARKER).cast::<Marker>(), m) };
}

/// Periods the control interrupt feeds the watchdog for.
static FEED_PERIODS: AtomicU32 = AtomicU32::new(0);
/// Whether the control interrupt hangs after [`FEED_PERIODS`] (else the run ends).
static HANG: AtomicBool = AtomicBool::new(false);
/// Control periods run so far.
static PERIODS: AtomicU32 = AtomicU32::new(0);
/// Set by the control interrupt when a `fed` run has run all its periods.
static DONE: AtomicBool = AtomicBool::new(false);
/// The drive was running (armed, no fault) at the last tick.
static RUNNING: AtomicBool = AtomicBool::new(false);

/// The drive, built by `run` before the control interrupt starts (as the board builds
/// it in `init`) and taken by the interrupt at its first period.
static mut NEW_DRIVE: Option<Drive> = None;

/// Runs `watchdog hang <n>` or `watchdog fed <n>`; returns whether the check passed.
pub fn run(hang: bool, periods: u32, console: &mut Console) -> bool {
    let m = marker();
    match m.phase {
        HUNG => {
            set_marker(Marker::CLEAR);
            let ok = hang && m.fed == periods && m.nmi == 1 && m.running == 1;
            let _ = uwriteln!(
                console,
                "ndo-smc-pil: watchdog reset after {} fed periods (early-warning NMIs: {}, drive running at the hang: {})",
                m.fed,
                m.nmi,
                m.running == 1
            );
            return ok;
        }
        FEEDING => {
            set_marker(Marker::CLEAR);
            let _ = uwriteln!(
                console,
                "ndo-smc-pil: UNEXPECTED reset while the watchdog was fed ({} periods fed)",
                m.fed
            );
            return false;
        }
        _ => {}
    }
    let Ok(drive) = Drive::new() else {
        let _ = uwriteln!(
            console,
            "ndo-smc-pil: AppConfig rejected the board's parameters"
        );
        return false;
    };
    // SAFETY: SysTick is not running yet, so nothing else accesses `NEW_DRIVE`.
    unsafe { core::ptr::write(&raw mut NEW_DRIVE, Some(drive)) };
    set_marker(Marker {
        phase: FEEDING,
        ..Marker::CLEAR
    });
    FEED_PERIODS.store(periods, Ordering::Relaxed);
    HANG.store(hang, Ordering::Relaxed);
    let painted = stack::paint();
    arm();
    // SAFETY: this mode uses SysTick alone; no other code touches it.
    let mut p = unsafe { cortex_m::Peripherals::steal() };
    p.SYST.set_clock_source(SystClkSource::Core);
    p.SYST.set_reload(SYSCLK_HZ / 1000 - 1);
    p.SYST.clear_current();
    p.SYST.enable_interrupt();
    p.SYST.enable_counter();
    // The idle loop; a hung run never comes back here (reset or exit in the handler).
    while !DONE.load(Ordering::Acquire) {
        if PERIODS.load(Ordering::Relaxed) > periods.saturating_add(HANG_LIMIT_PERIODS) {
            break;
        }
    }
    p.SYST.disable_interrupt();
    p.SYST.disable_counter();
    let used = stack::used(painted);
    let m = marker();
    let running = RUNNING.load(Ordering::Relaxed);
    let ok = DONE.load(Ordering::Relaxed) && m.fed == periods && m.nmi == 0 && running;
    let _ = uwriteln!(
        console,
        "ndo-smc-pil: watchdog fed for {} periods: early-warning NMIs {}, drive running {}, no reset",
        m.fed,
        m.nmi,
        running
    );
    set_marker(Marker::CLEAR);
    stack::report(console, "idle loop + control interrupt", used);
    ok && used.is_some()
}

/// The host's commands by period: arm, then a wheel-speed reference every 10 periods
/// (inside the 100 ms command timeout).
fn command(period: u32) -> Option<Command> {
    match period {
        0 => Some(Command::Arm),
        p if p % 10 == 1 => Some(Command::Reference {
            w_ref: Wheels::new(8.0, 7.0),
            w_ref_dot: Wheels::splat(0.0),
        }),
        _ => None,
    }
}

/// The control interrupt: one application tick, then the watchdog is fed (or, in a
/// `hang` run past its fed periods, the handler hangs).
#[exception]
fn SysTick() {
    static mut DRIVE: Option<Drive> = None;
    let period = PERIODS.load(Ordering::Relaxed);
    if DRIVE.is_none() {
        // SAFETY: `run` wrote it before enabling SysTick and does not touch it again;
        // this handler is the only other user and does not preempt itself.
        *DRIVE = unsafe { core::ptr::replace(&raw mut NEW_DRIVE, None) };
    }
    let Some(drive) = DRIVE.as_mut() else {
        return;
    };
    drive.sim.advance();
    let record = drive
        .config
        .tick(&mut drive.state, &mut drive.sim, command(period));
    RUNNING.store(record.mode == Mode::Running, Ordering::Relaxed);
    if period < FEED_PERIODS.load(Ordering::Relaxed) {
        feed();
        let mut m = marker();
        m.fed = period + 1;
        set_marker(m);
        PERIODS.store(period + 1, Ordering::Relaxed);
        return;
    }
    if !HANG.load(Ordering::Relaxed) {
        DONE.store(true, Ordering::Release);
        return;
    }
    let mut m = marker();
    m.phase = HUNG;
    m.running = u32::from(record.mode == Mode::Running);
    set_marker(m);
    hang_until_reset()
}

/// The hung control loop: no feeding. Counts SysTick wraps (its counter keeps running
/// while its handler is busy) and gives up after [`HANG_LIMIT_PERIODS`].
fn hang_until_reset() -> ! {
    // SAFETY: only this handler uses SysTick from here on.
    let mut p = unsafe { cortex_m::Peripherals::steal() };
    let _ = p.SYST.has_wrapped(); // clear COUNTFLAG
    let mut waited = 0;
    while waited < HANG_LIMIT_PERIODS {
        if p.SYST.has_wrapped() {
            waited += 1;
        }
    }
    let _ = uwriteln!(
        Console::open(),
        "ndo-smc-pil: the watchdog did NOT reset within {} ms of the hang",
        HANG_LIMIT_PERIODS
    );
    semihost::exit(false)
}

/// The watchdog's early warning (its interrupt, wired to NMI). Counted, not cleared:
/// clearing it would reload the counter, i.e. feed the watchdog.
#[exception]
unsafe fn NonMaskableInt() {
    let mut m = marker();
    m.nmi = m.nmi.saturating_add(1);
    set_marker(m);
}
