//! The `[soak]` section: an hour of closed loop with speed noise, judged window by window.

use crate::controller::Controller;
use serde::Deserialize;

/// The `[soak]` table of a scenario.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SoakSection {
    /// Simulated time \[s\] (one hour).
    pub duration_s: f64,
    /// Length of each statistics window \[s\] (10 min); a whole number of them fits.
    pub window_s: f64,
    /// White wheel-speed noise σ \[rad/s\].
    pub noise_std_dev: f64,
    /// Seed of that noise's own stream.
    pub noise_seed: u64,
    /// Controllers to soak, on the scenario's first preset.
    pub controllers: Vec<Controller>,
}

impl Default for SoakSection {
    fn default() -> Self {
        Self {
            duration_s: 3600.0,
            window_s: 600.0,
            noise_std_dev: 0.005,
            noise_seed: 1,
            controllers: vec![Controller::SmcNdo, Controller::Smc, Controller::Pid],
        }
    }
}
