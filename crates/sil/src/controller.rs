//! The controllers the harness compares, by their scenario / report names.

use serde::{Deserialize, Serialize};

/// A controller of spec §4, named as in `metrics.json`, file names and the CLI.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Hash,
    Serialize,
    Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "snake_case")]
#[clap(rename_all = "snake_case")]
pub enum Controller {
    /// PI per wheel tuned on the yaw mode (the competent baseline).
    Pid,
    /// PI per wheel tuned on the forward mode only (the paper's PID picture).
    PidFwd,
    /// Sliding mode control without observer (d̂ ≡ 0).
    Smc,
    /// Sliding mode control with the nonlinear disturbance observer, f32.
    SmcNdo,
    /// The same SMC-NDO law in fixed point.
    SmcNdoFixed,
}

impl Controller {
    /// All controllers, in report order.
    pub const ALL: [Controller; 5] = [
        Controller::Pid,
        Controller::PidFwd,
        Controller::Smc,
        Controller::SmcNdo,
        Controller::SmcNdoFixed,
    ];

    /// The snake_case name used in files and JSON (`"smc_ndo"`).
    pub fn name(self) -> &'static str {
        match self {
            Controller::Pid => "pid",
            Controller::PidFwd => "pid_fwd",
            Controller::Smc => "smc",
            Controller::SmcNdo => "smc_ndo",
            Controller::SmcNdoFixed => "smc_ndo_fixed",
        }
    }

    /// The label used in figures and prose (`"SMC-NDO"`).
    pub fn label(self) -> &'static str {
        match self {
            Controller::Pid => "PID",
            Controller::PidFwd => "PID-fwd",
            Controller::Smc => "SMC",
            Controller::SmcNdo => "SMC-NDO",
            Controller::SmcNdoFixed => "SMC-NDO (fixed)",
        }
    }

    /// Whether the controller carries a disturbance observer.
    pub fn has_observer(self) -> bool {
        matches!(self, Controller::SmcNdo | Controller::SmcNdoFixed)
    }
}

impl std::fmt::Display for Controller {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_match_serde_and_clap() {
        use clap::ValueEnum;
        for c in Controller::ALL {
            let json = serde_json::to_string(&c).unwrap();
            assert_eq!(json, format!("\"{}\"", c.name()));
            assert_eq!(Controller::from_str(c.name(), false), Ok(c));
        }
    }
}
