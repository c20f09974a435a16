//! Torque limits: the configured ones every velocity law clamps to, and the torque the
//! drive can deliver in one period when that is less (a motor's duty limit at speed,
//! back-EMF; a sagging supply).
//!
//! A law that clamps only to its configured limits feeds its observer a torque the
//! motor never delivered, and the observer takes the shortfall for a disturbance.
//! [`SmcConfig::step_within`](crate::SmcConfig::step_within) clamps to the narrower
//! range instead, so the observer sees what is applied.

use crate::scalar::quantise;
use crate::{ConfigError, Field, RobotParams, Scalar, Wheels};

/// The robot's configured torque limits `(min, max)` per wheel \[N m\], quantised to
/// `S`: what every velocity law clamps to.
pub(crate) fn configured_limits<S: Scalar>(
    p: &RobotParams,
) -> Result<(Wheels<S>, Wheels<S>), ConfigError> {
    Ok((
        Wheels::new(
            quantise(f64::from(p.torque_min.right), Field::TorqueMinRight)?,
            quantise(f64::from(p.torque_min.left), Field::TorqueMinLeft)?,
        ),
        Wheels::new(
            quantise(f64::from(p.torque_max.right), Field::TorqueMaxRight)?,
            quantise(f64::from(p.torque_max.left), Field::TorqueMaxLeft)?,
        ),
    ))
}

/// Zero torque clamped into `[lo, hi]` per wheel (0 unless a wheel's limits exclude it):
/// a velocity law's output on a rejected input.
pub(crate) fn safe_torque<S: Scalar>(lo: Wheels<S>, hi: Wheels<S>) -> Wheels<S> {
    Wheels::new(
        S::ZERO.clamp_to(lo.right, hi.right),
        S::ZERO.clamp_to(lo.left, hi.left),
    )
}

/// Per-wheel torque the drive can deliver this period, `[min, max]` \[N m\].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct TorqueRange<S> {
    /// Most negative deliverable torque per wheel \[N m\].
    pub min: Wheels<S>,
    /// Most positive deliverable torque per wheel \[N m\].
    pub max: Wheels<S>,
}

impl<S: Scalar> TorqueRange<S> {
    /// The configured limits `[lo, hi]` \[N m\] narrowed to this range, per wheel: the
    /// clamp `step_within` applies.
    ///
    /// Both of this range's bounds are clamped into `[lo, hi]`, so the result never
    /// leaves the configured limits, whatever the range holds: a range outside them
    /// collapses onto the nearer limit. An inverted wheel range (`min > max`, or a NaN
    /// bound in `f32`) is ignored for that wheel: `[lo, hi]` unchanged.
    pub fn narrow(&self, lo: Wheels<S>, hi: Wheels<S>) -> (Wheels<S>, Wheels<S>) {
        let wheel = |min: S, max: S, lo: S, hi: S| {
            if min <= max {
                (min.clamp_to(lo, hi), max.clamp_to(lo, hi))
            } else {
                (lo, hi)
            }
        };
        let (r_lo, r_hi) = wheel(self.min.right, self.max.right, lo.right, hi.right);
        let (l_lo, l_hi) = wheel(self.min.left, self.max.left, lo.left, hi.left);
        (Wheels::new(r_lo, l_lo), Wheels::new(r_hi, l_hi))
    }
}
