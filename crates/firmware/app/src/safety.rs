//! Faults that put the bridges in their safe state until the drive is re-armed.

use ndo_smc::Wheels;

/// Which wheel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Side {
    /// The right wheel (index 0).
    Right,
    /// The left wheel (index 1).
    Left,
}

/// A latched fault: the drive stays safe until an `Arm` command clears it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Fault {
    /// The wheel turned faster than `safety.over_speed` (runaway, or a broken encoder
    /// signal counting noise).
    OverSpeed(Side),
    /// The wheel's count did not change for `safety.stale_time_s` while its duty was at
    /// least `safety.stale_duty` (encoder disconnected, or the wheel blocked).
    EncoderStale(Side),
    /// The control period was off by more than `safety.period_tolerance` for
    /// `safety.timing_fault_time_s` (a mis-set timer, a starved or overrunning control
    /// interrupt): every speed reading was off by the same factor.
    Timing,
}

/// Over-speed and stale-encoder thresholds (validated by [`crate::AppConfig::new`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub(crate) struct SafetyLimits {
    pub(crate) over_speed: f32,
    /// Count change in one period that latches over-speed whatever the estimate says
    /// \[counts\].
    pub(crate) over_speed_counts: u32,
    pub(crate) stale_duty: f32,
    pub(crate) stale_ticks: u32,
    /// Accepted measured periods, `[min, max]` \[µs\].
    pub(crate) period_us: (u32, u32),
    pub(crate) timing_ticks: u32,
}

impl SafetyLimits {
    /// The first wheel (right first) whose estimated speed `w` [rad/s] exceeds the
    /// limit, or whose count change `moved` in the last period exceeds its backstop.
    pub(crate) fn over_speed(&self, w: Wheels<f32>, moved: Wheels<i32>) -> Option<Fault> {
        let over = w.zip_with(moved, |w, n| {
            w.abs() > self.over_speed || n.unsigned_abs() > self.over_speed_counts
        });
        first(over).map(Fault::OverSpeed)
    }

    /// Counts periods with no count change at high duty; returns the first wheel that
    /// reached the limit. `duty` is what was applied during the period just measured.
    pub(crate) fn stale(
        &self,
        periods: &mut Wheels<u32>,
        delta: Wheels<i32>,
        duty: Wheels<f32>,
    ) -> Option<Fault> {
        let next = |n: u32, (d, u): (i32, f32)| {
            if d == 0 && u.abs() >= self.stale_duty {
                n.saturating_add(1)
            } else {
                0
            }
        };
        *periods = periods.zip_with(delta.zip_with(duty, |d, u| (d, u)), next);
        first(periods.map(|n| n >= self.stale_ticks)).map(Fault::EncoderStale)
    }
}

impl SafetyLimits {
    /// Counts consecutive periods of `period_us` \[µs\] outside the accepted range;
    /// a timing fault once `timing_ticks` are reached.
    pub(crate) fn timing(&self, off_periods: &mut u32, period_us: u32) -> Option<Fault> {
        let (lo, hi) = self.period_us;
        *off_periods = if (lo..=hi).contains(&period_us) {
            0
        } else {
            off_periods.saturating_add(1)
        };
        (*off_periods >= self.timing_ticks).then_some(Fault::Timing)
    }
}

fn first(flags: Wheels<bool>) -> Option<Side> {
    if flags.right {
        Some(Side::Right)
    } else if flags.left {
        Some(Side::Left)
    } else {
        None
    }
}
