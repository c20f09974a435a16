//! The run's own sections: run length, initial state, the plant, outputs, the cycle-time
//! budget and the firmware job's files.

use std::path::PathBuf;

use ndo_smc_plant::{
    MotorConfig, PlantConfig, REFERENCE_SEED, RobotState, SensorConfig, TerrainConfig,
};
use serde::Deserialize;

use super::ReferencePoint;

/// Run length and control period.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunSection {
    /// Simulated time \[s\]; a whole number of periods (spec: 40 s).
    pub duration_s: f64,
    /// Control period T_s of both loops \[s\] (spec: 1 ms).
    pub period_s: f64,
}

impl Default for RunSection {
    fn default() -> Self {
        Self {
            duration_s: 40.0,
            period_s: 1e-3,
        }
    }
}

impl RunSection {
    /// Number of control periods, duration / period rounded (validated to be whole).
    pub fn steps(&self) -> usize {
        (self.duration_s / self.period_s).round() as usize
    }
}

/// The robot's state at t = 0.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InitialState {
    /// x \[m\].
    pub x: f64,
    /// y \[m\].
    pub y: f64,
    /// θ \[rad\].
    pub theta: f64,
    /// Wheel speeds \[w_R, w_L\] \[rad/s\].
    pub w: [f64; 2],
}

impl Default for InitialState {
    /// X₀ = \[4, 2, π/2, 0, 0\] (spec §4): on the path, at rest.
    fn default() -> Self {
        Self {
            x: 4.0,
            y: 2.0,
            theta: std::f64::consts::FRAC_PI_2,
            w: [0.0, 0.0],
        }
    }
}

impl InitialState {
    /// The start of a path at rest: its first pose, wheels still.
    pub fn at_rest_on(r: &ReferencePoint) -> Self {
        Self {
            x: r.x,
            y: r.y,
            theta: r.theta,
            w: [0.0, 0.0],
        }
    }

    /// As the plant's state type.
    pub fn robot_state(&self) -> RobotState {
        RobotState {
            x: self.x,
            y: self.y,
            theta: self.theta,
            w: self.w,
        }
    }
}

/// The plant's own sections, with the field names of [`PlantConfig`] (the robot comes
/// from the preset being run).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlantSection {
    /// Terrain regions and floor map (default: spec §3's three sectors).
    pub terrain: TerrainConfig,
    /// Wheel-speed sensors (default: ideal).
    pub sensor: SensorConfig,
    /// DC motor per wheel; absent: torque input (spec).
    pub motor: Option<MotorConfig>,
    /// Terrain-noise seed (spec: 20250930).
    pub seed: u64,
}

impl Default for PlantSection {
    fn default() -> Self {
        let p = PlantConfig::default();
        Self {
            terrain: p.terrain,
            sensor: p.sensor,
            motor: p.motor,
            seed: REFERENCE_SEED,
        }
    }
}

/// Which output files a run writes (metrics.json and report.md are always written).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OutputsSection {
    /// One CSV trace per preset and controller.
    pub traces: bool,
    /// The SVG figures.
    pub figures: bool,
    /// Binary controller inputs/outputs for the firmware's trace replay (`docs/sil.md`).
    pub replay: bool,
}

impl Default for OutputsSection {
    fn default() -> Self {
        Self {
            traces: true,
            figures: true,
            replay: true,
        }
    }
}

/// The cycle-time budget of one control step (outer loop + velocity law).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BudgetSection {
    /// Target CPU clock \[Hz\] (STM32F405: 168 MHz).
    pub cpu_clock_hz: f64,
    /// Share of the control period the step may use, in (0, 1].
    pub step_share: f64,
    /// Cortex-M instruction counts written by the firmware job, read if present
    /// (relative paths are relative to the working directory).
    pub counts_file: PathBuf,
}

impl Default for BudgetSection {
    fn default() -> Self {
        Self {
            cpu_clock_hz: 168e6,
            step_share: 0.25,
            counts_file: PathBuf::from("target/budget/counts.json"),
        }
    }
}

/// What the firmware job leaves for the report.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FirmwareSection {
    /// Folder of the firmware fault records (`cargo xtask pil`), every `*.json` read if
    /// present (relative paths are relative to the working directory).
    pub faults_dir: PathBuf,
}

impl Default for FirmwareSection {
    fn default() -> Self {
        Self {
            faults_dir: PathBuf::from("target/firmware-faults"),
        }
    }
}
