//! The quadrature encoder: the counter a board reads and the time its capture timer
//! latched at the last count change, with each count's edge displaced by a fixed offset.
//!
//! The edge into count n lies at angle n + e[n mod N] counts (N counts per revolution):
//! the quadrature phase and line-width errors of a real code wheel, the same every
//! revolution. The offsets are drawn once per wheel from the plant's seed, uniform with
//! RMS `edge_error`. The edge time is where the wheel angle within the period, a cubic
//! through the angles and speeds at its two ends, crosses the period's last edge,
//! quantised down to the timer's tick (as a capture latches the running count).

use crate::noise::SplitMix64;
use std::f64::consts::TAU;

/// Mixed into the plant seed for the edge offsets, so they do not repeat the terrain's.
const EDGE_SEED: u64 = 0xED6E_0FF5_E700_0000;
/// Bisection steps for the crossing time: 2⁻⁴⁰ of a period, far below a timer tick.
const BISECTIONS: u32 = 40;

/// What a board's capture timer holds at a sampling instant (32-bit, wrapping).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EdgeCapture {
    /// The timer's value at each wheel's last count change [ticks].
    pub last_edge: [u32; 2],
    /// The timer's value at the sampling instant [ticks].
    pub now: u32,
}

/// How the wheels moved over one control period: what the sensors update from.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PeriodMotion {
    /// The period's index k.
    pub(crate) k: usize,
    /// Wheel angles at its start [rad].
    pub(crate) start: [f64; 2],
    /// Wheel angles at its end [rad].
    pub(crate) end: [f64; 2],
    /// Wheel speeds at its start and at its end [rad/s].
    pub(crate) w: ([f64; 2], [f64; 2]),
    /// Its length T_s [s].
    pub(crate) period_s: f64,
}

/// One encoder pair (right, left) and its capture timer.
#[derive(Debug, Clone)]
pub(crate) struct Encoders {
    /// Counts per radian [1/rad].
    counts_per_rad: f64,
    /// Per wheel, the edge offsets e[n] [counts], empty without an edge error.
    offsets: [Vec<f64>; 2],
    /// Timer ticks per control period.
    ticks_per_period: f64,
    /// The timer's value at each wheel's last count change [ticks, unwrapped].
    last_edge: [u64; 2],
}

impl Encoders {
    /// Encoders of `counts_per_rev` with RMS edge error `edge_error` [counts], a timer of
    /// `timer_hz` at period `period_s` [s]; offsets drawn from `seed`.
    pub(crate) fn new(
        counts_per_rev: u32,
        edge_error: f64,
        timer_hz: u32,
        period_s: f64,
        seed: u64,
    ) -> Self {
        // Uniform on [−a, a] has RMS a/√3.
        let half_width = edge_error * libm::sqrt(3.0);
        let offsets = [0u64, 1].map(|wheel| {
            if edge_error == 0.0 {
                return Vec::new();
            }
            let mut rng = SplitMix64::new(seed ^ EDGE_SEED ^ wheel);
            (0..counts_per_rev)
                .map(|_| half_width * (2.0 * rng.uniform() - 1.0))
                .collect()
        });
        Self {
            counts_per_rad: f64::from(counts_per_rev) / TAU,
            offsets,
            ticks_per_period: f64::from(timer_hz) * period_s,
            last_edge: [0; 2],
        }
    }

    /// The offset of the edge into count `n` of wheel `wheel` [counts].
    fn offset(&self, wheel: usize, n: i64) -> f64 {
        let table = &self.offsets[wheel];
        if table.is_empty() {
            return 0.0;
        }
        let i = n.rem_euclid(table.len() as i64) as usize;
        table[i]
    }

    /// The edge into count `n` [counts of angle].
    fn edge(&self, wheel: usize, n: i64) -> f64 {
        n as f64 + self.offset(wheel, n)
    }

    /// The count of wheel `wheel` at angle `angle` [rad]: the number of edges passed
    /// (the floor of the angle in counts when no edge is displaced).
    pub(crate) fn count(&self, wheel: usize, angle: f64) -> i64 {
        let x = angle * self.counts_per_rad;
        let n = libm::floor(x) as i64;
        if self.offsets[wheel].is_empty() {
            n
        } else if x < self.edge(wheel, n) {
            n - 1
        } else if x >= self.edge(wheel, n + 1) {
            n + 1
        } else {
            n
        }
    }

    /// Both counters as a 32-bit register holds them (the low 32 bits).
    pub(crate) fn counter(&self, angles: [f64; 2]) -> [u32; 2] {
        // A register keeps the low 32 bits of the count.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        [0, 1].map(|i| self.count(i, angles[i]) as u32)
    }

    /// The capture timer's values (low 32 bits) at each wheel's last count change, and
    /// at the start of period `k`: what a board reads with the counters.
    pub(crate) fn times(&self, k: usize) -> EdgeCapture {
        #[allow(clippy::cast_possible_truncation)] // the register's low 32 bits
        let low = |t: u64| t as u32;
        EdgeCapture {
            last_edge: self.last_edge.map(low),
            now: low(self.now(k as f64)),
        }
    }

    /// The timer at `periods` control periods from the start [ticks]: the tick under way
    /// (a half-millionth of a tick added so that k·T·f that should be whole is).
    fn now(&self, periods: f64) -> u64 {
        libm::floor(periods * self.ticks_per_period + 1e-6) as u64
    }

    /// Period `motion.k` ended (see [`PeriodMotion`]): latches the last count change.
    pub(crate) fn end_period(&mut self, motion: &PeriodMotion) {
        let PeriodMotion {
            k,
            start,
            end,
            w,
            period_s,
        } = *motion;
        for i in 0..2 {
            let (n0, n1) = (self.count(i, start[i]), self.count(i, end[i]));
            if n0 == n1 {
                continue;
            }
            // The last edge: into n1 going up, out of n1 + 1 going down.
            let target = if n1 > n0 {
                self.edge(i, n1)
            } else {
                self.edge(i, n1 + 1)
            };
            let c = self.counts_per_rad;
            let cubic = Hermite {
                a0: start[i] * c,
                a1: end[i] * c,
                v0: w.0[i] * c * period_s,
                v1: w.1[i] * c * period_s,
            };
            let s = cubic.crossing(target);
            let t = self.now(k as f64 + s).min(self.now(k as f64 + 1.0));
            self.last_edge[i] = t.max(self.last_edge[i]);
        }
    }
}

/// The angle within one period, s ∈ [0, 1]: the cubic with angles `a0`, `a1` [counts]
/// and slopes `v0`, `v1` [counts per period] at its ends.
struct Hermite {
    a0: f64,
    a1: f64,
    v0: f64,
    v1: f64,
}

impl Hermite {
    fn at(&self, s: f64) -> f64 {
        let s2 = s * s;
        let s3 = s2 * s;
        (2.0 * s3 - 3.0 * s2 + 1.0) * self.a0
            + (s3 - 2.0 * s2 + s) * self.v0
            + (-2.0 * s3 + 3.0 * s2) * self.a1
            + (s3 - s2) * self.v1
    }

    /// An s at which the angle crosses `x`, given that the ends lie on its two sides
    /// (bisection keeps one end each side).
    fn crossing(&self, x: f64) -> f64 {
        let below_at_start = self.a0 < x;
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..BISECTIONS {
            let mid = 0.5 * (lo + hi);
            if (self.at(mid) < x) == below_at_start {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        hi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn without_an_edge_error_the_count_is_the_floor() {
        let e = Encoders::new(1440, 0.0, 1_000_000, 1e-3, 7);
        for a in [-3.7, -0.001, 0.0, 0.004, 1.0, 250.3] {
            assert_eq!(e.count(0, a), libm::floor(a * 1440.0 / TAU) as i64);
        }
    }

    #[test]
    fn edge_offsets_have_the_rms_asked_and_repeat_every_revolution() {
        let e = Encoders::new(4096, 0.05, 1_000_000, 1e-3, 7);
        let o = &e.offsets[0];
        let rms = libm::sqrt(o.iter().map(|x| x * x).sum::<f64>() / o.len() as f64);
        assert!((rms - 0.05).abs() < 0.003, "rms {rms}");
        assert_ne!(e.offsets[0], e.offsets[1], "each wheel its own");
        assert_eq!(e.offset(1, 5), e.offset(1, 5 + 4096));
        assert_eq!(e.offset(1, -3), e.offset(1, 4093));
        // The count changes exactly at the displaced edge.
        let edge = e.edge(0, 100) * TAU / 4096.0;
        assert_eq!(e.count(0, edge - 1e-9), 99);
        assert_eq!(e.count(0, edge + 1e-9), 100);
    }

    #[test]
    fn the_edge_time_is_the_crossing_at_constant_speed() {
        let mut e = Encoders::new(1000, 0.0, 1_000_000, 1e-3, 7);
        // 1000 counts/rev, 2.5 counts per period: edge into count 2 at 0.8 periods.
        let w = 2.5 * TAU / 1000.0 / 1e-3;
        let a = |periods: f64| periods * 2.5 * TAU / 1000.0;
        e.end_period(&PeriodMotion {
            k: 0,
            start: [a(0.0); 2],
            end: [a(1.0); 2],
            w: ([w; 2], [w; 2]),
            period_s: 1e-3,
        });
        let times = |last: u32, now| EdgeCapture {
            last_edge: [last; 2],
            now,
        };
        assert_eq!(e.times(1), times(800, 1000));
        // Backwards: from 2.5 to 0 counts, the last edge (out of count 1) at 1.5/2.5.
        let mut e = Encoders::new(1000, 0.0, 1_000_000, 1e-3, 7);
        e.end_period(&PeriodMotion {
            k: 3,
            start: [a(1.0); 2],
            end: [a(0.0); 2],
            w: ([-w; 2], [-w; 2]),
            period_s: 1e-3,
        });
        assert_eq!(e.times(4), times(3600, 4000));
    }
}
