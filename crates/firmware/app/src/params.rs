//! Physical parameters of the drive, in SI units: the builder input of [`crate::AppConfig`].

use ndo_smc::{EstimatorKind, EstimatorParams, ObserverGains, RobotParams, SmcGains, Wheels};
// The motor and safety groups are one type each for the drive and the link: the
// protocol's.
pub use ndo_smc_protocol::link::{LinkLoss, MotorParams, SafeOutput, SafetyParams};

/// Everything [`crate::AppConfig::new`] validates.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct AppParams {
    /// Control period T_s \[s\]: 1 ms (1 kHz) by default, at least 100 µs (10 kHz).
    pub period_s: f32,
    /// The robot as the controller's nominal model sees it (mass, inertia, geometry,
    /// torque limits at the wheel).
    pub robot: RobotParams,
    /// Sliding-mode gains.
    pub gains: SmcGains,
    /// Disturbance observer; `None` runs plain SMC (d̂ ≡ 0).
    pub observer: Option<ObserverGains>,
    /// DC motors, gearboxes and H-bridges.
    pub motor: MotorParams,
    /// Quadrature encoders.
    pub encoder: EncoderParams,
    /// Command timeout and fault detection.
    pub safety: SafetyParams,
}

impl Default for AppParams {
    /// The paper's robot and gains (SMC-NDO, 1 kHz) on the default motor, encoder and
    /// safety parameters.
    fn default() -> Self {
        Self {
            period_s: ndo_smc::PAPER_PERIOD_S,
            robot: RobotParams::paper_figures(),
            gains: SmcGains::paper(),
            observer: Some(ObserverGains::paper()),
            motor: MotorParams::default(),
            encoder: EncoderParams::default(),
            safety: SafetyParams::default(),
        }
    }
}

/// Incremental quadrature encoder on each wheel's drive, read through a 16-bit counter,
/// and the estimator that turns its counts into the wheel speed the drive runs on.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct EncoderParams {
    /// Counts per **wheel** revolution after quadrature decoding: 4 × lines × the gear
    /// ratio between the encoder's shaft and the wheel (an encoder on the motor shaft of
    /// an N : 1 gearbox gives 4 × lines × N) [1/rev], > 0.
    pub counts_per_rev: u32,
    /// Per wheel: `true` if the count decreases when the wheel turns forwards.
    pub invert: Wheels<bool>,
    /// How the speed is estimated from the counts (and the applied torque).
    pub estimator: EstimatorKind,
    /// The estimator's bandwidth ω₀ [rad/s]: > 0 and ω₀·T_s ≤
    /// [`ndo_smc::MAX_BANDWIDTH_PERIODS`]; not used by [`EstimatorKind::Difference`] and
    /// [`EstimatorKind::EdgeTiming`].
    pub bandwidth: f32,
    /// `true` once someone (commissioning, `ndo-smc-ctl commission`) saw that positive
    /// torque gives positive counts with these `invert` settings and `motor.invert`:
    /// closed-loop `Arm` is refused until then, since a wrong sign makes the loop push
    /// the wheel away from its reference.
    pub polarity_confirmed: bool,
}

/// The rate of the clock that times the encoder edges \[Hz\]: the board's microsecond
/// clock ([`crate::Hardware::now_us`]), whose timer also captures the edges
/// ([`crate::Hardware::read_edge_times`]).
pub const EDGE_TIMER_HZ: u32 = 1_000_000;

impl EncoderParams {
    /// The core's recommended estimator (`EstimatorParams::recommended`) on an encoder
    /// of `counts_per_rev` counts per wheel revolution at control period `period_s` \[s\],
    /// not mirrored, polarity not confirmed.
    pub fn recommended(counts_per_rev: u32, period_s: f32) -> Self {
        let e = EstimatorParams::recommended(counts_per_rev, period_s);
        Self {
            counts_per_rev,
            invert: Wheels::new(false, false),
            estimator: e.kind,
            bandwidth: e.bandwidth,
            polarity_confirmed: false,
        }
    }

    /// The core estimator's parameters.
    pub const fn estimator_params(&self) -> EstimatorParams {
        EstimatorParams {
            kind: self.estimator,
            bandwidth: self.bandwidth,
            counts_per_rev: self.counts_per_rev,
            timer_hz: EDGE_TIMER_HZ,
        }
    }
}

impl Default for EncoderParams {
    /// 2048 lines on the motor shaft of the default 20 : 1 gearbox: 4 · 2048 · 20 =
    /// 163 840 counts per wheel revolution (one count per 1 ms period is 0.038 rad/s),
    /// left encoder mirrored, the recommended estimator at the default 1 kHz (500 rad/s),
    /// polarity confirmed: the simulated robots (the host's simulated board, the emulated
    /// board image) are built as these defaults say, so their wiring is known. A real
    /// board's compiled-in defaults clear it (`board-stm32f405/src/settings.rs`).
    fn default() -> Self {
        Self {
            invert: Wheels::new(false, true),
            polarity_confirmed: true,
            ..Self::recommended(163_840, ndo_smc::PAPER_PERIOD_S)
        }
    }
}
