//! The crystal's frequency measured against the internal oscillator, and the verdict.
//!
//! The board divides the crystal (HSE) by a prescaler, input-captures every so many of
//! its periods with a 16-bit timer clocked from the internal oscillator (HSI), and feeds
//! each poll of the timer's flags to an [`EdgeCount`]; [`ClockCheck::judge`] turns the
//! count into a frequency and accepts or refuses the crystal. On the STM32F4 the path is
//! HSE / RCC_CFGR.RTCPRE → TIM11 CH1 (TIM11_OR = HSE_RTC) with the capture prescaler /8,
//! TIM11 counting HSI cycles (RM0090 §6.2.4 "HSE / RTC clock measurement").

/// Capture intervals an [`EdgeCount`] accumulates, saturating beyond this (≥ 2¹⁶ · this
/// ticks fit a `u64` many times over).
const MAX_INTERVALS: u32 = 1 << 20;

/// Captures of a free-running 16-bit timer, their intervals summed across its wraps.
///
/// A capture is an interval's end only once the one before it is known, so `n` captures
/// make `n − 1` intervals. The timer's overflows between two captures are counted (its
/// update flag), so an interval longer than the 2¹⁶-tick period is measured, not aliased.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EdgeCount {
    last: Option<u16>,
    /// Overflows since the last capture.
    wraps: u64,
    intervals: u32,
    ticks: u64,
    overflows: u32,
    lost: bool,
}

impl EdgeCount {
    /// Nothing captured.
    pub const fn new() -> Self {
        Self {
            last: None,
            wraps: 0,
            intervals: 0,
            ticks: 0,
            overflows: 0,
            lost: false,
        }
    }

    /// One poll of the timer: `overflowed` if its update flag was set (and cleared),
    /// `capture` the capture register if its capture flag was set, `overcaptured` if the
    /// timer says a capture was overwritten unread (the poll was too slow: an interval
    /// is missing, so the count is void).
    ///
    /// Both flags in one poll: a capture in the upper half of the range came before the
    /// wrap, one in the lower half after it (the polls are far less than half a timer
    /// period apart).
    pub fn poll(&mut self, overflowed: bool, capture: Option<u16>, overcaptured: bool) {
        self.lost |= overcaptured;
        match capture {
            Some(c) if overflowed && c >= 0x8000 => {
                self.capture(c);
                self.wrap();
            }
            Some(c) => {
                if overflowed {
                    self.wrap();
                }
                self.capture(c);
            }
            None if overflowed => self.wrap(),
            None => {}
        }
    }

    fn wrap(&mut self) {
        self.overflows = self.overflows.saturating_add(1);
        if self.last.is_some() {
            self.wraps = self.wraps.saturating_add(1);
        }
    }

    fn capture(&mut self, c: u16) {
        if let Some(last) = self.last
            && self.intervals < MAX_INTERVALS
        {
            // c − last + 2¹⁶ · wraps, never negative: with no wrap c > last.
            let span = (u64::from(c) + (self.wraps << 16)).saturating_sub(u64::from(last));
            self.ticks = self.ticks.saturating_add(span);
            self.intervals += 1;
        }
        self.last = Some(c);
        self.wraps = 0;
    }

    /// Complete intervals so far.
    pub const fn intervals(&self) -> u32 {
        self.intervals
    }

    /// Their total length \[timer ticks\].
    pub const fn ticks(&self) -> u64 {
        self.ticks
    }

    /// Timer overflows seen, from the first poll on: the measurement's own clock, for
    /// its timeout (one per 2¹⁶ ticks).
    pub const fn overflows(&self) -> u32 {
        self.overflows
    }

    /// `true` once any capture was seen.
    pub const fn any_edge(&self) -> bool {
        self.last.is_some()
    }
}

/// What the measurement says about the crystal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Verdict {
    /// Within tolerance of the configured frequency: use it.
    Accepted {
        /// The measured frequency \[Hz\].
        measured_hz: u32,
    },
    /// Off by more than the tolerance: another crystal than the build expects.
    OffFrequency {
        /// The measured frequency \[Hz\].
        measured_hz: u32,
    },
    /// No capture at all: the divided crystal clock never reached the timer (a dead
    /// oscillator that still reported ready).
    NoEdges,
    /// Captures came, but fewer than the check needs before its timeout: the signal
    /// stopped or is far slower than any crystal.
    TooFewEdges {
        /// Intervals measured.
        intervals: u32,
    },
    /// A capture was overwritten before it was read: the signal is far faster than the
    /// configured crystal (or the poll loop was interrupted), the count is void.
    Unreadable,
}

impl Verdict {
    /// `true` if the crystal may drive the clock tree.
    pub const fn accepted(self) -> bool {
        matches!(self, Self::Accepted { .. })
    }
}

/// A field of [`ClockCheck`] that cannot be used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum ClockCheckError {
    /// `configured_hz` is 0.
    ConfiguredHz,
    /// `reference_hz` is 0 or above 1 GHz.
    ReferenceHz,
    /// `cycles_per_capture` is 0 or above 4096.
    CyclesPerCapture,
    /// `intervals` is 0 or above the count's limit (2²⁰).
    Intervals,
    /// `tolerance_ppm` is 0 or ≥ 10⁶.
    TolerancePpm,
    /// `reference_tolerance_ppm` is ≥ 10⁶.
    ReferenceTolerancePpm,
}

/// How the crystal is measured and judged.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ClockCheck {
    /// The crystal the build expects \[Hz\].
    pub configured_hz: u32,
    /// The timer's clock, the internal oscillator's nominal frequency \[Hz\].
    pub reference_hz: u32,
    /// Crystal periods per capture (the prescaler to the timer × the capture prescaler).
    pub cycles_per_capture: u32,
    /// Intervals the measurement needs.
    pub intervals: u32,
    /// How far the crystal may be off \[ppm\].
    pub tolerance_ppm: u32,
    /// How far the reference itself may be off \[ppm\]: the window widens by it, so
    /// that a crystal within `tolerance_ppm` is accepted whatever the reference's error
    /// within this (and one off by more than about the sum of both is refused).
    pub reference_tolerance_ppm: u32,
}

impl ClockCheck {
    /// A checked configuration; the field that cannot be used otherwise.
    ///
    /// # Errors
    /// [`ClockCheckError`] names the field.
    pub const fn new(
        configured_hz: u32,
        reference_hz: u32,
        cycles_per_capture: u32,
        intervals: u32,
        tolerance_ppm: u32,
        reference_tolerance_ppm: u32,
    ) -> Result<Self, ClockCheckError> {
        if configured_hz == 0 {
            return Err(ClockCheckError::ConfiguredHz);
        }
        // The bounds keep the arithmetic in u64: 2²⁰ intervals · 2¹² cycles · 2³⁰ Hz.
        if reference_hz == 0 || reference_hz > 1_000_000_000 {
            return Err(ClockCheckError::ReferenceHz);
        }
        if cycles_per_capture == 0 || cycles_per_capture > 4096 {
            return Err(ClockCheckError::CyclesPerCapture);
        }
        if intervals == 0 || intervals > MAX_INTERVALS {
            return Err(ClockCheckError::Intervals);
        }
        if tolerance_ppm == 0 || tolerance_ppm >= 1_000_000 {
            return Err(ClockCheckError::TolerancePpm);
        }
        if reference_tolerance_ppm >= 1_000_000 {
            return Err(ClockCheckError::ReferenceTolerancePpm);
        }
        Ok(Self {
            configured_hz,
            reference_hz,
            cycles_per_capture,
            intervals,
            tolerance_ppm,
            reference_tolerance_ppm,
        })
    }

    /// The crystal frequency `count` measured \[Hz\] (saturating), `None` without a
    /// complete interval: intervals · cycles per capture · reference Hz / ticks.
    pub fn measured_hz(&self, count: &EdgeCount) -> Option<u32> {
        if count.intervals == 0 || count.ticks == 0 {
            return None;
        }
        // At most 2²⁰ · 2¹² · 2³⁰ (the constructor's bounds): no overflow in u64.
        let cycles = u64::from(count.intervals) * u64::from(self.cycles_per_capture);
        let ticks = count.ticks;
        // Rounded to the nearest hertz.
        let hz = (cycles * u64::from(self.reference_hz)).saturating_add(ticks / 2) / ticks;
        Some(u32::try_from(hz).unwrap_or(u32::MAX))
    }

    /// The verdict on what `count` measured, once the measurement ended (enough
    /// intervals, or its timeout).
    pub fn judge(&self, count: &EdgeCount) -> Verdict {
        if count.lost {
            return Verdict::Unreadable;
        }
        if !count.any_edge() {
            return Verdict::NoEdges;
        }
        let measured = match self.measured_hz(count) {
            Some(hz) if count.intervals >= self.intervals => hz,
            _ => {
                return Verdict::TooFewEdges {
                    intervals: count.intervals,
                };
            }
        };
        // The crystal is f · (1 ± t) and the reference counts at r_hz · (1 ± r), so the
        // count reads f_true / (1 ± r): accept f_m · (1 − r) ≤ f · (1 + t) and
        // f_m · (1 + r) ≥ f · (1 − t), in ppm.
        // Below 2³² · 2 · 10⁶ < 2⁵⁴.
        let (f, m) = (u64::from(self.configured_hz), u64::from(measured));
        let (t, r) = (
            u64::from(self.tolerance_ppm),
            u64::from(self.reference_tolerance_ppm),
        );
        let ppm = 1_000_000;
        let within = m * (ppm - r) <= f * (ppm + t) && m * (ppm + r) >= f * (ppm - t);
        if within {
            Verdict::Accepted {
                measured_hz: measured,
            }
        } else {
            Verdict::OffFrequency {
                measured_hz: measured,
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]
mod tests {
    use super::*;

    /// The board's: 8 MHz crystal, HSI 16 MHz, HSE / 16 then / 8, 64 intervals, 2 % + 1 %.
    fn check() -> ClockCheck {
        ClockCheck::new(8_000_000, 16_000_000, 128, 64, 20_000, 10_000).unwrap()
    }

    /// The polls a timer at `reference_hz` makes of a crystal at `crystal_hz` divided
    /// by `per_capture`, polling every `poll_ticks` ticks for `total_ticks` ticks.
    fn simulate(
        crystal_hz: f64,
        reference_hz: f64,
        per_capture: f64,
        poll_ticks: u64,
        total_ticks: u64,
    ) -> EdgeCount {
        let interval = per_capture / crystal_hz * reference_hz; // ticks per capture
        let mut count = EdgeCount::new();
        let mut next_capture = interval * 0.37; // an arbitrary phase
        let mut pending_capture: Option<u16> = None;
        let mut overcaptured = false;
        let mut pending_overflow = false;
        let mut t = 0u64;
        while t < total_ticks {
            let end = t + poll_ticks;
            for tick in t..end {
                if tick % 65_536 == 65_535 {
                    pending_overflow = true;
                }
                #[allow(clippy::cast_precision_loss)]
                while next_capture <= tick as f64 {
                    if pending_capture.is_some() {
                        overcaptured = true;
                    }
                    #[allow(clippy::cast_possible_truncation)]
                    let value = (tick % 65_536) as u16;
                    pending_capture = Some(value);
                    next_capture += interval;
                }
            }
            count.poll(pending_overflow, pending_capture.take(), overcaptured);
            pending_overflow = false;
            overcaptured = false;
            t = end;
        }
        count
    }

    #[test]
    fn the_configured_crystal_is_measured_to_a_few_ppm_and_accepted() {
        let count = simulate(8e6, 16e6, 128.0, 7, 17_000);
        let c = check();
        assert!(count.intervals() >= 64, "{count:?}");
        let hz = c.measured_hz(&count).unwrap();
        assert!(hz.abs_diff(8_000_000) < 1_000, "{hz}");
        assert!(c.judge(&count).accepted());
    }

    #[test]
    fn a_twelve_megahertz_crystal_in_an_eight_megahertz_build_is_refused() {
        let count = simulate(12e6, 16e6, 128.0, 7, 17_000);
        match check().judge(&count) {
            Verdict::OffFrequency { measured_hz } => {
                assert!(measured_hz.abs_diff(12_000_000) < 2_000, "{measured_hz}");
            }
            v => panic!("{v:?}"),
        }
    }

    #[test]
    fn the_internal_oscillators_own_error_does_not_refuse_a_good_crystal() {
        // The crystal 1.99 % off and the HSI 1 % the other way: the count reads 3 % off,
        // accepted, either side (at exactly 2 % the count's last tick decides).
        for (xtal, hsi) in [(1.0199, 0.99), (0.9801, 1.01), (1.0, 0.99), (1.0, 1.01)] {
            let count = simulate(8e6 * xtal, 16e6 * hsi, 128.0, 7, 17_000);
            let v = check().judge(&count);
            assert!(v.accepted(), "{xtal} {hsi}: {v:?}");
        }
        // One off by more than (1.02 · 1.01 / 0.99 − 1) = 4.06 % is refused whatever the
        // HSI's 1 % does: 4.2 % either side.
        for (xtal, hsi) in [(1.042, 0.99), (1.042, 1.01), (0.958, 0.99), (0.958, 1.01)] {
            let count = simulate(8e6 * xtal, 16e6 * hsi, 128.0, 7, 17_000);
            let v = check().judge(&count);
            assert!(!v.accepted(), "{xtal} {hsi}: {v:?}");
        }
        // 25 MHz in a 26 MHz build (3.8 % off) is refused on an exact HSI, but not when
        // the HSI is 1 % slow: between 2 % and 4.06 % the HSI's own error decides.
        let c = ClockCheck::new(26_000_000, 16_000_000, 248, 64, 20_000, 10_000).unwrap();
        let exact = simulate(25e6, 16e6, 248.0, 7, 17_000);
        assert!(!c.judge(&exact).accepted(), "{:?}", c.judge(&exact));
        let slow = simulate(25e6, 16e6 * 0.99, 248.0, 7, 17_000);
        assert!(c.judge(&slow).accepted(), "{:?}", c.judge(&slow));
        // Beyond 2 % + 1 % with an exact HSI, either side.
        for xtal in [1.032, 0.968] {
            let count = simulate(8e6 * xtal, 16e6, 128.0, 7, 17_000);
            assert!(!check().judge(&count).accepted(), "{xtal}");
        }
    }

    #[test]
    fn no_edges_is_a_dead_crystal_and_too_few_a_stopped_one() {
        let mut count = EdgeCount::new();
        for _ in 0..10 {
            count.poll(true, None, false);
        }
        assert_eq!(check().judge(&count), Verdict::NoEdges);
        assert_eq!(count.overflows(), 10);
        count.poll(false, Some(100), false);
        count.poll(false, Some(356), false);
        assert_eq!(check().judge(&count), Verdict::TooFewEdges { intervals: 1 });
        // A signal 100× too slow: within a 12 ms timeout it gives too few intervals.
        let slow = simulate(8e4, 16e6, 128.0, 7, 3 * 65_536);
        assert!(
            matches!(check().judge(&slow), Verdict::TooFewEdges { .. }),
            "{:?}",
            check().judge(&slow)
        );
    }

    #[test]
    fn intervals_across_the_timers_wrap_are_measured_not_aliased() {
        // Captures 70 000 ticks apart, longer than the counter's period.
        let count = simulate(16e6 / 70_000.0, 16e6, 1.0, 5, 10 * 65_536);
        assert!(count.intervals() >= 8, "{count:?}");
        let per = count.ticks() / u64::from(count.intervals());
        assert!(per.abs_diff(70_000) <= 1, "{per}");
        // A capture and a wrap in the same poll, either order.
        let mut before = EdgeCount::new();
        before.poll(false, Some(60_000), false);
        before.poll(true, Some(65_500), false); // captured, then wrapped
        before.poll(false, Some(5_000), false);
        assert_eq!(before.ticks(), 5_000 + 65_536 - 60_000);
        let mut after = EdgeCount::new();
        after.poll(false, Some(60_000), false);
        after.poll(true, Some(10), false); // wrapped, then captured
        assert_eq!(after.ticks(), 10 + 65_536 - 60_000);
        assert_eq!(after.intervals(), 1);
    }

    #[test]
    fn an_overwritten_capture_voids_the_count() {
        // 50 MHz where 8 are expected, polled too slowly for it: captures are lost.
        let count = simulate(50e6, 16e6, 16.0, 40, 17_000);
        assert_eq!(check().judge(&count), Verdict::Unreadable);
    }

    #[test]
    fn each_unusable_field_is_named() {
        type Fields = (u32, u32, u32, u32, u32, u32);
        let ok: Fields = (8_000_000, 16_000_000, 128, 64, 20_000, 10_000);
        let with = |f: fn(&mut Fields)| {
            let mut a = ok;
            f(&mut a);
            ClockCheck::new(a.0, a.1, a.2, a.3, a.4, a.5).unwrap_err()
        };
        assert_eq!(with(|a| a.0 = 0), ClockCheckError::ConfiguredHz);
        assert_eq!(with(|a| a.1 = 0), ClockCheckError::ReferenceHz);
        assert_eq!(with(|a| a.1 = 1_000_000_001), ClockCheckError::ReferenceHz);
        assert_eq!(with(|a| a.2 = 0), ClockCheckError::CyclesPerCapture);
        assert_eq!(with(|a| a.2 = 4097), ClockCheckError::CyclesPerCapture);
        assert_eq!(with(|a| a.3 = 0), ClockCheckError::Intervals);
        assert_eq!(
            with(|a| a.3 = MAX_INTERVALS + 1),
            ClockCheckError::Intervals
        );
        assert_eq!(with(|a| a.4 = 0), ClockCheckError::TolerancePpm);
        assert_eq!(
            with(|a| a.5 = 1_000_000),
            ClockCheckError::ReferenceTolerancePpm
        );
    }
}
