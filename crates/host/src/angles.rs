//! Accumulated wheel angles from the telemetry's 16-bit encoder counters.
//!
//! The board sends each wheel's raw 16-bit counter (`Telemetry::counts`), which wraps
//! every 65 536 counts (0.4 wheel revolutions with the default 8192-count encoder behind
//! a 20:1 gearbox). Between two samples the counter may have wrapped any number of times
//! (telemetry at 50 Hz, frames lost on a noisy line), so the difference alone is
//! ambiguous. The unwrap resolves it with the measured wheel speeds: of all the moves
//! that end on the new reading (raw difference + k·65 536), it takes the one nearest to
//! the mean of the two samples' speeds times the time between them. It is exact as long
//! as the true move differs from that estimate by less than 32 768 counts (1.26 rad at
//! the default encoder), whatever the gap.

use ndo_smc_protocol::link::Telemetry;

/// One wrap of the counter \[counts\].
const WRAP: f64 = 65_536.0;

/// Counts per wheel radian and direction of each encoder.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EncoderScale {
    /// Counts per wheel radian: counts per wheel revolution / 2π.
    pub counts_per_rad: f64,
    /// Per wheel `[right, left]`: `true` if the count decreases when the wheel turns forwards.
    pub invert: [bool; 2],
}

impl EncoderScale {
    /// From the board's encoder resolution \[counts per wheel revolution\].
    pub fn new(counts_per_rev: u32, invert: [bool; 2]) -> Self {
        Self {
            counts_per_rad: f64::from(counts_per_rev) / std::f64::consts::TAU,
            invert,
        }
    }
}

#[derive(Clone, Copy, Debug)]
struct Last {
    t_us: u32,
    counts: [u16; 2],
    w: [f32; 2],
}

/// Wheel angles accumulated since the first sample, `[right, left]`, wheel coordinates
/// (forward positive).
#[derive(Clone, Copy, Debug)]
pub struct WheelAngles {
    scale: EncoderScale,
    /// Accumulated counts since the first sample, encoder direction.
    counts: [i64; 2],
    last: Option<Last>,
}

impl WheelAngles {
    /// Zero at the first sample.
    pub fn new(scale: EncoderScale) -> Self {
        Self {
            scale,
            counts: [0; 2],
            last: None,
        }
    }

    /// Takes in the next sample; returns the wheel angles [rad].
    pub fn update(&mut self, t: &Telemetry) -> [f64; 2] {
        if let Some(last) = self.last {
            let dt = f64::from(t.t_us.wrapping_sub(last.t_us)) * 1e-6;
            for i in 0..2 {
                let sign = if self.scale.invert[i] { -1.0 } else { 1.0 };
                let w = 0.5 * (f64::from(t.w[i]) + f64::from(last.w[i]));
                let expected = sign * w * dt * self.scale.counts_per_rad;
                let raw = f64::from(t.counts[i].wrapping_sub(last.counts[i]).cast_signed());
                let wraps = ((expected - raw) / WRAP).round();
                #[allow(clippy::cast_possible_truncation)] // an integer-valued count
                let delta = (raw + wraps * WRAP) as i64;
                self.counts[i] = self.counts[i].saturating_add(delta);
            }
        }
        self.last = Some(Last {
            t_us: t.t_us,
            counts: t.counts,
            w: t.w,
        });
        self.angles()
    }

    /// The wheel angles so far [rad].
    pub fn angles(&self) -> [f64; 2] {
        [0, 1].map(|i| {
            let sign = if self.scale.invert[i] { -1.0 } else { 1.0 };
            #[allow(clippy::cast_precision_loss)] // exact below 2⁵³ counts
            let c = self.counts[i] as f64;
            sign * c / self.scale.counts_per_rad
        })
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn sample(t_us: u32, angle: [f64; 2], w: [f32; 2], scale: &EncoderScale) -> Telemetry {
        #[allow(clippy::cast_possible_truncation)]
        let count = |a: f64, inv: bool| {
            let c = (a * scale.counts_per_rad).round() as i64;
            (if inv { -c } else { c }) as u16
        };
        Telemetry {
            t_us,
            counts: [
                count(angle[0], scale.invert[0]),
                count(angle[1], scale.invert[1]),
            ],
            w,
            ..Telemetry::default()
        }
    }

    #[test]
    fn fast_wheels_and_lost_samples_unwrap_to_the_true_angle() {
        let scale = EncoderScale::new(8192 * 20, [false, true]);
        let mut angles = WheelAngles::new(scale);
        // 30 rad/s forward on the right, 20 rad/s backward on the left, samples every
        // 20 ms with every third lost: 0.6 rad = 15 600 counts, 1.2 rad over a gap.
        let w = [30.0_f32, -20.0];
        let mut got = [0.0; 2];
        // The last sample (k = 299) is one of the lost ones: the last one read is 298.
        for k in 0..300_u32 {
            if k % 3 == 2 {
                continue;
            }
            let t = f64::from(k) * 0.02;
            let truth = [f64::from(w[0]) * t, f64::from(w[1]) * t];
            got = angles.update(&sample(k * 20_000, truth, w, &scale));
        }
        let t = 298.0 * 0.02;
        assert!((got[0] - 30.0 * t).abs() < 1e-4, "{got:?}");
        assert!((got[1] + 20.0 * t).abs() < 1e-4, "{got:?}");
    }

    #[test]
    fn without_the_speeds_a_long_gap_is_ambiguous() {
        // 2 rad (52 152 counts) in one gap: with the speeds it unwraps, with the speeds
        // reported as zero the unwrap can only take the nearest reading, a wrap off.
        let scale = EncoderScale::new(8192 * 20, [false, false]);
        let mut with = WheelAngles::new(scale);
        with.update(&sample(0, [0.0; 2], [50.0; 2], &scale));
        let got = with.update(&sample(40_000, [2.0, 2.0], [50.0; 2], &scale));
        assert!((got[0] - 2.0).abs() < 1e-4, "{got:?}");
        let mut without = WheelAngles::new(scale);
        without.update(&sample(0, [0.0; 2], [0.0; 2], &scale));
        let got = without.update(&sample(40_000, [2.0, 2.0], [0.0; 2], &scale));
        assert!((got[0] - 2.0).abs() > 2.0, "{got:?}");
    }
}
