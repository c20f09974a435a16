//! `[studies]`: the studies beyond the paper, with study 3's robustness sweep.

use serde::Deserialize;

/// The robustness sweep of study 3.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct SweepSection {
    /// Seed of the parameter draws: SplitMix64(seed) gives each run its terrain-noise
    /// seed, its sensor-noise seed and its three factors.
    pub seed: u64,
    /// Plant mass / nominal mass, drawn uniformly from \[lo, hi\].
    pub mass_factor: [f64; 2],
    /// Plant yaw inertia / nominal, drawn uniformly from \[lo, hi\].
    pub inertia_factor: [f64; 2],
    /// White wheel-speed noise σ \[rad/s\], drawn uniformly from \[lo, hi\].
    pub noise_std_dev: [f64; 2],
    /// A run "stays under the limit" when its dev_max (t ≥ 5 s) is below this \[m\].
    pub dev_max_limit: f64,
}

impl Default for SweepSection {
    fn default() -> Self {
        Self {
            seed: 2025,
            mass_factor: [0.8, 1.3],
            inertia_factor: [0.8, 1.3],
            noise_std_dev: [0.0, 0.01],
            dev_max_limit: 5e-3,
        }
    }
}

/// The studies beyond the paper.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StudiesSection {
    /// Study 1 (and 2 "with noise"): white wheel-speed noise σ \[rad/s\].
    pub noise_std_dev: f64,
    /// Seed of that noise's own stream.
    pub noise_seed: u64,
    /// Study 2: the dev_rms to reach \[m\] (spec: 0.25 mm).
    pub target_dev_rms: f64,
    /// Study 2: the bisection searches the switching gain in \[0, this\] \[rad/s²\].
    pub max_switching_gain: f32,
    /// Study 3.
    pub sweep: SweepSection,
}

impl Default for StudiesSection {
    fn default() -> Self {
        Self {
            noise_std_dev: 0.005,
            noise_seed: 1,
            target_dev_rms: 0.25e-3,
            max_switching_gain: 200.0,
            sweep: SweepSection::default(),
        }
    }
}
