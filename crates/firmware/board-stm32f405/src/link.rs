//! The host link's counters that the UART task keeps for the telemetry (atomics: read
//! lock-free by the control task).

use core::sync::atomic::{AtomicU32, Ordering};

use ndo_smc_protocol::link::LinkCounters;

/// Requests accepted by the session rule (UART task).
pub static ACCEPTED: AtomicU32 = AtomicU32::new(0);
/// Frames dropped unread (UART task).
pub static DROPPED: AtomicU32 = AtomicU32::new(0);
/// Requests refused by the session rule (UART task).
pub static REFUSED: AtomicU32 = AtomicU32::new(0);
/// Requests lost to a full request queue (UART task).
pub static QUEUE_FULL: AtomicU32 = AtomicU32::new(0);
/// USART2 overruns (the UART's line interrupt).
pub static OVERRUN: AtomicU32 = AtomicU32::new(0);
/// USART2 framing errors (the UART's line interrupt).
pub static FRAMING: AtomicU32 = AtomicU32::new(0);
/// USART2 noise errors (the UART's line interrupt).
pub static NOISE: AtomicU32 = AtomicU32::new(0);
/// Laps of the receive DMA over its reader (UART task; 0 in the emulated build).
pub static DMA_LAPS: AtomicU32 = AtomicU32::new(0);

/// The UART's receive errors seen at once (its status register's ORE, FE, NE).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LineErrors {
    /// ORE: a byte lost (the last one was not taken in time).
    pub overrun: bool,
    /// FE: no stop bit (a wrong baud rate, a break).
    pub framing: bool,
    /// NE: the samples of a bit disagreed.
    pub noise: bool,
}

#[cfg(not(feature = "emulation"))]
impl LineErrors {
    /// `true` if any is set (the DMA build's line interrupt).
    pub fn any(self) -> bool {
        self.overrun || self.framing || self.noise
    }
}

/// Counts `errors` (the UART's tasks; the only writers, at one priority).
pub fn count_line_errors(errors: LineErrors) {
    let bump = |counter: &AtomicU32, set: bool| {
        if set {
            let before = counter.load(Ordering::Relaxed);
            counter.store(before.saturating_add(1), Ordering::Relaxed);
        }
    };
    bump(&OVERRUN, errors.overrun);
    bump(&FRAMING, errors.framing);
    bump(&NOISE, errors.noise);
}

/// The last save's result for the control task, which owns the service: 0 none, 1 a
/// failed save, a generation plus 2 a successful one (idle task; taken by the control
/// task).
pub static SAVED: AtomicU32 = AtomicU32::new(0);

/// Records a save's result (idle task).
pub fn saved(result: Result<u32, ()>) {
    let code = match result {
        Ok(generation) => generation.wrapping_add(2).max(2),
        Err(()) => 1,
    };
    SAVED.store(code, Ordering::Relaxed);
}

/// The result of a save finished since the last call, if any (control task).
pub fn take_saved() -> Option<Result<u32, ()>> {
    match SAVED.swap(0, Ordering::Relaxed) {
        0 => None,
        1 => Some(Err(())),
        g => Some(Ok(g.wrapping_sub(2))),
    }
}

/// Publishes the receiver's counters and the DMA's laps (UART task).
pub fn publish(c: &LinkCounters, queue_full: u32, dma_laps: u32) {
    DMA_LAPS.store(dma_laps, Ordering::Relaxed);
    ACCEPTED.store(c.accepted, Ordering::Relaxed);
    DROPPED.store(c.dropped, Ordering::Relaxed);
    REFUSED.store(c.refused, Ordering::Relaxed);
    if queue_full > 0 {
        let before = QUEUE_FULL.load(Ordering::Relaxed);
        QUEUE_FULL.store(before.saturating_add(queue_full), Ordering::Relaxed);
    }
}

/// The counters for a telemetry sample (control task); `telemetry_dropped` is its own.
pub fn counters(telemetry_dropped: u32) -> LinkCounters {
    LinkCounters {
        accepted: ACCEPTED.load(Ordering::Relaxed),
        dropped: DROPPED.load(Ordering::Relaxed),
        refused: REFUSED.load(Ordering::Relaxed),
        queue_full: QUEUE_FULL.load(Ordering::Relaxed),
        telemetry_dropped,
        uart_overrun: OVERRUN.load(Ordering::Relaxed),
        uart_framing: FRAMING.load(Ordering::Relaxed),
        uart_noise: NOISE.load(Ordering::Relaxed),
        dma_laps: DMA_LAPS.load(Ordering::Relaxed),
    }
}
