//! The control tick's timers: TIM2's update interrupt at the control rate (SysTick
//! pends it in QEMU, measured against TIM5), and TIM5 as the microsecond clock.

use stm32f4xx_hal::{pac, rcc};

/// SysTick as the control tick's trigger in QEMU, its rate measured against TIM5
/// first (QEMU models TIM5's count in virtual nanoseconds, but SysTick's clock is
/// whatever the emulator makes of the unmodelled RCC).
#[cfg(feature = "emulation")]
pub fn start_systick(mut syst: cortex_m::peripheral::SYST, clock: &pac::TIM5) {
    use cortex_m::peripheral::{SYST, syst::SystClkSource};
    const FULL: u32 = 0x00FF_FFFF;
    const WINDOW_US: u32 = 20_000;
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(FULL);
    syst.clear_current();
    syst.enable_counter();
    let now = || clock.cnt().read().bits();
    let (t0, c0) = (now(), SYST::get_current());
    while now().wrapping_sub(t0) < WINDOW_US {}
    let (t1, c1) = (now(), SYST::get_current());
    // SysTick counts down; 20 ms stay within its 24 bits below 800 MHz.
    let cycles = u64::from(c0.wrapping_sub(c1) & FULL);
    let hz = cycles * 1_000_000 / u64::from(t1.wrapping_sub(t0).max(1));
    let reload = hz / u64::from(crate::settings::CONTROL_HZ);
    syst.set_reload(u32::try_from(reload.clamp(2, u64::from(FULL))).unwrap_or(FULL) - 1);
    syst.clear_current();
    syst.enable_interrupt();
}

/// TIM2 (32-bit) as the control tick: an update interrupt every 1/CONTROL_HZ, from
/// the timer clock `timer_hz` \[Hz\] (84 MHz; 1 GHz in QEMU), no prescaler.
pub fn control_timer(tim: pac::TIM2, timer_hz: u32, rcc: &mut rcc::Rcc) -> pac::TIM2 {
    use stm32f4xx_hal::rcc::{Enable, Reset};
    pac::TIM2::enable(rcc);
    pac::TIM2::reset(rcc);
    tim.psc().write(|w| w.psc().set(0));
    tim.arr()
        .write(|w| w.arr().set(timer_hz / crate::settings::CONTROL_HZ - 1));
    tim.egr().write(|w| w.ug().set_bit());
    // The UG event above set UIF: clear it, so the first tick is a full period late.
    tim.sr().write(|w| w.uif().clear_bit());
    // In QEMU the timer stays off (see the app's `TickTimer`); SysTick pends its interrupt.
    if cfg!(not(feature = "emulation")) {
        tim.dier().write(|w| w.uie().set_bit());
        tim.cr1().write(|w| w.cen().set_bit());
    }
    tim
}

/// TIM5 as a free-running 1 MHz counter over the full 32-bit range (the HAL's
/// counters stop one short of 2³², which would break wrapping differences).
pub fn microsecond_clock(tim: pac::TIM5, timer_hz: u32, rcc: &mut rcc::Rcc) -> pac::TIM5 {
    use stm32f4xx_hal::rcc::{Enable, Reset};
    pac::TIM5::enable(rcc);
    pac::TIM5::reset(rcc);
    let prescaler = timer_hz / 1_000_000 - 1;
    tim.psc().write(|w| w.psc().set(prescaler as u16));
    tim.arr().write(|w| w.arr().set(u32::MAX));
    // Load the prescaler now rather than at the first overflow.
    tim.egr().write(|w| w.ug().set_bit());
    tim.cr1().write(|w| w.cen().set_bit());
    tim
}
