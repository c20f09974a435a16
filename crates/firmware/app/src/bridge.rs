//! Duty → the two inputs of an IN1/IN2 H-bridge (DRV8871-style), in slow decay.
//!
//! Truth table of such a bridge: IN1 = 1, IN2 = 0 drives forwards; 0, 1 backwards;
//! 1, 1 brakes (both low sides on); 0, 0 coasts. In slow decay the bridge alternates
//! between drive and brake, so in continuous conduction the average motor voltage is
//! duty · V_s, which is what the motor model assumes (fast decay, drive/coast, is not
//! linear once the current reaches zero in the off time).

use crate::DriveOutput;
use ndo_smc::Wheels;

/// High-time fractions of one bridge's two inputs, each in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct BridgeInputs {
    /// IN1 high for this fraction of the PWM period [–].
    pub in1: f32,
    /// IN2 high for this fraction of the PWM period [–].
    pub in2: f32,
}

impl BridgeInputs {
    /// Both inputs high: brake.
    pub const BRAKE: Self = Self { in1: 1.0, in2: 1.0 };
    /// Both inputs low: coast.
    pub const COAST: Self = Self { in1: 0.0, in2: 0.0 };

    /// Slow decay at signed duty `duty` [–] (limited to [−1, 1]): forwards IN1 = 1,
    /// IN2 = 1 − duty; backwards IN1 = 1 − |duty|, IN2 = 1; zero duty brakes. A NaN
    /// duty brakes.
    pub fn slow_decay(duty: f32) -> Self {
        // Comparisons, not `f32::min`/`max`: those are `fminf`/`fmaxf` library calls on
        // ARMv7-M, and this runs in the control interrupt.
        if duty >= 1.0 {
            Self { in1: 1.0, in2: 0.0 }
        } else if duty > 0.0 {
            Self {
                in1: 1.0,
                in2: 1.0 - duty,
            }
        } else if duty <= -1.0 {
            Self { in1: 0.0, in2: 1.0 }
        } else if duty < 0.0 {
            Self {
                in1: 1.0 + duty,
                in2: 1.0,
            }
        } else {
            Self::BRAKE
        }
    }

    /// Both bridges' inputs for `output`, `[right, left]`.
    pub fn for_output(output: DriveOutput) -> Wheels<Self> {
        match output {
            DriveOutput::Run(duty) => duty.map(Self::slow_decay),
            DriveOutput::Brake => Wheels::splat(Self::BRAKE),
            DriveOutput::Coast => Wheels::splat(Self::COAST),
        }
    }
}

/// A high-time fraction as a timer compare value for auto-reload `max` (fraction 1 →
/// `max`, always high), rounded to nearest; out-of-range fractions saturate and NaN
/// gives 0.
pub fn compare_value(fraction: f32, max: u16) -> u16 {
    // `as` from f32 saturates at the integer range and maps NaN to 0.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let ticks = (fraction * f32::from(max) + 0.5) as u32;
    if ticks > u32::from(max) {
        max
    } else {
        #[allow(clippy::cast_possible_truncation)] // ≤ max, a u16
        let t = ticks as u16;
        t
    }
}
