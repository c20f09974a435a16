//! Controller gains as a scenario writes them: the core's own gain types (through its
//! `serde` feature), plus the two tables that are a rule rather than gains (SMC-NDO's
//! flat table with its observer, and a PI tuned on a bandwidth).

use ndo_smc::{InertiaMode, ObserverGains, SmcGains, SwitchingLaw};
use serde::Deserialize;

/// SMC-NDO gains: the sliding-mode gains in one flat table, plus `[observer]`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NdoSection {
    /// λ \[1/s\].
    pub lambda: f32,
    /// K \[rad/s²\].
    pub switching_gain: f32,
    /// Φ \[rad/s\].
    pub boundary_layer: f32,
    /// Switching term.
    pub law: SwitchingLaw,
    /// The observer (spec §4: l = 50 s⁻¹, exact discretisation).
    pub observer: ObserverGains,
}

impl Default for NdoSection {
    fn default() -> Self {
        let s = SmcGains::paper();
        Self {
            lambda: s.lambda,
            switching_gain: s.switching_gain,
            boundary_layer: s.boundary_layer,
            law: s.law,
            observer: ObserverGains::paper(),
        }
    }
}

impl NdoSection {
    /// The sliding-mode part.
    pub fn smc(&self) -> SmcGains {
        SmcGains {
            lambda: self.lambda,
            switching_gain: self.switching_gain,
            boundary_layer: self.boundary_layer,
            law: self.law,
        }
    }
}

/// PI tuning: k_p = bandwidth·J, k_i = k_p·bandwidth/4 with J the inertia of `mode`
/// (the core's `PiGains::tuned_on_mode`).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PiSection {
    /// Closed-loop bandwidth \[rad/s\] (spec: 25).
    pub bandwidth: f32,
    /// Inertia the tuning is matched to.
    pub mode: InertiaMode,
}

impl Default for PiSection {
    fn default() -> Self {
        Self::yaw()
    }
}

impl PiSection {
    /// `pid` of spec §4: bandwidth 25 on the yaw mode.
    pub fn yaw() -> Self {
        Self {
            bandwidth: 25.0,
            mode: InertiaMode::Yaw,
        }
    }

    /// `pid_fwd` of spec §4: bandwidth 25 on the forward mode.
    pub fn forward() -> Self {
        Self {
            bandwidth: 25.0,
            mode: InertiaMode::Forward,
        }
    }
}

/// One controller's velocity law with its gains, as chosen by the scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LawConfig {
    /// PI per wheel.
    Pi(PiSection),
    /// Sliding mode without observer.
    Smc(SmcGains),
    /// Sliding mode with observer, in f32 or Q16.16.
    Ndo {
        /// The gains.
        gains: NdoSection,
        /// Run the law in Q16.16 fixed point.
        fixed_point: bool,
    },
}

impl LawConfig {
    /// The same law with switching gain `k` \[rad/s²\] (PI laws are returned unchanged).
    pub fn with_switching_gain(mut self, k: f32) -> Self {
        match &mut self {
            LawConfig::Pi(_) => {}
            LawConfig::Smc(g) => g.switching_gain = k,
            LawConfig::Ndo { gains, .. } => gains.switching_gain = k,
        }
        self
    }
}
