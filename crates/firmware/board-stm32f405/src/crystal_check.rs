//! The crystal's frequency against the internal oscillator, before the clock tree
//! switches to it: HSE / RTCPRE (HSE_RTC) into TIM11 CH1 (TIM11_OR.TI1_RMP = 0b10,
//! RM0090 §19.5.12), every 8th edge captured (IC1PSC), TIM11 counting the HSI (the reset
//! clock: 16 MHz, APB2 undivided). The arithmetic and the verdict are
//! `ndo_smc_app::mcu::clock_check`'s; this file only moves register values.
//!
//! Takes about 1 ms (64 captures of 8 · RTCPRE crystal periods, ~256 HSI cycles each at
//! 8 MHz); at most 3 TIM11 overflows (12.3 ms) when the signal is missing or slow.
//! Afterwards TIM11 is reset and unclocked and RTCPRE back at its reset value, so the
//! rest of the image finds them as before.

use ndo_smc_app::mcu::clock_check::{ClockCheck, EdgeCount, Verdict};
use stm32f4xx_hal::pac::{RCC, TIM11};

use crate::settings::{HSE_HZ, HSI_HZ};

/// RCC_CFGR.RTCPRE: the crystal divided to about 500 kHz (2 ..= 31), so that each
/// capture (8 of its periods) spans ~256 HSI cycles, far more than a poll takes.
const RTCPRE: u32 = {
    let d = HSE_HZ / 500_000;
    if d < 2 {
        2
    } else if d > 31 {
        31
    } else {
        d
    }
};
/// Crystal periods per capture: RTCPRE, then the capture prescaler's 8.
const CYCLES_PER_CAPTURE: u32 = RTCPRE * 8;
/// Intervals measured: 64 × ~256 HSI cycles ≈ 16 384, a resolution of ~0.01 %.
const INTERVALS: u32 = 64;
/// The measurement gives up after this many TIM11 overflows (2¹⁶ HSI cycles each, 4.1 ms).
const TIMEOUT_OVERFLOWS: u32 = 3;
/// A backstop on the poll loop should TIM11 not count at all: each poll is ≥ 8 cycles,
/// so this is ≥ 3 × 2¹⁶ HSI cycles.
const MAX_POLLS: u32 = 3 * 65_536 / 8;
/// The crystal's tolerance: 2 % \[ppm\].
const TOLERANCE_PPM: u32 = 20_000;
/// The HSI's factory trim at 25 °C, ±1 % (datasheet; −8 / +4.5 % over −40…105 °C, so a
/// board far from room temperature may refuse a good crystal and run on the HSI)
/// \[ppm\].
const HSI_TOLERANCE_PPM: u32 = 10_000;

/// The check, validated at build time.
pub const CHECK: ClockCheck = match ClockCheck::new(
    HSE_HZ,
    HSI_HZ,
    CYCLES_PER_CAPTURE,
    INTERVALS,
    TOLERANCE_PPM,
    HSI_TOLERANCE_PPM,
) {
    Ok(check) => check,
    Err(_) => panic!("the crystal check's settings"),
};

// TIM11 status bits (RM0090 §19.5.5).
const UIF: u32 = 1 << 0;
const CC1IF: u32 = 1 << 1;
const CC1OF: u32 = 1 << 9;

/// Measures the running crystal (HSERDY set) while the core runs on the HSI; the
/// verdict. `init`, before `freeze`.
pub fn measure(rcc: &RCC, tim: &TIM11) -> Verdict {
    // RTCPRE is 2 ..= 31, a valid divider; no RTC runs from the HSE here.
    rcc.cfgr().modify(|_, w| w.rtcpre().set(RTCPRE as u8));
    rcc.apb2enr().modify(|_, w| w.tim11en().set_bit());
    // Read back: the enable takes effect before the first TIM11 access (RM0090 §6.3.14).
    let _ = rcc.apb2enr().read();
    // SAFETY: 0b10 selects HSE_RTC, a valid TI1_RMP value.
    tim.or().write(|w| unsafe { w.rmp().bits(0b10) });
    tim.psc().write(|w| w.psc().set(0));
    tim.arr().write(|w| w.arr().set(0xFFFF));
    tim.ccmr1_input()
        .write(|w| w.cc1s().ti1().ic1psc().eight_events().ic1f().no_filter());
    // Rising edges.
    tim.ccer()
        .write(|w| w.cc1p().clear_bit().cc1np().clear_bit().cc1e().set_bit());
    tim.egr().write(|w| w.ug().set_bit());
    // SAFETY: zeros clear the rc_w0 flags; the other bits are reserved at 0.
    tim.sr().write(|w| unsafe { w.bits(0) });
    tim.cr1().write(|w| w.cen().set_bit());

    let mut count = EdgeCount::new();
    for _ in 0..MAX_POLLS {
        let sr = tim.sr().read().bits();
        // Reading CCR1 clears CC1IF.
        let capture = (sr & CC1IF != 0).then(|| tim.ccr(0).read().bits() as u16);
        let (overflowed, overcaptured) = (sr & UIF != 0, sr & CC1OF != 0);
        if overflowed || overcaptured {
            // Clears what was seen; the 1s leave the other flags as they are (rc_w0).
            let clear = (if overflowed { UIF } else { 0 }) | (if overcaptured { CC1OF } else { 0 });
            // SAFETY: only the three flag bits, as above.
            tim.sr()
                .write(|w| unsafe { w.bits((UIF | CC1IF | CC1OF) & !clear) });
        }
        count.poll(overflowed, capture, overcaptured);
        if count.intervals() >= INTERVALS || count.overflows() >= TIMEOUT_OVERFLOWS {
            break;
        }
    }

    tim.cr1().write(|w| w.cen().clear_bit());
    rcc.apb2rstr().modify(|_, w| w.tim11rst().set_bit());
    rcc.apb2rstr().modify(|_, w| w.tim11rst().clear_bit());
    rcc.apb2enr().modify(|_, w| w.tim11en().clear_bit());
    rcc.cfgr().modify(|_, w| w.rtcpre().set(0));
    CHECK.judge(&count)
}
