//! What one control tick did, for telemetry.

use ndo_smc::Wheels;

use crate::{DriveOutput, Fault};

/// The drive's operating mode.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Mode {
    /// Safe output; waiting for `Arm` (the mode after power-up and after `Disarm`).
    #[default]
    Disarmed,
    /// The velocity loop drives the bridges.
    Running,
    /// Safe output, latched until `ClearFaults` (then `Arm` to drive again).
    Faulted(Fault),
    /// The bridges run open loop at a fixed torque (commissioning,
    /// [`crate::Command::OpenLoop`]): the velocity law and the direction check are off,
    /// the over-speed, stale-encoder and timing checks on.
    OpenLoop,
}

/// One control tick, every signal in SI units and wheel coordinates (`[right, left]`,
/// positive = forwards). Not running, the controller signals are zero.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct TickRecord {
    /// Mode after this tick.
    pub mode: Mode,
    /// Time between this tick's clock read and the previous one \[µs\].
    pub period_us: u32,
    /// Measured wheel speeds w [rad/s].
    pub w: Wheels<f32>,
    /// Reference w_d [rad/s].
    pub w_ref: Wheels<f32>,
    /// Reference derivative ẇ_d [rad/s²].
    pub w_ref_dot: Wheels<f32>,
    /// Sliding variable s = w − w_d [rad/s].
    pub s: Wheels<f32>,
    /// Disturbance estimate used this tick d̂ [rad/s²].
    pub d_hat: Wheels<f32>,
    /// The velocity law's torque [N m], clamped to its limits and to what the motors
    /// can deliver at this speed (the torque its observer is fed).
    pub torque: Wheels<f32>,
    /// The torque the motors deliver at the commanded duty [N m]: `torque` up to `f32`
    /// rounding.
    pub torque_applied: Wheels<f32>,
    /// Duty in wheel coordinates [–].
    pub duty: Wheels<f32>,
    /// Where the duty limit cut the torque the law asked for within its own limits.
    pub duty_saturated: Wheels<bool>,
    /// `true` while the reference is ramping (or resting) at zero after a timeout.
    pub command_timed_out: bool,
    /// `true` once the drive stopped after a link loss (mode `Disarmed`, output as
    /// `safety.link_loss` says) until the next `Arm`, `Disarm`, `Brake` or `ClearFaults`.
    pub link_lost: bool,
    /// What was written to the bridges.
    pub output: DriveOutput,
}

impl TickRecord {
    /// A tick in `mode` that read nothing and computed nothing: speeds, references and
    /// the law's signals zero, no flag set, `output` on the bridges. The tick fills in
    /// what it read and what its law computed from here.
    pub fn at_rest(mode: Mode, period_us: u32, output: DriveOutput) -> Self {
        let zero = Wheels::splat(0.0);
        Self {
            mode,
            period_us,
            w: zero,
            w_ref: zero,
            w_ref_dot: zero,
            s: zero,
            d_hat: zero,
            torque: zero,
            torque_applied: zero,
            duty: zero,
            duty_saturated: Wheels::splat(false),
            command_timed_out: false,
            link_lost: false,
            output,
        }
    }
}
