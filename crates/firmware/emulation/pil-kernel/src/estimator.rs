//! The speed estimator's measurement run: the board's estimator (the core's
//! `SpeedEstimator` with `EncoderParams::default()`'s settings, 163 840 counts per wheel
//! revolution at 100 rad/s, on the paper's robot at 1 kHz) stepped on a fixed wheel
//! motion, one call (both wheels) per window. The motion is integer arithmetic and the
//! torque exact binary fractions, so the image and the host feed the estimator the same
//! bits and must get the same estimates.

use crate::header::ScalarKind;
use crate::law::{Window, WireScalar};
use ndo_smc::{
    ConfigError, EstimatorKind, EstimatorParams, NominalModel, RobotParams, SpeedEstimator, Wheels,
};

/// Steps per run.
pub const STEPS: u32 = 2000;
/// The estimator's period \[s\].
pub const PERIOD_S: f32 = 1.0e-3;
/// Counts per wheel revolution (the board's default encoder).
pub const COUNTS_PER_REV: u32 = 163_840;

/// What one run measures: an estimator kind in a scalar type. The index in [`RUNS`] is
/// the run's number on the wire.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Run {
    /// The estimator.
    pub kind: EstimatorKind,
    /// Its scalar.
    pub scalar: ScalarKind,
}

/// Every run, in the image's order.
pub const RUNS: [Run; 4] = [
    Run {
        kind: EstimatorKind::Observer,
        scalar: ScalarKind::F32,
    },
    Run {
        kind: EstimatorKind::Pll,
        scalar: ScalarKind::F32,
    },
    Run {
        kind: EstimatorKind::Observer,
        scalar: ScalarKind::I16F16,
    },
    Run {
        kind: EstimatorKind::Pll,
        scalar: ScalarKind::I16F16,
    },
];

/// The wheels' positions [1/256 counts] and speeds [1/256 counts per period].
#[derive(Clone, Copy, Debug, Default)]
pub struct Motion {
    position: [i64; 2],
    k: u32,
}

impl Motion {
    /// The speed of step `k` [1/256 counts per period]: up to 520 counts per period
    /// (20 rad/s) forwards in 0.5 s, through zero to 520 backwards, back to rest, then
    /// 0.5 s at rest on an edge whose count flickers every period. The left wheel runs
    /// at half the right's speed, backwards.
    fn speed(k: u32) -> i64 {
        let k = i64::from(k);
        let ramp = 520 * 256 / 500;
        match k {
            0..500 => k * ramp,
            500..1500 => (1000 - k) * ramp,
            1500..1750 => (k - 1750) * ramp * 2,
            _ => 0,
        }
    }

    /// The next step's counter readings and the torque applied before it \[N m\]
    /// (multiples of 1/16 N m, exact in both scalar types).
    pub fn step(&mut self) -> (Wheels<u16>, Wheels<f32>) {
        let v = Self::speed(self.k);
        let flicker = if self.k >= 1750 && self.k.is_multiple_of(2) {
            256
        } else {
            0
        };
        self.position[0] = self.position[0].wrapping_add(v);
        self.position[1] = self.position[1].wrapping_sub(v / 2);
        // The 16-bit timer's reading: the count (floor) modulo 2¹⁶.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // wrapping counter
        let count = |p: i64| (p >> 8) as u16;
        let counts = Wheels::new(
            count(self.position[0].wrapping_add(flicker)),
            count(self.position[1]),
        );
        #[allow(clippy::cast_precision_loss)] // |x| ≤ 48
        let sixteenths = |x: i64| x as f32 * 0.0625;
        let phase = i64::from(self.k % 97);
        let torque = Wheels::new(sixteenths(phase - 48), sixteenths(24 - phase / 2));
        self.k = self.k.wrapping_add(1);
        (counts, torque)
    }
}

/// The estimator of [`RUNS`]' `kind` in `S`, as the board builds it.
///
/// # Errors
/// The core's, naming the field (not expected for these constants).
pub fn estimator<S: WireScalar>(kind: EstimatorKind) -> Result<SpeedEstimator<S>, ConfigError> {
    let model = NominalModel::new(&RobotParams::paper_figures())?;
    let params = EstimatorParams {
        kind,
        ..EstimatorParams::recommended(COUNTS_PER_REV, PERIOD_S)
    };
    SpeedEstimator::new(&model, &params, PERIOD_S)
}

/// Steps the estimator of `kind` in `S` over the whole motion, each step inside
/// `window`; hands `out` each step's estimate as its two 32-bit words (`S`'s wire form).
///
/// # Errors
/// The builder's, or the first error of `out`.
pub fn run<S: WireScalar, W: Window, E: From<ConfigError>>(
    kind: EstimatorKind,
    window: &mut W,
    mut out: impl FnMut([u32; 2]) -> Result<(), E>,
) -> Result<(), E> {
    let estimator = estimator::<S>(kind)?;
    let mut motion = Motion::default();
    let mut state = estimator.reset(Wheels::<u16>::new(0, 0));
    for _ in 0..STEPS {
        // Computed before the window: the motion is not the estimator's work.
        let (counts, torque) = core::hint::black_box(motion.step());
        let torque = core::hint::black_box(torque.map(S::from_f32));
        let estimate = window.measure((counts, torque), |(c, t)| estimator.step(&mut state, c, t));
        out([estimate.w.right.to_word(), estimate.w.left.to_word()])?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    extern crate std;
    use super::*;
    use crate::law::Unmeasured;

    #[test]
    fn the_motion_wraps_the_counter_and_comes_back_to_rest() {
        let mut m = Motion::default();
        let mut last = Wheels::new(0u16, 0u16);
        let (mut wraps, mut largest) = (0, 0i32);
        for _ in 0..STEPS {
            let (c, _) = m.step();
            let moved = i32::from(c.right.wrapping_sub(last.right).cast_signed());
            largest = largest.max(moved.abs());
            wraps += i32::from(
                (moved > 0 && c.right < last.right) || (moved < 0 && c.right > last.right),
            );
            last = c;
        }
        assert!(wraps >= 4, "{wraps}");
        assert!((500..=530).contains(&largest), "{largest}");
    }

    #[test]
    fn every_run_builds_and_follows_the_motion() {
        for r in RUNS {
            let mut words = std::vec::Vec::new();
            let result: Result<(), ConfigError> = match r.scalar {
                ScalarKind::F32 => run::<f32, _, _>(r.kind, &mut Unmeasured, |w| {
                    words.push(w);
                    Ok(())
                }),
                #[cfg(feature = "fixed-point")]
                ScalarKind::I16F16 => run::<ndo_smc::I16F16, _, _>(r.kind, &mut Unmeasured, |w| {
                    words.push(w);
                    Ok(())
                }),
                #[cfg(not(feature = "fixed-point"))]
                ScalarKind::I16F16 => continue,
            };
            assert_eq!(result, Ok(()));
            assert_eq!(words.len(), STEPS as usize);
        }
        // At the top of the ramp the f32 observer reads about 20 rad/s (the torque is not
        // the one that moved the wheel: its disturbance state lags by a fraction).
        let mut w = std::vec::Vec::new();
        let _: Result<(), ConfigError> =
            run::<f32, _, _>(EstimatorKind::Observer, &mut Unmeasured, |x| {
                w.push(f32::from_bits(x[0]));
                Ok(())
            });
        let top = w.get(499).copied().unwrap_or(f32::NAN);
        assert!((top - 19.9).abs() < 0.6, "{top}");
    }
}
