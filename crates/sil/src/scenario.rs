//! Scenarios: what a harness run simulates, loaded from TOML and validated before anything runs.
//!
//! The reference scenario of the spec ships as `scenarios/paper.toml` and is embedded in
//! the binary ([`REFERENCE_TOML`]), so `ndo-smc-sil` works from any directory. Every
//! section has the spec's values as its default, so a user's scenario need only name
//! what it changes. Errors name the field path and the line: `smc.lambda (line 31): …`.
//! The format is described in `docs/sil.md`.

mod check;
mod criteria;
mod defaults;
mod error;
mod estimator;
pub mod faults;
mod gains;
mod known;
mod load;
mod reference;
mod sections;
mod soak;
pub mod starter;
mod studies;
mod tune;
mod validate;

pub use criteria::{Bound, Criterion};
pub use error::ScenarioError;
pub use estimator::EstimatorSection;
pub use faults::{FaultKind, FaultSpec, FaultTiming, FaultWheel};
pub use gains::{LawConfig, NdoSection, PiSection};
pub use known::KnownDeviation;
pub use load::Origin;
pub use reference::{PathKind, ReferencePoint, ReferenceSection, Segment};
pub use sections::{
    BudgetSection, FirmwareSection, InitialState, OutputsSection, PlantSection, RunSection,
};
pub use soak::SoakSection;
pub use studies::{StudiesSection, SweepSection};
pub use tune::{TuneBounds, TuneSection};

use crate::controller::Controller;
use ndo_smc::{KanayamaGains, SmcGains};
use ndo_smc_plant::{PlantConfig, Preset, RobotConfig};
use serde::Deserialize;
use std::collections::BTreeMap;

/// Start of the steady-state window of the metrics \[s\] (spec §5: 5 s); runs and soak
/// windows must reach past it.
pub const METRICS_WINDOW_START_S: f64 = 5.0;

/// The reference scenario file (`scenarios/paper.toml`), embedded at build time.
pub const REFERENCE_TOML: &str = include_str!("../../../scenarios/paper.toml");

/// A whole scenario. `Default` is the reference scenario of the spec; in TOML every
/// field may be left out and then takes that value.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scenario {
    /// Robot presets to run, in order: names of `[robots.NAME]` tables or built-in
    /// presets (`paper-figures`, `paper-table`).
    pub presets: Vec<String>,
    /// Controllers to run, in report order.
    pub controllers: Vec<Controller>,
    /// Run length and period.
    pub run: RunSection,
    /// Reference trajectory.
    pub reference: ReferenceSection,
    /// Initial state X₀; left out of a file, the start of the path at rest.
    #[serde(default)]
    pub initial: Option<InitialState>,
    /// Outer-loop gains (spec §4: k_x = 3, k_y = 25, k_θ = 10).
    pub outer_loop: KanayamaGains,
    /// Plain SMC gains (spec §4, Table 2 as read by erratum 7).
    pub smc: SmcGains,
    /// SMC-NDO gains (f32).
    pub smc_ndo: NdoSection,
    /// SMC-NDO gains (Q16.16 fixed point).
    pub smc_ndo_fixed: NdoSection,
    /// `pid` tuning.
    pub pid: PiSection,
    /// `pid_fwd` tuning.
    pub pid_fwd: PiSection,
    /// Robots defined here, by name (`[robots.heavy] preset = "paper-figures"`, `mass = 20`).
    pub robots: BTreeMap<String, RobotConfig>,
    /// The plant's terrain, sensors, motor and noise seed.
    pub plant: PlantSection,
    /// The speed estimator every controller reads when an encoder is fitted
    /// (`[speed_estimator]`); left out, the recommended one. Refused without an encoder.
    #[serde(default)]
    pub speed_estimator: Option<EstimatorSection>,
    /// Output files.
    pub outputs: OutputsSection,
    /// Cycle-time budget.
    pub budget: BudgetSection,
    /// Studies (`[studies]`); left out of a file, none run.
    #[serde(default)]
    pub studies: Option<StudiesSection>,
    /// Judge the paper's claims (spec §6) on every preset; left out of a file, `false`.
    #[serde(default)]
    pub paper_claims: bool,
    /// The scenario's own pass criteria (`[[criteria]]`), enforced by `--check`.
    #[serde(default)]
    pub criteria: Vec<Criterion>,
    /// Claims of spec §6 expected to fail, each with its reason; `--check` fails when
    /// an unlisted claim fails or a listed one holds. Left out of a file it is empty
    /// (not the reference scenario's list, which names the reference presets).
    #[serde(default)]
    pub known_deviations: Vec<KnownDeviation>,
    /// Fault cases (`[[faults]]`), each run on its own. Left out of a file it is empty
    /// (the reference scenario's cases are in `scenarios/paper.toml`).
    #[serde(default)]
    pub faults: Vec<FaultSpec>,
    /// Controllers the fault cases run for (those the run selects; default pid, smc,
    /// smc_ndo).
    pub fault_controllers: Vec<Controller>,
    /// The soak run (`[soak]`); left out of a file, no soak.
    #[serde(default)]
    pub soak: Option<SoakSection>,
    /// Firmware job outputs shown in the report (`[firmware]`).
    pub firmware: FirmwareSection,
    /// The ensemble and search of `ndo-smc-sil tune` (`[tune]`); left out, the defaults
    /// of `docs/tune.md` when tuning, nothing otherwise.
    #[serde(default)]
    pub tune: Option<TuneSection>,
    /// The file and text it was read from (empty for a scenario built in code).
    #[serde(skip)]
    pub origin: Origin,
}

/// The built-in preset named `name`, if any.
pub fn builtin_preset(name: &str) -> Option<Preset> {
    match name {
        "paper-figures" => Some(Preset::PaperFigures),
        "paper-table" => Some(Preset::PaperTable),
        _ => None,
    }
}

impl Scenario {
    /// The robot of preset `name`: its `[robots.NAME]` table, else the built-in preset.
    pub fn robot(&self, name: &str) -> Option<RobotConfig> {
        self.robots
            .get(name)
            .cloned()
            .or_else(|| builtin_preset(name).map(RobotConfig::preset))
    }

    /// The full plant configuration of preset `name`.
    pub fn plant_config(&self, name: &str) -> Option<PlantConfig> {
        Some(PlantConfig {
            robot: self.robot(name)?,
            terrain: self.plant.terrain.clone(),
            sensor: self.plant.sensor.clone(),
            motor: self.plant.motor.clone(),
            seed: self.plant.seed,
        })
    }

    /// The estimator every controller reads: `[speed_estimator]` (or the recommended
    /// one) on the encoder's counts; `None` without an encoder.
    pub fn estimator(&self) -> Option<ndo_smc::EstimatorParams> {
        let encoder = self.plant.sensor.encoder.as_ref()?;
        let section = self.speed_estimator.unwrap_or_default();
        #[allow(clippy::cast_possible_truncation)] // the controllers' period is f32
        let period = self.run.period_s as f32;
        Some(section.params(encoder.counts_per_rev, encoder.timer_hz, period))
    }

    /// The boundary-layer width Φ \[rad/s\] of `controller`'s law, `None` for a PI (spec §5:
    /// `t_conv` tests |s| against it).
    pub fn boundary_layer(&self, controller: Controller) -> Option<f32> {
        match self.law_config(controller) {
            LawConfig::Pi(_) => None,
            LawConfig::Smc(g) => Some(g.boundary_layer),
            LawConfig::Ndo { gains, .. } => Some(gains.smc.boundary_layer),
        }
    }

    /// The gains section of `controller`.
    pub fn law_config(&self, controller: Controller) -> LawConfig {
        match controller {
            Controller::Pid => LawConfig::Pi(self.pid),
            Controller::PidFwd => LawConfig::Pi(self.pid_fwd),
            Controller::Smc => LawConfig::Smc(self.smc),
            Controller::SmcNdo => LawConfig::Ndo {
                gains: self.smc_ndo,
                fixed_point: false,
            },
            Controller::SmcNdoFixed => LawConfig::Ndo {
                gains: self.smc_ndo_fixed,
                fixed_point: true,
            },
        }
    }
}

#[cfg(test)]
mod tests;
