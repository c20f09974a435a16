//! Which inputs of one control step were rejected (see `docs/hardening.md`).

use core::fmt;
use core::ops::{BitOr, BitOrAssign};

/// A set of rejected inputs: empty when the step ran its control law, non-empty when it
/// returned its safe output instead.
///
/// An input is rejected when it is NaN, infinite or beyond the plausible magnitude the
/// builder was given ([`crate::InputLimits`], [`crate::PoseLimits`]). The velocity laws
/// report it through [`crate::SmcState::fault`], [`crate::PiState::fault`] (and
/// [`crate::VelocityController::fault`]); the outer loop through
/// [`crate::OuterLoop::step_flagged`] and [`crate::OuterLoop::check`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct InputFault(u8);

impl InputFault {
    /// No input rejected.
    pub const NONE: Self = Self(0);
    /// A measured wheel speed w [rad/s] (velocity laws and outer loop).
    pub const MEASURED_SPEED: Self = Self(1);
    /// A wheel-speed reference w_d [rad/s].
    pub const SPEED_REFERENCE: Self = Self(1 << 1);
    /// A wheel-acceleration reference ẇ_d [rad/s²] (SMC only; PI does not read it).
    pub const ACCEL_REFERENCE: Self = Self(1 << 2);
    /// The robot's pose x, y \[m\], θ \[rad\] (outer loop).
    pub const POSE: Self = Self(1 << 3);
    /// The reference pose x_r, y_r \[m\], θ_r \[rad\] (outer loop).
    pub const REFERENCE_POSE: Self = Self(1 << 4);
    /// The reference speeds v_r [m/s], ω_r [rad/s] (outer loop).
    pub const REFERENCE_SPEED: Self = Self(1 << 5);

    const NAMES: [(Self, &'static str); 6] = [
        (Self::MEASURED_SPEED, "measured_speed"),
        (Self::SPEED_REFERENCE, "speed_reference"),
        (Self::ACCEL_REFERENCE, "accel_reference"),
        (Self::POSE, "pose"),
        (Self::REFERENCE_POSE, "reference_pose"),
        (Self::REFERENCE_SPEED, "reference_speed"),
    ];

    /// `flag` if `bad`, else [`NONE`](Self::NONE); branch-free.
    pub(crate) const fn when(bad: bool, flag: Self) -> Self {
        if bad { flag } else { Self::NONE }
    }

    /// `true` when no input was rejected (the control law ran).
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// `true` when every flag of `other` is set in `self`.
    pub const fn contains(self, other: Self) -> bool {
        self.0 & other.0 == other.0
    }

    /// The flags as bits (bit 0 = [`MEASURED_SPEED`](Self::MEASURED_SPEED), …), for telemetry.
    pub const fn bits(self) -> u8 {
        self.0
    }

    /// Flags from telemetry bits; bits without a meaning are dropped.
    pub const fn from_bits_truncate(bits: u8) -> Self {
        Self(bits & 0b11_1111)
    }
}

impl BitOr for InputFault {
    type Output = Self;
    /// The union of both sets.
    fn bitor(self, rhs: Self) -> Self {
        Self(self.0 | rhs.0)
    }
}

impl BitOrAssign for InputFault {
    fn bitor_assign(&mut self, rhs: Self) {
        self.0 |= rhs.0;
    }
}

impl fmt::Display for InputFault {
    /// `none`, or the set flags' names joined by `|` (e.g. `measured_speed|pose`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_empty() {
            return f.write_str("none");
        }
        let mut first = true;
        for (flag, name) in Self::NAMES {
            if self.contains(flag) {
                if !first {
                    f.write_str("|")?;
                }
                f.write_str(name)?;
                first = false;
            }
        }
        Ok(())
    }
}
