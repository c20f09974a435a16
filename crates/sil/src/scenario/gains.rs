//! Controller gains in physical units, as written in a scenario.

use serde::Deserialize;

/// The switching term of the sliding-mode law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SwitchingLaw {
    /// sat(s/Φ) (spec §1 erratum 7).
    #[default]
    BoundaryLayer,
    /// sgn(s), Φ unused.
    Sign,
}

/// The observer's discretisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Discretisation {
    /// β = exp(−l·T_s) (spec §4).
    #[default]
    Exact,
    /// β = 1 − l·T_s.
    ForwardEuler,
}

/// The inertia a PI tuning is matched to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InertiaMode {
    /// J_yaw = M_n\[0,0\] − M_n\[0,1\] (`pid`).
    #[default]
    Yaw,
    /// J_fwd = M_n\[0,0\] + M_n\[0,1\] (`pid_fwd`).
    Forward,
}

/// Sliding-mode gains (spec §4, Table 2 as read by erratum 7).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SmcSection {
    /// Linear reaching gain λ \[1/s\] (spec: 25).
    pub lambda: f32,
    /// Switching gain K \[rad/s²\] (spec: 12).
    pub switching_gain: f32,
    /// Boundary layer Φ \[rad/s\] (spec: 0.1).
    pub boundary_layer: f32,
    /// Switching term.
    pub law: SwitchingLaw,
}

impl Default for SmcSection {
    fn default() -> Self {
        Self {
            lambda: 25.0,
            switching_gain: 12.0,
            boundary_layer: 0.1,
            law: SwitchingLaw::BoundaryLayer,
        }
    }
}

impl SmcSection {
    /// As the core's gain type.
    pub fn gains(&self) -> ndo_smc::SmcGains {
        ndo_smc::SmcGains {
            lambda: self.lambda,
            switching_gain: self.switching_gain,
            boundary_layer: self.boundary_layer,
            law: match self.law {
                SwitchingLaw::BoundaryLayer => ndo_smc::SwitchingLaw::BoundaryLayer,
                SwitchingLaw::Sign => ndo_smc::SwitchingLaw::Sign,
            },
        }
    }
}

/// The disturbance observer's tuning.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ObserverSection {
    /// Observer gain l \[1/s\] (spec: 50).
    pub gain: f32,
    /// Discretisation (spec: exact).
    pub discretisation: Discretisation,
}

impl Default for ObserverSection {
    fn default() -> Self {
        Self {
            gain: 50.0,
            discretisation: Discretisation::Exact,
        }
    }
}

impl ObserverSection {
    /// As the core's gain type.
    pub fn gains(&self) -> ndo_smc::ObserverGains {
        ndo_smc::ObserverGains {
            gain: self.gain,
            discretisation: match self.discretisation {
                Discretisation::Exact => ndo_smc::Discretisation::Exact,
                Discretisation::ForwardEuler => ndo_smc::Discretisation::ForwardEuler,
            },
        }
    }
}

/// SMC-NDO gains: the sliding-mode gains plus the observer.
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
    /// The observer.
    pub observer: ObserverSection,
}

impl Default for NdoSection {
    fn default() -> Self {
        let s = SmcSection::default();
        Self {
            lambda: s.lambda,
            switching_gain: s.switching_gain,
            boundary_layer: s.boundary_layer,
            law: s.law,
            observer: ObserverSection::default(),
        }
    }
}

impl NdoSection {
    /// The sliding-mode part.
    pub fn smc(&self) -> SmcSection {
        SmcSection {
            lambda: self.lambda,
            switching_gain: self.switching_gain,
            boundary_layer: self.boundary_layer,
            law: self.law,
        }
    }
}

/// PI tuning: k_p = bandwidth·J, k_i = k_p·bandwidth/4 with J the inertia of `mode`.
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

    /// The core's inertia mode.
    pub fn mode(&self) -> ndo_smc::InertiaMode {
        match self.mode {
            InertiaMode::Yaw => ndo_smc::InertiaMode::Yaw,
            InertiaMode::Forward => ndo_smc::InertiaMode::Forward,
        }
    }
}

/// One controller's velocity law with its gains, as chosen by the scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LawConfig {
    /// PI per wheel.
    Pi(PiSection),
    /// Sliding mode without observer.
    Smc(SmcSection),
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
