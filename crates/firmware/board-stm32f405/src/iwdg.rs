//! The independent watchdog stretched to its longest timeout around a flash erase, which
//! stalls the CPU longer than the control task's feed interval (the idle task's saves).

use stm32f4xx_hal::pac;

/// Sets the IWDG to its longest timeout, 4096 × 256 LSI periods (22–62 s for the LSI's
/// 17–47 kHz), for a flash erase (1–2 s per 128 KiB sector, during which the CPU
/// stalls on flash reads and the control task cannot feed it); returns the PR and RLR to
/// restore. In a critical section, so the control task's feed (which relocks the
/// registers) cannot fall between the unlock and the writes.
pub fn stretch() -> (u8, u16) {
    cortex_m::interrupt::free(|_| {
        // SAFETY: register access in a critical section; the only other user is the
        // control task's feed (a write of the reload key), which cannot run here.
        let iwdg = unsafe { &*pac::IWDG::ptr() };
        // A previous update (the last restore) may still be crossing into the LSI
        // domain (up to 5 LSI periods, ~0.3 ms): PR and RLR read back, and take new
        // values, only once PVU and RVU are clear. Saves run disarmed, so the control
        // period this may delay drives nothing.
        while iwdg.sr().read().bits() != 0 {}
        let saved = (iwdg.pr().read().pr().bits(), iwdg.rlr().read().rl().bits());
        iwdg.kr().write(|w| w.key().unlock());
        iwdg.pr().write(|w| w.pr().divide_by256());
        iwdg.rlr().write(|w| w.rl().set(0x0FFF));
        iwdg.kr().write(|w| w.key().feed());
        saved
    })
}

/// Puts the IWDG back to the timeout `stretch` saved.
pub fn restore((pr, rlr): (u8, u16)) {
    cortex_m::interrupt::free(|_| {
        // SAFETY: as in `stretch`.
        let iwdg = unsafe { &*pac::IWDG::ptr() };
        // Wait until the stretched values have been taken over (PVU/RVU clear).
        while iwdg.sr().read().bits() != 0 {}
        iwdg.kr().write(|w| w.key().unlock());
        // SAFETY: `pr` was read from this register, so it is a valid divider.
        iwdg.pr().write(|w| unsafe { w.pr().bits(pr) });
        iwdg.rlr().write(|w| w.rl().set(rlr));
        iwdg.kr().write(|w| w.key().feed());
    });
}
