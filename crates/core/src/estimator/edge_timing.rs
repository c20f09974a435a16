//! The edge-timing (M/T) estimator: the counts moved between the last edge of an earlier
//! period and the last edge of this one, over the time between those two edges, as a
//! free-running capture timer measured them.
//!
//! - **Edge positions.** The counter is the floor of the angle, so an edge counted upwards
//!   into count n lies at angle n, one counted downwards into n at n + 1. The estimator
//!   times edge *positions* (count + 1 after a downward edge), so a count flickering
//!   between n and n + 1 moves nothing and a reversal between the two edges gives the mean
//!   speed over the interval. The direction of a period's last edge is taken from the sign
//!   of its net movement (a reversal inside one period with net movement the other way
//!   misplaces that edge by one count).
//! - **No edge in the period.** The wheel cannot have moved a whole count since the last
//!   edge, so the speed is bounded by one count over the time since it: the previous
//!   estimate, limited to that bound (decaying as 1/t). After [`STANDSTILL_PERIODS`]
//!   without an edge the wheel is at rest: exactly zero, and the timing starts afresh at
//!   the next edge (which is how a timer wrap during a long rest is never misread).
//! - **The first edge** after a reset or a rest only starts the timing (speed 0): there is
//!   no earlier edge to time it from.
//! - **Arithmetic.** Times are wrapping `u32` timer ticks (the wrapping difference, exact
//!   for intervals below 2³¹ ticks); the ratio is formed in integers, counts per period in
//!   units of 2⁻¹⁶, and handed to the scalar in three exact pieces, so f32 and Q16.16 see
//!   the same number.

use super::{EncoderCounter, EstimatorParams, EstimatorState, SpeedEstimate, SpeedEstimator};
use crate::{ConfigError, Field, Scalar, Wheels};

/// The timer readings of one sampling instant, in ticks of a free-running wrapping
/// 32-bit timer (the rate is [`EstimatorParams::timer_hz`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct EdgeTimes {
    /// The timer's value captured at each wheel's last counter edge [ticks].
    pub last_edge: Wheels<u32>,
    /// The timer's value at the sampling instant (when the counters were read) [ticks].
    pub now: u32,
}

/// Periods without an edge after which a wheel is at rest (speed exactly zero): speeds
/// below one count per 250 periods (0.017 rad/s for 1440 counts/rev at 1 kHz) read zero.
pub const STANDSTILL_PERIODS: u32 = 250;

/// The most timer ticks per control period [`SpeedEstimator::new`] accepts (2²³: 8.4 GHz
/// at 1 kHz), so that the standstill time stays below 2³¹ ticks and the ratio in 64 bits.
pub const MAX_TICKS_PER_PERIOD: f64 = 8_388_608.0;

/// The validated timer of an edge-timing estimator (zero for the other kinds).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub(super) struct EdgeTimer {
    /// Timer ticks per control period, times 2¹⁶.
    ticks_per_period: i64,
    /// [`STANDSTILL_PERIODS`] in ticks.
    standstill: u32,
}

impl EdgeTimer {
    /// The timer of `params` at period `ts` \[s\].
    ///
    /// # Errors
    /// [`Field::TimerHz`]: zero ([`ConfigError::NonPositive`]), or below one tick per period
    /// or above [`MAX_TICKS_PER_PERIOD`] ([`ConfigError::Unstable`]).
    pub(super) fn new(params: &EstimatorParams, ts: f64) -> Result<Self, ConfigError> {
        if params.timer_hz == 0 {
            return Err(ConfigError::NonPositive(Field::TimerHz));
        }
        let ticks = f64::from(params.timer_hz) * ts;
        if !(1.0..=MAX_TICKS_PER_PERIOD).contains(&ticks) {
            return Err(ConfigError::Unstable(Field::TimerHz));
        }
        // Both within range by the check above: ≤ 2³⁹ and ≤ 2³¹.
        #[allow(clippy::cast_possible_truncation)]
        Ok(Self {
            ticks_per_period: libm::round(ticks * 65_536.0) as i64,
            standstill: libm::ceil(ticks * f64::from(STANDSTILL_PERIODS)) as u32,
        })
    }

    /// `counts` counts over `ticks` timer ticks, in counts per period times 2¹⁶, rounded
    /// to nearest; `ticks` > 0.
    fn rate(&self, counts: i32, ticks: u32) -> i64 {
        // |counts| ≤ 2¹⁵ and ticks_per_period ≤ 2³⁹: the product stays below 2⁵⁵.
        let counts = i64::from(counts.clamp(-32_768, 32_768));
        let ticks = i64::from(ticks.max(1));
        let num = counts.saturating_mul(self.ticks_per_period);
        let half = ticks.checked_div(2).unwrap_or(0);
        let half = if num < 0 { half.saturating_neg() } else { half };
        num.saturating_add(half).checked_div(ticks).unwrap_or(0)
    }
}

/// A number of counts per period in units of 2⁻¹⁶ as the scalar: integer part and two
/// 8-bit fractions, each exact in f32 and in Q16.16, so both get the same value
/// (saturating where the scalar's range ends).
fn from_q16<S: Scalar>(q: i64) -> S {
    #[allow(clippy::cast_possible_truncation)] // clamped to i32 first
    let q = q.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32;
    let whole = S::from_count(q >> 16);
    let high = S::from_count((q >> 8) & 0xFF).shift_down(8);
    let low = S::from_count(q & 0xFF).shift_down(16);
    whole.add(high).add(low)
}

/// One wheel's timing memory: the reference edge the next one is timed from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct EdgeRef {
    /// The timer's value at the reference edge [ticks].
    time: u32,
    /// The reference edge was counted downwards (its position is the count + 1).
    down: bool,
    /// A reference edge exists (false after a reset and at rest).
    timed: bool,
}

impl<S: Scalar> SpeedEstimator<S> {
    /// One period of the edge-timing kind; without `times` (a caller with no capture
    /// timer) the plain count difference, and the timing starts afresh.
    #[inline(never)]
    pub(super) fn edge_step<C: EncoderCounter>(
        &self,
        state: &mut EstimatorState<S, C>,
        counts: Wheels<C>,
        times: Option<EdgeTimes>,
    ) -> SpeedEstimate<S> {
        let moved = Self::moved(state, counts);
        match times {
            None => {
                state.speed = moved.map(S::from_count);
                state.edges = Wheels::splat(EdgeRef::default());
            }
            Some(times) => {
                let wheel = |moved, edge, last, reference: &mut EdgeRef| {
                    self.edge_wheel(moved, edge, times.now, last, reference)
                };
                let mut refs = state.edges;
                state.speed = Wheels::new(
                    wheel(
                        moved.right,
                        times.last_edge.right,
                        state.speed.right,
                        &mut refs.right,
                    ),
                    wheel(
                        moved.left,
                        times.last_edge.left,
                        state.speed.left,
                        &mut refs.left,
                    ),
                );
                state.edges = refs;
            }
        }
        self.estimate(state, moved)
    }

    /// One wheel: `moved` counts this period, its last edge at `edge` and the sample at
    /// `now` \[ticks\], the previous estimate `last` \[counts per period\].
    fn edge_wheel(&self, moved: i32, edge: u32, now: u32, last: S, reference: &mut EdgeRef) -> S {
        let timer = &self.timer;
        if moved != 0 {
            let down = moved < 0;
            let speed = if reference.timed {
                let ticks = edge.wrapping_sub(reference.time);
                // Edge positions: the count, + 1 after a downward edge.
                let travelled = moved
                    .saturating_add(i32::from(down))
                    .saturating_sub(i32::from(reference.down));
                if ticks == 0 || ticks > timer.standstill.saturating_add(timer.standstill) {
                    // A capture out of order or far too old: time from this edge on.
                    S::ZERO
                } else {
                    from_q16(timer.rate(travelled, ticks))
                }
            } else {
                S::ZERO
            };
            *reference = EdgeRef {
                time: edge,
                down,
                timed: true,
            };
            return speed;
        }
        if !reference.timed {
            return S::ZERO;
        }
        let since = now.wrapping_sub(reference.time);
        if since > timer.standstill {
            reference.timed = false;
            return S::ZERO;
        }
        // No edge: less than one count since the last one.
        let bound = from_q16::<S>(timer.rate(1, since));
        if last.within(bound) {
            last
        } else {
            bound.mul(last.sign())
        }
    }
}

#[cfg(test)]
mod tests;
