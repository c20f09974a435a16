//! The periodic state the board sends.

use serde::{Deserialize, Serialize};

/// What the drive is doing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum DriveState {
    /// Safe output, waiting for `Arm`.
    #[default]
    Disarmed,
    /// The velocity loop drives the wheels.
    Running,
    /// A fault is latched (see [`FaultFlags`]); safe output until cleared and re-armed.
    Faulted,
    /// The command timeout passed, the reference ramped to zero and the drive stopped
    /// (coast, brake or holding zero): `Arm` again to drive.
    LinkLost,
    /// The bridges are driven open loop for commissioning (`Request::OpenLoop`).
    /// Appended in version 5.
    OpenLoop,
}

/// Fault and start-up flags, one bit each (a `u16` on the wire).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct FaultFlags(pub u16);

impl FaultFlags {
    /// Right wheel over speed (latched).
    pub const OVER_SPEED_RIGHT: u16 = 1 << 0;
    /// Left wheel over speed (latched).
    pub const OVER_SPEED_LEFT: u16 = 1 << 1;
    /// Right encoder stale (latched).
    pub const ENCODER_STALE_RIGHT: u16 = 1 << 2;
    /// Left encoder stale (latched).
    pub const ENCODER_STALE_LEFT: u16 = 1 << 3;
    /// Control period off for too long (latched).
    pub const TIMING: u16 = 1 << 4;
    /// The drive stopped after the command timeout.
    pub const LINK_LOST: u16 = 1 << 5;
    /// Right wheel sped up against its torque (latched): motor or encoder polarity wrong.
    pub const DIRECTION_RIGHT: u16 = 1 << 6;
    /// Left wheel sped up against its torque (latched).
    pub const DIRECTION_LEFT: u16 = 1 << 7;
    /// The last reset was the independent watchdog's (start-up).
    pub const WATCHDOG_RESET: u16 = 1 << 8;
    /// The crystal did not start: running from the internal oscillator (start-up).
    pub const CRYSTAL_FAILED: u16 = 1 << 9;
    /// The parameter store was blank, corrupt or rejected: defaults in use (start-up).
    pub const DEFAULT_PARAMS: u16 = 1 << 10;
    /// The crystal started but its frequency, measured against the internal oscillator,
    /// was more than 2 % (plus the oscillator's 1 %) off the build's: running from the
    /// internal oscillator (start-up).
    pub const CRYSTAL_OFF_FREQUENCY: u16 = 1 << 11;

    /// Names of the set bits, for logs and the CLI.
    pub const NAMES: [(u16, &'static str); 12] = [
        (Self::OVER_SPEED_RIGHT, "over_speed_right"),
        (Self::OVER_SPEED_LEFT, "over_speed_left"),
        (Self::ENCODER_STALE_RIGHT, "encoder_stale_right"),
        (Self::ENCODER_STALE_LEFT, "encoder_stale_left"),
        (Self::TIMING, "timing"),
        (Self::LINK_LOST, "link_lost"),
        (Self::DIRECTION_RIGHT, "direction_right"),
        (Self::DIRECTION_LEFT, "direction_left"),
        (Self::WATCHDOG_RESET, "watchdog_reset"),
        (Self::CRYSTAL_FAILED, "crystal_failed"),
        (Self::DEFAULT_PARAMS, "default_params"),
        (Self::CRYSTAL_OFF_FREQUENCY, "crystal_off_frequency"),
    ];

    /// `true` if `bit` is set.
    pub const fn has(self, bit: u16) -> bool {
        self.0 & bit != 0
    }

    /// The flags with `bit` set too.
    #[must_use]
    pub const fn with(self, bit: u16) -> Self {
        Self(self.0 | bit)
    }
}

/// Frames and commands counted by the board since start-up (saturating).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct LinkCounters {
    /// Requests accepted.
    pub accepted: u32,
    /// Frames dropped unread: COBS, CRC, length, line errors, version, payload.
    pub dropped: u32,
    /// Requests refused by the session rule (replayed, unknown session): each one was
    /// answered with a rejection.
    pub refused: u32,
    /// Requests lost because the board's request queue was full.
    pub queue_full: u32,
    /// Telemetry frames not sent because the transmit queue was full.
    pub telemetry_dropped: u32,
    /// Bytes the UART lost to an overrun (ORE: a byte arrived before the last was
    /// taken; with DMA, the DMA did not take it in time).
    pub uart_overrun: u32,
    /// Bytes received with a framing error (FE: no stop bit; a wrong baud rate or a
    /// break).
    pub uart_framing: u32,
    /// Bytes received with noise (NE: the samples of a bit disagreed).
    pub uart_noise: u32,
    /// Times the receive DMA lapped the reader (its buffer's bytes dropped).
    pub dma_laps: u32,
}

/// One telemetry sample, `[right, left]` pairs, SI units.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Telemetry {
    /// Board clock at the control tick \[µs\], wraps at 2³².
    pub t_us: u32,
    /// Drive state after the tick.
    pub state: DriveState,
    /// Latched faults and start-up flags.
    pub faults: FaultFlags,
    /// Estimated wheel speeds ŵ [rad/s]: the speed estimator's output from the encoder
    /// counts (`encoder.estimator`), what the velocity law and the over-speed check read.
    pub w: [f32; 2],
    /// Raw encoder counters (16-bit, wrapping) \[counts\].
    pub counts: [u16; 2],
    /// Reference w_d the loop tracked [rad/s].
    pub w_ref: [f32; 2],
    /// The law's torque τ [N m] (within its limits and what the motor can deliver).
    pub torque: [f32; 2],
    /// The bridge duty applied, wheel coordinates [–].
    pub duty: [f32; 2],
    /// Disturbance estimate d̂ [rad/s²].
    pub d_hat: [f32; 2],
    /// Sliding variable s = w − w_d [rad/s].
    pub s: [f32; 2],
    /// Time since the last accepted reference \[ms\], saturating at 65 535.
    pub command_age_ms: u16,
    /// Frame and command counters.
    pub link: LinkCounters,
}

impl Telemetry {
    /// A sample whose frame is as long as any can be, [`super::TELEMETRY_WIRE_MAX`]
    /// bytes: every varint at its longest and every float set. What the line budget's
    /// test and the PIL image's encoding window measure.
    pub const fn longest() -> Self {
        Self {
            t_us: u32::MAX,
            state: DriveState::LinkLost,
            faults: FaultFlags(u16::MAX),
            w: [f32::MAX; 2],
            counts: [u16::MAX; 2],
            w_ref: [-1.0; 2],
            torque: [1.0; 2],
            duty: [1.0; 2],
            d_hat: [1.0; 2],
            s: [1.0; 2],
            command_age_ms: u16::MAX,
            link: LinkCounters {
                accepted: u32::MAX,
                dropped: u32::MAX,
                refused: u32::MAX,
                queue_full: u32::MAX,
                telemetry_dropped: u32::MAX,
                uart_overrun: u32::MAX,
                uart_framing: u32::MAX,
                uart_noise: u32::MAX,
                dma_laps: u32::MAX,
            },
        }
    }
}
