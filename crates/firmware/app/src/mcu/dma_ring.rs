//! A circular DMA receive buffer read behind the DMA: where the unread bytes are, and
//! whether the DMA lapped the reader (an overrun, counted; the bytes are dropped).
//!
//! The DMA writes the buffer round and round; its transfer counter (the STM32's NDTR)
//! counts down from the buffer's length, so it writes at `len − NDTR`. It raises a
//! half-transfer flag when it reaches `len / 2` and a transfer-complete flag when it
//! wraps to 0. A drain (the UART's idle-line interrupt, or either DMA flag's) reads
//! and clears the flags first, then the counter, then the bytes up to it.
//!
//! The position alone cannot tell a lap (the DMA `len` bytes further reads the same);
//! the flags can: a boundary flag the path since the last drain does not cross means
//! the DMA went round. A flag coalesces, though (two crossings of a boundary set it
//! once), so a drain that finds both flags set cannot tell a path that crosses both from
//! one that also went round: it counts a lap too. That takes a drain at least half a
//! buffer behind (a quarter, when a flag is still owed from the last drain; below),
//! which the half and full interrupts prevent unless the CPU stalls (a flash erase) or
//! the interrupt is held off that long.
//!
//! Bytes may land between the flag read and the counter read (an interrupt above the
//! drain's in between): a boundary they reach has no flag yet, which then shows at the
//! next drain. That holds as long as at most `len / 4` bytes come in that window
//! (the tests' bound; at 1 Mbit/s and 256 bytes, 640 µs).

use core::ops::Range;

/// The DMA's boundary flags a drain found set (and cleared).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Flags {
    /// Half transfer: the DMA reached `len / 2`.
    pub half: bool,
    /// Transfer complete: the DMA wrapped to 0.
    pub full: bool,
}

/// The unread bytes of one drain: `first` then `second` (the part after the wrap),
/// both indices into the buffer; empty, and `lapped`, if the DMA overran the reader.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Unread {
    /// From the read position up to the DMA's or the buffer's end.
    pub first: Range<usize>,
    /// From the buffer's start up to the DMA's position, after a wrap.
    pub second: Range<usize>,
    /// The DMA lapped the reader (or may have: both flags set): the buffer's bytes
    /// are dropped and the reader restarts at the DMA's position.
    pub lapped: bool,
}

impl Unread {
    /// Bytes to read.
    pub fn len(&self) -> usize {
        self.first.len() + self.second.len()
    }

    /// `true` if there is nothing to read.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A buffer length the ring cannot use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum RingError {
    /// `len` must be even (the half-transfer boundary) and in 2 ..= 65 534.
    Len,
}

/// The reader's side of a circular DMA buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DmaRing {
    len: usize,
    read: usize,
    /// A boundary the last drain's path crossed, whose flag it had not seen yet.
    owed: Flags,
    laps: u32,
}

impl DmaRing {
    /// A reader at position 0 of a `len`-byte buffer (the DMA's start).
    ///
    /// # Errors
    /// [`RingError::Len`] if `len` is odd, 0 or above 65 534 (NDTR is 16 bits).
    pub const fn new(len: usize) -> Result<Self, RingError> {
        if len < 2 || len > 65_534 || !len.is_multiple_of(2) {
            return Err(RingError::Len);
        }
        Ok(Self {
            len,
            read: 0,
            owed: Flags {
                half: false,
                full: false,
            },
            laps: 0,
        })
    }

    /// The buffer's length \[bytes\].
    pub const fn capacity(&self) -> usize {
        self.len
    }

    /// Laps counted so far (saturating).
    pub const fn laps(&self) -> u32 {
        self.laps
    }

    /// One drain: `flags` as read (and cleared) first, then `ndtr`, the DMA's transfer
    /// counter (`len` or 0 at the buffer's start; larger values are taken as `len`).
    /// Returns the bytes to read now; the reader is then past them.
    pub fn drain(&mut self, ndtr: u16, flags: Flags) -> Unread {
        let len = self.len;
        let write = (len - usize::from(ndtr).min(len)) % len;
        let avail = (write + len - self.read) % len;
        // The DMA reached `at` on the way from the read position to `write`, and when.
        let distance = |at: usize| (at + len - self.read) % len;
        let crossed = |at: usize| {
            let d = distance(at);
            d != 0 && d <= avail
        };
        let (half_at, full_at) = (len / 2, 0);
        let half = crossed(half_at) || self.owed.half;
        let full = crossed(full_at) || self.owed.full;
        // A flag the path does not explain, or both (a lap would look the same).
        let unexplained = (flags.half && !half) || (flags.full && !full);
        let lapped = unexplained || (flags.half && flags.full);
        // A boundary crossed without its flag was crossed after the flag read: its flag
        // shows next time. After a lap the path is unknown: any boundary within the
        // window's reach (`len / 4`) before the DMA's position may have been crossed
        // (again) after the flag read, seen flag or not.
        let recent = |at: usize| (write + len - at) % len < len / 4;
        let owed = |seen: bool, at: usize| {
            if lapped {
                recent(at)
            } else {
                !seen && crossed(at)
            }
        };
        self.owed = Flags {
            half: owed(flags.half, half_at),
            full: owed(flags.full, full_at),
        };
        let unread = if lapped {
            self.laps = self.laps.saturating_add(1);
            Unread {
                first: write..write,
                second: 0..0,
                lapped: true,
            }
        } else if self.read + avail <= len {
            Unread {
                first: self.read..self.read + avail,
                second: 0..0,
                lapped: false,
            }
        } else {
            Unread {
                first: self.read..len,
                second: 0..self.read + avail - len,
                lapped: false,
            }
        };
        self.read = write;
        unread
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]
mod tests {
    extern crate std;
    use super::*;
    use proptest::prelude::*;
    use std::{vec, vec::Vec};

    /// The DMA: writes a numbered stream round a buffer, sets the flags as the STM32's
    /// does.
    struct Dma {
        buf: Vec<u64>,
        pos: usize,
        written: u64,
        flags: Flags,
    }

    impl Dma {
        fn new(len: usize) -> Self {
            Self {
                buf: vec![u64::MAX; len],
                pos: 0,
                written: 0,
                flags: Flags::default(),
            }
        }

        fn write(&mut self, n: usize) {
            let len = self.buf.len();
            for _ in 0..n {
                self.buf[self.pos] = self.written;
                self.written += 1;
                self.pos = (self.pos + 1) % len;
                if self.pos == len / 2 {
                    self.flags.half = true;
                }
                if self.pos == 0 {
                    self.flags.full = true;
                }
            }
        }

        fn ndtr(&self, zero_at_start: bool) -> u16 {
            let len = self.buf.len();
            let left = if self.pos == 0 && zero_at_start {
                0
            } else {
                len - self.pos
            };
            u16::try_from(left).unwrap()
        }
    }

    #[derive(Clone, Debug)]
    enum Op {
        /// The UART receives this many bytes.
        Receive(usize),
        /// A drain; this many bytes land between its flag read and its counter read;
        /// `true`: NDTR reads 0 rather than `len` at the buffer's start.
        Drain(usize, bool),
    }

    fn ops(len: usize) -> impl Strategy<Value = Vec<Op>> {
        let op = prop_oneof![
            3 => (0..=len / 2 + 2).prop_map(Op::Receive),
            1 => (0..=3 * len).prop_map(Op::Receive),
            3 => any::<bool>().prop_map(|z| Op::Drain(0, z)),
            1 => (1..len / 4 + 1, any::<bool>()).prop_map(|(r, z)| Op::Drain(r, z)),
        ];
        proptest::collection::vec(op, 1..200)
    }

    fn run(len: usize, ops: &[Op]) -> Result<(), TestCaseError> {
        let mut dma = Dma::new(len);
        let mut ring = DmaRing::new(len).unwrap();
        // The stream position the reader has reached (by delivery or a lap's restart).
        let mut next = 0u64;
        let mut last_lapped = false;
        for op in ops {
            match *op {
                Op::Receive(n) => dma.write(n),
                Op::Drain(race, zero) => {
                    let flags = core::mem::take(&mut dma.flags);
                    dma.write(race);
                    let gap = dma.written - next;
                    let unread = ring.drain(dma.ndtr(zero), flags);
                    if gap >= len as u64 {
                        prop_assert!(unread.lapped, "a lap of {gap} bytes not counted");
                    }
                    if unread.lapped {
                        // Both flags with a small gap: one owed from the last drain.
                        prop_assert!(
                            gap >= len as u64 / 4 || last_lapped,
                            "a lap counted {gap} bytes behind"
                        );
                        prop_assert!(unread.is_empty());
                    } else {
                        let got: Vec<u64> = dma.buf[unread.first.clone()]
                            .iter()
                            .chain(&dma.buf[unread.second.clone()])
                            .copied()
                            .collect();
                        let want: Vec<u64> = (next..dma.written).collect();
                        prop_assert_eq!(got, want);
                    }
                    next = dma.written;
                    last_lapped = unread.lapped;
                }
            }
        }
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2_000))]

        #[test]
        fn every_byte_once_in_order_or_a_counted_lap(
            case in prop_oneof![Just(4usize), Just(16), Just(64)]
                .prop_flat_map(|len| (Just(len), ops(len)))
        ) {
            run(case.0, &case.1)?;
        }
    }

    #[test]
    fn a_reader_that_keeps_up_sees_no_lap() {
        let mut dma = Dma::new(16);
        let mut ring = DmaRing::new(16).unwrap();
        let mut total = 0;
        for chunk in [3, 5, 8, 7, 1, 8, 8, 0, 2] {
            dma.write(chunk);
            let unread = ring.drain(dma.ndtr(false), core::mem::take(&mut dma.flags));
            assert!(!unread.lapped);
            total += unread.len();
        }
        assert_eq!(total, 42);
        assert_eq!(ring.laps(), 0);
    }

    #[test]
    fn a_whole_buffer_unread_is_a_lap_though_the_position_is_the_same() {
        let mut dma = Dma::new(16);
        let mut ring = DmaRing::new(16).unwrap();
        dma.write(5);
        assert_eq!(
            ring.drain(dma.ndtr(false), core::mem::take(&mut dma.flags))
                .len(),
            5
        );
        dma.write(16);
        let unread = ring.drain(dma.ndtr(false), core::mem::take(&mut dma.flags));
        assert!(unread.lapped && unread.is_empty());
        assert_eq!(ring.laps(), 1);
        // Then on as before.
        dma.write(4);
        let unread = ring.drain(dma.ndtr(false), core::mem::take(&mut dma.flags));
        assert_eq!(
            (unread.lapped, unread.first, unread.second),
            (false, 5..9, 0..0)
        );
    }

    #[test]
    fn the_unread_bytes_wrap_in_two_ranges() {
        let mut ring = DmaRing::new(16).unwrap();
        // 12 bytes (half flag), then 8 more across the wrap (full flag).
        assert_eq!(
            ring.drain(
                4,
                Flags {
                    half: true,
                    full: false
                }
            )
            .first,
            0..12
        );
        let unread = ring.drain(
            12,
            Flags {
                half: false,
                full: true,
            },
        );
        assert_eq!((unread.first, unread.second), (12..16, 0..4));
    }

    #[test]
    fn a_boundary_reached_after_the_flag_read_is_owed_not_a_lap() {
        let mut ring = DmaRing::new(16).unwrap();
        // Bytes 6 to 8 came between the flag read (nothing) and NDTR (8 left).
        assert_eq!(ring.drain(8, Flags::default()).first, 0..8);
        // Its half flag now, with 2 more bytes: explained by the owed crossing.
        let unread = ring.drain(
            6,
            Flags {
                half: true,
                full: false,
            },
        );
        assert!(!unread.lapped);
        assert_eq!(unread.first, 8..10);
        // The same flag again without a crossing: the DMA went round.
        assert!(
            ring.drain(
                6,
                Flags {
                    half: true,
                    full: false
                }
            )
            .lapped
        );
    }

    #[test]
    fn only_even_lengths_that_ndtr_can_hold() {
        assert_eq!(DmaRing::new(0), Err(RingError::Len));
        assert_eq!(DmaRing::new(7), Err(RingError::Len));
        assert_eq!(DmaRing::new(65_536), Err(RingError::Len));
        assert_eq!(DmaRing::new(256).map(|r| r.capacity()), Ok(256));
    }
}
