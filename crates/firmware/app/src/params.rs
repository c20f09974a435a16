//! Physical parameters of the drive, in SI units: the builder input of [`crate::AppConfig`].

use ndo_smc::{ObserverGains, RobotParams, SmcGains};
// The motor, encoder and safety groups are one type each for the drive and the link:
// the protocol's.
pub use ndo_smc_protocol::link::{
    EDGE_TIMER_HZ, EncoderParams, LinkLoss, MotorParams, SafeOutput, SafetyParams,
};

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
