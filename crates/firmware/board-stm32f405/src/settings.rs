//! Build-time settings of the board: rates, clocks and the drive's parameters.

use ndo_smc_app::AppParams;

/// Control rate \[Hz\]: 1 kHz unless `NDO_SMC_CONTROL_HZ` is set at build time
/// (10 Hz ..= 10 kHz, decimal digits, e.g. `NDO_SMC_CONTROL_HZ=10000 cargo build --release`).
pub const CONTROL_HZ: u32 = match option_env!("NDO_SMC_CONTROL_HZ") {
    Some(text) => parse_hz(text),
    None => 1_000,
};
const _: () = assert!(
    CONTROL_HZ >= 10 && CONTROL_HZ <= 10_000,
    "NDO_SMC_CONTROL_HZ must be in 10 ..= 10000"
);

/// External crystal \[Hz\] (8 MHz on most STM32F405 boards; change with the board).
pub const HSE_HZ: u32 = 8_000_000;
/// Core clock \[Hz\].
pub const SYSCLK_HZ: u32 = 168_000_000;
/// APB1 clock \[Hz\] (42 MHz max): TIM3/4/5/7 and USART2 run from 2 × PCLK1 = 84 MHz.
pub const PCLK1_HZ: u32 = 42_000_000;
/// APB2 clock \[Hz\] (84 MHz max): TIM8 runs from 2 × PCLK2 = 168 MHz.
pub const PCLK2_HZ: u32 = 84_000_000;

/// H-bridge PWM frequency \[Hz\]: above hearing; 168 MHz / 20 kHz = 8400 steps of duty.
pub const PWM_HZ: u32 = 20_000;
/// Host link baud rate [bit/s] (8N1).
pub const BAUD: u32 = 115_200;
/// Independent-watchdog timeout \[ms\]: 20 control periods at 1 kHz. The LSI that
/// clocks it is 17–47 kHz (32 kHz nominal), so the real timeout is 14–38 ms.
pub const WATCHDOG_MS: u32 = 20;
/// Telemetry records per second (decimated from the control rate).
pub const TELEMETRY_HZ: u32 = 50;
/// Control periods per telemetry record.
pub const TELEMETRY_EVERY: u32 = if CONTROL_HZ > TELEMETRY_HZ {
    CONTROL_HZ / TELEMETRY_HZ
} else {
    1
};
/// Commands that may wait between two control ticks (the UART task drops and counts more).
pub const COMMAND_QUEUE: usize = 8;
/// Telemetry records that may wait for the idle loop (the control task drops more).
pub const TELEMETRY_QUEUE: usize = 8;

/// The drive: the paper's robot and SMC-NDO gains, the default motor, encoder and
/// safety parameters (see `ndo-smc-app`), at [`CONTROL_HZ`].
pub fn app_params() -> AppParams {
    #[allow(clippy::cast_precision_loss)] // ≤ 10 000, exact in f32
    let period_s = 1.0 / CONTROL_HZ as f32;
    AppParams {
        period_s,
        ..AppParams::default()
    }
}

/// Decimal digits → number, at compile time; anything else fails the build.
const fn parse_hz(text: &str) -> u32 {
    let bytes = text.as_bytes();
    assert!(!bytes.is_empty(), "NDO_SMC_CONTROL_HZ is empty");
    let mut value: u32 = 0;
    let mut i = 0;
    while i < bytes.len() {
        let digit = bytes[i];
        assert!(
            digit.is_ascii_digit(),
            "NDO_SMC_CONTROL_HZ must be decimal digits"
        );
        assert!(value <= 100_000, "NDO_SMC_CONTROL_HZ is too large");
        value = value * 10 + (digit - b'0') as u32;
        i += 1;
    }
    value
}
