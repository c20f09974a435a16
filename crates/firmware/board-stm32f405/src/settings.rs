//! Build-time settings of the board: rates, clocks, and the checks that make a bad
//! choice fail the build instead of `init`.

use ndo_smc_app::link::Settings;

/// Control rate \[Hz\]: 1 kHz unless `NDO_SMC_CONTROL_HZ` is set at build time
/// (decimal digits, e.g. `NDO_SMC_CONTROL_HZ=10000 cargo build --release`).
pub const CONTROL_HZ: u32 = match option_env!("NDO_SMC_CONTROL_HZ") {
    Some(text) => parse_decimal(text),
    None => 1_000,
};

/// Lowest control rate the default parameters accept \[Hz\]: `AppConfig::new` wants
/// `safety.timing_fault_time_s` (10 ms) to span at least two periods, so 200 Hz.
/// (Its other period rules, stale time 50 ms and command timeout 100 ms, allow 40 and
/// 20 Hz.) Below this the image would build and then stop in `init`.
pub const MIN_CONTROL_HZ: u32 = 200;
/// Highest control rate: the app's shortest period, 100 µs.
pub const MAX_CONTROL_HZ: u32 = 10_000;
const _: () = assert!(
    CONTROL_HZ >= MIN_CONTROL_HZ && CONTROL_HZ <= MAX_CONTROL_HZ,
    "NDO_SMC_CONTROL_HZ must be in 200 ..= 10000: the default safety parameters need two \
     periods within timing_fault_time_s = 10 ms"
);
/// Default telemetry rate \[Hz\]; must divide the control rate.
pub const TELEMETRY_HZ: u16 = 50;
const _: () = assert!(
    CONTROL_HZ.is_multiple_of(TELEMETRY_HZ as u32),
    "NDO_SMC_CONTROL_HZ must be a multiple of the 50 Hz default telemetry rate"
);

/// External crystal \[Hz\]: 8 MHz unless `NDO_SMC_HSE_HZ` is set (12 MHz on the
/// pyboard and the Feather STM32F405; any 4–26 MHz crystal the PLL can use).
pub const HSE_HZ: u32 = match option_env!("NDO_SMC_HSE_HZ") {
    Some(text) => parse_decimal(text),
    None => 8_000_000,
};
/// The internal oscillator, the fallback when the crystal does not start \[Hz\].
pub const HSI_HZ: u32 = 16_000_000;

/// Core clock \[Hz\].
pub const SYSCLK_HZ: u32 = 168_000_000;
/// APB1 clock \[Hz\] (42 MHz max): TIM3/4/5/7 and USART2 run from 2 × PCLK1 = 84 MHz.
pub const PCLK1_HZ: u32 = 42_000_000;
/// APB2 clock \[Hz\] (84 MHz max): TIM8 runs from 2 × PCLK2 = 168 MHz.
pub const PCLK2_HZ: u32 = 84_000_000;

/// Main PLL settings: f_VCO = f_in / M · N, SYSCLK = f_VCO / P, 48 MHz = f_VCO / Q.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Pll {
    /// Input divider M (2 ..= 63), f_in / M in 1–2 MHz (the highest that works: the
    /// least jitter).
    pub m: u32,
    /// Multiplier N (50 ..= 432).
    pub n: u32,
    /// System divider P (2, 4, 6 or 8).
    pub p: u32,
    /// USB/SDIO divider Q (2 ..= 15).
    pub q: u32,
}

impl Pll {
    /// The settings for input `f_in` \[Hz\] (4–26 MHz) giving exactly `sysclk` \[Hz\]
    /// and 48 MHz, with the VCO input in 1–2 MHz and its output in 100–432 MHz (RM0090
    /// §6.3.2), the smallest M first (the highest VCO input); fails the build (in a
    /// `const`) if there are none. 8, 12, 16 and 26 MHz give 2 MHz at the VCO input; 25
    /// MHz gives 1 MHz (M = 25).
    pub const fn for_input(f_in: u32, sysclk: u32) -> Self {
        assert!(
            f_in >= 4_000_000 && f_in <= 26_000_000,
            "PLL: the clock input must be 4-26 MHz"
        );
        let mut m = f_in.div_ceil(2_000_000);
        if m < 2 {
            m = 2;
        }
        while m <= 63 && f_in / m >= 1_000_000 {
            let mut p = 2;
            while p <= 8 {
                let vco = sysclk as u64 * p as u64;
                // N = f_VCO · M / f_in, exactly.
                let scaled = vco * m as u64;
                if scaled.is_multiple_of(f_in as u64) && vco.is_multiple_of(48_000_000) {
                    let n = scaled / f_in as u64;
                    let q = vco / 48_000_000;
                    if vco >= 100_000_000
                        && vco <= 432_000_000
                        && n >= 50
                        && n <= 432
                        && q >= 2
                        && q <= 15
                    {
                        return Self {
                            m,
                            n: n as u32,
                            p,
                            q: q as u32,
                        };
                    }
                }
                p += 2;
            }
            m += 1;
        }
        panic!("PLL: no M, N, P and Q give SYSCLK and 48 MHz from this input")
    }

    /// f_VCO \[Hz\] for input `f_in`.
    pub const fn vco(&self, f_in: u32) -> u32 {
        f_in / self.m * self.n
    }
}

/// The PLL from the crystal, checked at build time.
pub const PLL_HSE: Pll = Pll::for_input(HSE_HZ, SYSCLK_HZ);
/// The PLL from the internal oscillator (the fallback), checked at build time.
pub const PLL_HSI: Pll = Pll::for_input(HSI_HZ, SYSCLK_HZ);
const _: () = assert!(PLL_HSE.vco(HSE_HZ) / PLL_HSE.p == SYSCLK_HZ);
const _: () = assert!(PLL_HSI.vco(HSI_HZ) / PLL_HSI.p == SYSCLK_HZ);
// The common crystals all work (the build fails otherwise): 8 and 12 MHz at a 2 MHz VCO
// input, 25 MHz at 1 MHz (M = 25, N = 336), and the range's ends.
const _: () = assert!(Pll::for_input(8_000_000, SYSCLK_HZ).n == 168);
const _: () = assert!(Pll::for_input(12_000_000, SYSCLK_HZ).m == 6);
const _: () = assert!(Pll::for_input(25_000_000, SYSCLK_HZ).m == 25);
const _: () = assert!(Pll::for_input(25_000_000, SYSCLK_HZ).n == 336);
const _: () = assert!(Pll::for_input(4_000_000, SYSCLK_HZ).m == 2);
const _: () = assert!(Pll::for_input(26_000_000, SYSCLK_HZ).m == 13);

/// How long `init` waits for the crystal before falling back to the HSI \[HSI
/// cycles\]: 100 ms, ST's `HSE_STARTUP_TIMEOUT` (a crystal needs ~2 ms typically,
/// datasheet t_SU(HSE), but a large or cold one more). The watchdog starts after the
/// clock tree, so the wait cannot trip it.
pub const HSE_TIMEOUT_CYCLES: u32 = HSI_HZ / 10;

#[cfg(not(feature = "emulation"))]
/// H-bridge PWM frequency \[Hz\]: above hearing; 168 MHz / 20 kHz = 8400 steps of duty.
pub const PWM_HZ: u32 = 20_000;
/// Host link baud rate [bit/s] (8N1): the protocol's, exact on USART2 at 42 MHz.
pub const BAUD: u32 = ndo_smc_protocol::link::LINK_BAUD;
/// Independent-watchdog timeout \[ms\]: 20 control periods at 1 kHz. The LSI that
/// clocks it is 17–47 kHz (32 kHz nominal), so the real timeout is 14–38 ms.
pub const WATCHDOG_MS: u32 = 20;
/// Requests that may wait between two control ticks (the UART task drops and counts more).
pub const REQUEST_QUEUE: usize = 8;
/// Frames that may wait for the transmitter (the control task drops and counts more).
pub const OUTGOING_QUEUE: usize = 8;
/// The slot that carries a built parameter change from the idle task to the control
/// task (heapless: 2 slots, 1 usable; the control task holds a second change back until
/// the first is adopted, so one is enough).
pub const BUILT_SLOT: usize = 2;

/// The board's name in `Identify`.
pub const BOARD_NAME: &str = if cfg!(feature = "emulation") {
    "stm32f405-qemu"
} else {
    "stm32f405"
};

/// The compiled-in defaults: the paper's robot and SMC-NDO gains, the default motor,
/// encoder and safety parameters (see `ndo-smc-app`), at [`CONTROL_HZ`], telemetry at
/// [`TELEMETRY_HZ`]. Used when the store is blank, corrupt or rejected.
///
/// The polarity is unconfirmed on a real board (nobody knows how its motors and
/// encoders were wired: `Arm` is refused until `ndo-smc-ctl commission` has run) and
/// confirmed on the emulated one, whose simulated wheels are wired as the defaults say
/// (`emulated.rs`).
pub fn defaults() -> Settings {
    #[allow(clippy::cast_precision_loss)] // ≤ 10 000, exact in f32
    let period_s = 1.0 / CONTROL_HZ as f32;
    let mut s = Settings {
        telemetry_hz: TELEMETRY_HZ,
        ..Settings::defaults(period_s)
    };
    s.params.encoder.polarity_confirmed = cfg!(feature = "emulation");
    s
}

/// Decimal digits → number, at compile time; anything else fails the build.
const fn parse_decimal(text: &str) -> u32 {
    let bytes = text.as_bytes();
    assert!(!bytes.is_empty(), "a numeric build setting is empty");
    let mut value: u32 = 0;
    let mut i = 0;
    while i < bytes.len() {
        let digit = bytes[i];
        assert!(
            digit.is_ascii_digit(),
            "a numeric build setting must be decimal digits"
        );
        assert!(value <= 100_000_000, "a numeric build setting is too large");
        value = value * 10 + (digit - b'0') as u32;
        i += 1;
    }
    value
}
