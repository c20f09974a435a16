//! USART2 RX through DMA1 Stream 5 Channel 4 (RM0090 Table 42) into a circular buffer:
//! the DMA takes every byte as it arrives, whatever the CPU does, and the UART task drains
//! the buffer at the idle line (a gap of one frame after the last byte) and at the DMA's
//! half and full marks. One interrupt per burst instead of one per byte (the emulated
//! build keeps RXNE: QEMU 7.2 models no DMA; `docs/emulation.md`). Which bytes are
//! unread, and whether the DMA lapped the reader, is `ndo_smc_app::mcu::dma_ring`'s.

use core::sync::atomic::{AtomicU8, AtomicU32, Ordering, compiler_fence};

use ndo_smc_app::mcu::dma_ring::{DmaRing, Flags, RingError};
use stm32f4xx_hal::pac::{DMA1, USART2};
use stm32f4xx_hal::rcc::{Enable, Rcc};

use crate::link::LineErrors;

/// Receive buffer \[bytes\]: half of it is 1.28 ms of the 1 Mbit/s line, far more than
/// the control task (the only one above the UART's) ever holds the drain off; a flash
/// erase (1–2 s of stalled CPU) does lap it, which is counted.
pub const RX_BUFFER: usize = 256;

/// The buffer the DMA writes (atomics: written behind the compiler's back, read with
/// a fence after the transfer counter).
static BUFFER: [AtomicU8; RX_BUFFER] = [const { AtomicU8::new(0) }; RX_BUFFER];

/// The ring, checked at build time.
const RING: DmaRing = match DmaRing::new(RX_BUFFER) {
    Ok(ring) => ring,
    Err(RingError::Len) => panic!("RX_BUFFER: an even length NDTR can hold"),
};

/// Where in the buffer the DMA was when the UART flagged an error, plus 1 (0: none):
/// set by [`line_event`], taken by the drain that follows it in the same task, which
/// marks the frame there.
static LINE_ERROR_AT: AtomicU32 = AtomicU32::new(0);

/// The stream's half and full flags (`HTIF5 | TCIF5`) `uart_marks` took from the DMA
/// for the drain (both at one priority: the drain's read of these and of the DMA's own
/// flags is one observation).
static MARKS: AtomicU32 = AtomicU32::new(0);

/// What a drain hands on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Received {
    /// The next byte.
    Byte(u8),
    /// The frame being received lost or garbled a byte: a UART error or a DMA lap.
    LineError,
}

/// The DMA stream, owned by the drain (the UART task).
pub struct DmaRx {
    dma: DMA1,
    ring: DmaRing,
}

// HISR / HIFCR bits of stream 5 (RM0090 §10.5.2).
const HTIF5: u32 = 1 << 10;
const TCIF5: u32 = 1 << 11;
const ALL5: u32 = 0b11_1101 << 6;
/// The stream.
const STREAM: usize = 5;

impl DmaRx {
    /// Starts the stream on USART2's data register, circular, with the half and full
    /// interrupts; switches USART2 to DMA reception with the idle-line and error
    /// interrupts (no RXNE interrupt). `init`, after `Serial::new`.
    pub fn start(dma: DMA1, rcc: &mut Rcc) -> Self {
        DMA1::enable(rcc);
        // SAFETY: `init`, interrupts off; USART2's receive side is this driver's alone
        // (the transmitter, `Tx`, never touches CR3's DMAR or CR1's RX interrupt bits).
        let usart = unsafe { &*USART2::ptr() };
        let st = dma.st(STREAM);
        st.cr().modify(|_, w| w.en().clear_bit());
        while st.cr().read().en().bit_is_set() {}
        // SAFETY: the stream's flag-clear bits only.
        dma.hifcr().write(|w| unsafe { w.bits(ALL5) });
        // SAFETY: the peripheral and memory addresses are USART2's DR and the static
        // buffer, which outlives the stream.
        st.par()
            .write(|w| unsafe { w.pa().bits(usart.dr().as_ptr() as u32) });
        // SAFETY: as above.
        st.m0ar()
            .write(|w| unsafe { w.m0a().bits(BUFFER.as_ptr() as u32) });
        #[allow(clippy::cast_possible_truncation)] // 256, checked by the ring
        st.ndtr().write(|w| w.ndt().set(RX_BUFFER as u16));
        st.cr().write(|w| {
            w.chsel().set(4);
            w.dir().peripheral_to_memory();
            w.circ().set_bit().minc().set_bit().pinc().clear_bit();
            w.psize().bits8().msize().bits8();
            w.pl().high();
            w.htie().set_bit().tcie().set_bit()
        });
        st.cr().modify(|_, w| w.en().set_bit());
        usart
            .cr3()
            .modify(|_, w| w.dmar().set_bit().eie().set_bit());
        usart
            .cr1()
            .modify(|_, w| w.rxneie().clear_bit().idleie().set_bit());
        Self { dma, ring: RING }
    }

    /// Hands every byte received since the last drain to `deliver`, in order, with a
    /// [`Received::LineError`] after the byte a UART error came with (at once if that was
    /// delivered before) and at a lap (the bytes the DMA overwrote are lost, none
    /// delivered).
    pub fn drain(&mut self, mut deliver: impl FnMut(Received)) {
        let error_at = LINE_ERROR_AT.swap(0, Ordering::Relaxed).checked_sub(1);
        // Flags first, then the counter (the ring's order).
        let marks = MARKS.swap(0, Ordering::Relaxed) | take_flags(&self.dma);
        let flags = Flags {
            half: marks & HTIF5 != 0,
            full: marks & TCIF5 != 0,
        };
        let ndtr = self.dma.st(STREAM).ndtr().read().ndt().bits();
        // The bytes up to NDTR are in RAM before NDTR says so (the DMA writes, then
        // counts); no load may move above the read.
        compiler_fence(Ordering::Acquire);
        let unread = self.ring.drain(ndtr, flags);
        if unread.lapped {
            deliver(Received::LineError);
            return;
        }
        // The error's position is the index after its byte; 0 wraps to the end.
        let error_after = error_at.map(|at| (at as usize + RX_BUFFER - 1) % RX_BUFFER);
        let mut pending = error_after;
        let in_range = |i: usize| unread.first.contains(&i) || unread.second.contains(&i);
        if pending.is_some_and(|i| !in_range(i)) {
            deliver(Received::LineError);
            pending = None;
        }
        for i in unread.first.clone().chain(unread.second.clone()) {
            if let Some(byte) = BUFFER.get(i) {
                deliver(Received::Byte(byte.load(Ordering::Relaxed)));
            }
            if pending == Some(i) {
                deliver(Received::LineError);
                pending = None;
            }
        }
    }

    /// Laps so far.
    pub fn laps(&self) -> u32 {
        self.ring.laps()
    }
}

/// The USART2 interrupt of the DMA build: the idle line or a receive error. Reads and
/// clears them (SR, then DR: the DMA has taken every byte before the line went idle, and
/// an errored byte's data went to the buffer), and returns the errors.
pub fn line_event() -> LineErrors {
    // SAFETY: SR and DR reads only; the transmitter reads SR too, which clears nothing
    // without the DR read that follows here.
    let usart = unsafe { &*USART2::ptr() };
    let sr = usart.sr().read();
    let errors = LineErrors {
        overrun: sr.ore().bit_is_set(),
        framing: sr.fe().bit_is_set(),
        noise: sr.nf().bit_is_set(),
    };
    if sr.idle().bit_is_set() || errors.any() || sr.pe().bit_is_set() {
        let _ = usart.dr().read();
    }
    if errors.any() {
        // SAFETY: a read of the stream's transfer counter, which the drain owns but
        // only reads too.
        let dma = unsafe { &*DMA1::ptr() };
        let ndtr = usize::from(dma.st(STREAM).ndtr().read().ndt().bits()).min(RX_BUFFER);
        #[allow(clippy::cast_possible_truncation)] // < 257
        let at = ((RX_BUFFER - ndtr) % RX_BUFFER) as u32;
        LINE_ERROR_AT.store(at + 1, Ordering::Relaxed);
    }
    errors
}

/// Reads and clears the stream's half and full flags; returns them (`HTIF5 | TCIF5`).
fn take_flags(dma: &stm32f4xx_hal::pac::dma2::RegisterBlock) -> u32 {
    let set = dma.hisr().read().bits() & (HTIF5 | TCIF5);
    // SAFETY: the stream's half and full clear bits only.
    dma.hifcr().write(|w| unsafe { w.bits(set) });
    set
}

/// The DMA interrupt (`uart_marks`): its flags to the drain's, so that it does not fire
/// again before the drain runs.
pub fn take_marks() {
    // SAFETY: the flag registers of stream 5 only; the drain, which owns the stream,
    // runs at the same priority, never during this.
    let dma = unsafe { &*DMA1::ptr() };
    MARKS.fetch_or(take_flags(dma), Ordering::Relaxed);
}
