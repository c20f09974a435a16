//! Clock start-up: the crystal if it starts in time and runs at the frequency the build
//! expects, the internal oscillator if not.
//!
//! stm32f4xx-hal's `freeze` waits for HSERDY without a timeout, so a board without a
//! working crystal would hang there. The crystal is started here first, with a bounded
//! wait, then measured against the HSI (`crystal_check.rs`): another crystal than
//! `NDO_SMC_HSE_HZ` says would put the PLL, and every rate derived from it (control
//! timer, PWM, microsecond clock, UART baud), off by the ratio. `freeze` is asked for the
//! crystal only once it runs and measured right. Either way the PLL makes the same
//! SYSCLK_HZ / PCLK1_HZ / PCLK2_HZ, so nothing downstream depends on the source (`init`
//! checks the SYSCLK `freeze` reached).

use ndo_smc_app::mcu::clock_check::Verdict;
use ndo_smc_protocol::link::FaultFlags;
use stm32f4xx_hal::pac::{RCC, TIM11};
use stm32f4xx_hal::prelude::*;
use stm32f4xx_hal::rcc::Config;

use crate::settings::{
    HSE_HZ, HSE_TIMEOUT_CYCLES, PCLK1_HZ, PCLK2_HZ, PLL_HSE, PLL_HSI, SYSCLK_HZ,
};

/// Which oscillator the clock tree runs from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, defmt::Format)]
pub enum Source {
    /// The crystal, `HSE_HZ`.
    Crystal,
    /// The internal 16 MHz RC oscillator (±1 % at 25 °C, −8 / +4.5 % over −40…105 °C
    /// per the datasheet, so every rate and the UART are off by up to that): the crystal
    /// did not start, or was refused.
    Internal,
}

/// Starts the crystal and waits at most [`HSE_TIMEOUT_CYCLES`] for it, then measures it
/// (not in the emulated build: QEMU models neither the RCC nor TIM11); returns the clock
/// configuration to freeze, its source and the measurement's verdict (`None`: not
/// measured). Runs on the reset HSI.
pub fn start(rcc: &RCC, tim11: &TIM11) -> (Config, Source, Option<Verdict>) {
    rcc.cr().modify(|_, w| w.hseon().set_bit());
    let mut started = false;
    // Each poll is a few cycles, so this waits at most HSE_TIMEOUT_CYCLES.
    for _ in 0..HSE_TIMEOUT_CYCLES / 4 {
        if rcc.cr().read().hserdy().bit_is_set() {
            started = true;
            break;
        }
    }
    let verdict = (started && cfg!(not(feature = "emulation")))
        .then(|| crate::crystal_check::measure(rcc, tim11));
    let ready = started && verdict.is_none_or(Verdict::accepted);
    let base = if ready {
        // The clock security system: should the running crystal stop, the hardware
        // switches to the HSI and raises the NMI, whose handler puts the bridges in
        // their safe output (`safe_state.rs`); the watchdog then restarts the board,
        // which finds no crystal and reports the fallback.
        rcc.cr().modify(|_, w| w.csson().set_bit());
        Config::hse(HSE_HZ.Hz())
    } else {
        // Off again, so the clock security system never sees a half-started or refused
        // crystal.
        rcc.cr().modify(|_, w| w.hseon().clear_bit());
        Config::hsi()
    };
    // QEMU models no RCC: its PLL would never report lock, so the emulated image
    // stays on the 16 MHz HSI without PLL (the crystal poll above still runs and times
    // out, which is how the emulated run checks the fallback).
    let config = if cfg!(feature = "emulation") {
        base
    } else {
        base.sysclk(SYSCLK_HZ.Hz())
            .pclk1(PCLK1_HZ.Hz())
            .pclk2(PCLK2_HZ.Hz())
            .require_pll48clk()
    };
    (
        config,
        if ready {
            Source::Crystal
        } else {
            Source::Internal
        },
        verdict,
    )
}

/// The start-up fault flag for a clock tree on `source` after `verdict`: none on the
/// crystal; `CRYSTAL_FAILED` if it did not start or gave no usable signal;
/// `CRYSTAL_OFF_FREQUENCY` if it ran at another frequency.
pub fn fault(source: Source, verdict: Option<Verdict>) -> Option<u16> {
    match (source, verdict) {
        (Source::Crystal, _) => None,
        (Source::Internal, Some(Verdict::OffFrequency { .. } | Verdict::Unreadable)) => {
            Some(FaultFlags::CRYSTAL_OFF_FREQUENCY)
        }
        (Source::Internal, _) => Some(FaultFlags::CRYSTAL_FAILED),
    }
}

/// The core clock `freeze` must reach \[Hz\].
pub const fn expected_sysclk() -> u32 {
    if cfg!(feature = "emulation") {
        crate::settings::HSI_HZ
    } else {
        SYSCLK_HZ
    }
}

/// The clock of TIM2–TIM5 \[Hz\]: 2 × PCLK1 on the board; QEMU's timer model counts
/// at a fixed 1 GHz whatever the RCC says.
pub fn timer_clock_hz(clocks: &stm32f4xx_hal::rcc::Clocks) -> u32 {
    if cfg!(feature = "emulation") {
        1_000_000_000
    } else {
        clocks.timclk1().raw()
    }
}

/// The PLL M, N, P, Q the build checked for `source` (logged at start-up). The HAL
/// computes its own from the same inputs; `init` checks the core clock it reached.
pub fn pll_for(source: Source) -> crate::settings::Pll {
    match source {
        Source::Crystal => PLL_HSE,
        Source::Internal => PLL_HSI,
    }
}
