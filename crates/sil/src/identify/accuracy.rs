//! How well `identify` recovers drawn robots: SIL logs of the excitation on a flat floor
//! and on the reference floor's rough terrain, with and without wheel-speed noise.
//!
//! Robots are drawn from a seed: mass 5–60 kg; wheel radius 0.03–0.1 m; track width
//! 0.2–0.6 m scaled with the mass's cube root; a box body, I = m·(b² + L²)/12 with
//! L = 0.8–1.5·b; reflected wheel inertia, viscous friction and torque limit scaled
//! from the paper robot's. The plant is 10 % heavier than the nominal model (the scenario
//! default), so the fit has to find the plant, not the model.

use super::excite::{ExcitationConfig, Profile};
use super::log::Log;
use super::model::Geometry;
use super::pipeline::IdentifyError;
use super::pipeline::{IdentifyOptions, identify};
use super::record::{RecordError, record};
use crate::controller::Controller;
use crate::scenario::{Scenario, ScenarioError};
use ndo_smc_plant::{
    RegionMap, RobotConfig, SpeedNoiseConfig, SplitMix64, TerrainConfig, TerrainRegion, UniformMap,
};
use std::fmt::Write;

/// The floor of a case.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Floor {
    /// One region everywhere: the reference floor's flat μ_rr (Coulomb), no viscous
    /// contact drag and no random force, so b = b_w.
    Flat,
    /// The reference floor (three sectors with μ_rr, c_v and the random force σ_f).
    Rough,
}

impl Floor {
    /// Name in tables.
    pub fn name(self) -> &'static str {
        match self {
            Floor::Flat => "flat",
            Floor::Rough => "rough",
        }
    }

    /// The terrain.
    pub fn terrain(self) -> TerrainConfig {
        match self {
            Floor::Flat => {
                let reference = TerrainConfig::default();
                let mu_rr = reference
                    .regions
                    .iter()
                    .find(|r| r.name == "flat")
                    .map_or(0.015, |r| r.mu_rr);
                TerrainConfig {
                    regions: vec![TerrainRegion {
                        name: "flat".into(),
                        mu_rr,
                        c_v: 0.0,
                        sigma_f: 0.0,
                    }],
                    map: RegionMap::Uniform(UniformMap { region: 0 }),
                }
            }
            Floor::Rough => TerrainConfig::default(),
        }
    }
}

/// A drawn robot (nominal values; the plant is `mass_factor`, `inertia_factor` = 1.1).
pub fn draw_robot(seed: u64) -> RobotConfig {
    let mut rng = SplitMix64::new(seed);
    let mut u = |lo: f64, hi: f64| lo + (hi - lo) * rng.uniform();
    let mass = u(5.0, 60.0);
    let wheel_radius = u(0.03, 0.1);
    let track_width = u(0.2, 0.4) * (mass / 15.0).cbrt();
    let length = u(0.8, 1.5) * track_width;
    let scale = (mass / 15.0) * (wheel_radius / 0.05).powi(2);
    RobotConfig {
        mass,
        yaw_inertia: mass * (track_width * track_width + length * length) / 12.0,
        wheel_radius,
        track_width,
        wheel_inertia: 0.0075 * scale * u(0.5, 1.5),
        viscous_friction: 0.005 * (mass / 15.0) * u(0.5, 2.0),
        com_offset: 0.0,
        torque_limit: 3.0 * (wheel_radius / 0.05) * (mass / 15.0).max(1.0),
        mass_factor: 1.1,
        inertia_factor: 1.1,
    }
}

/// One case: a robot, a floor, a noise level.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Seed of the robot ([`draw_robot`]).
    pub robot_seed: u64,
    /// The floor.
    pub floor: Floor,
    /// White wheel-speed noise σ \[rad/s\].
    pub speed_noise: f64,
    /// Length of the excitation \[s\].
    pub duration_s: f64,
    /// Keep every `log_every`-th control period in the log (1: all; 20 at 1 kHz: the
    /// board's default 50 Hz telemetry).
    pub log_every: usize,
}

/// Relative errors of one case: (estimate − truth) / truth \[-\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CaseResult {
    /// Plant mass m·mass_factor \[kg\].
    pub mass: f64,
    /// Its relative error.
    pub mass_error: f64,
    /// Relative error of the plant yaw inertia.
    pub yaw_inertia_error: f64,
    /// Relative error of b_w (the fit's b, which on the rough floor includes r²·c_v).
    pub viscous_error: f64,
    /// Fit R² \[-\].
    pub r_squared: f64,
    /// Residual RMS over the torque limit \[-\].
    pub residual_share: f64,
}

/// Why a case failed.
#[derive(Debug, thiserror::Error)]
pub enum AccuracyError {
    /// The scenario could not be built.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The SIL run failed.
    #[error(transparent)]
    Record(#[from] RecordError),
    /// The identification failed.
    #[error(transparent)]
    Identify(#[from] IdentifyError),
}

const PRESET: &str = "drawn";

/// Records and identifies one case with SMC-NDO tracking the excitation.
///
/// # Errors
/// [`AccuracyError`].
pub fn run_case(case: &Case) -> Result<CaseResult, AccuracyError> {
    let robot = draw_robot(case.robot_seed);
    let mut scenario = Scenario::reference()?;
    scenario.robots.insert(PRESET.into(), robot.clone());
    scenario.presets = vec![PRESET.into()];
    scenario.plant.terrain = case.floor.terrain();
    scenario.plant.seed = case.robot_seed;
    scenario.plant.sensor.speed_noise = (case.speed_noise > 0.0).then_some(SpeedNoiseConfig {
        std_dev: case.speed_noise,
        seed: case.robot_seed ^ 0x5eed,
    });
    let profile = Profile::excitation(&ExcitationConfig {
        max_wheel_speed: 0.8 / robot.wheel_radius,
        duration_s: case.duration_s,
        seed: case.robot_seed,
        ..ExcitationConfig::default()
    })
    .map_err(|e| ScenarioError::new("excitation", e.to_string()))?;
    let trace = record(&scenario, PRESET, Controller::SmcNdo, &profile)?;
    let options = IdentifyOptions {
        geometry: Some(Geometry {
            wheel_radius: robot.wheel_radius,
            track_width: robot.track_width,
        }),
        wheel_inertia: robot.wheel_inertia,
        ..IdentifyOptions::default()
    };
    let mut log = Log::from_trace(&trace);
    let every = case.log_every.max(1);
    log.t = log.t.into_iter().step_by(every).collect();
    log.w = log.w.into_iter().step_by(every).collect();
    log.torque = log.torque.into_iter().step_by(every).collect();
    let found = identify(&log, &options)?;
    let e = &found.estimate;
    let body = e.body.as_ref().map_or((f64::NAN, f64::NAN), |b| {
        (b.mass.value, b.yaw_inertia.value)
    });
    let rel = |x: f64, truth: f64| (x - truth) / truth;
    Ok(CaseResult {
        mass: robot.plant_mass(),
        mass_error: rel(body.0, robot.plant_mass()),
        yaw_inertia_error: rel(body.1, robot.plant_yaw_inertia()),
        viscous_error: rel(e.viscous_friction.value, robot.viscous_friction),
        r_squared: e.r_squared,
        residual_share: e.residual_rms / robot.torque_limit,
    })
}

/// A Markdown table of `results` (case, its result), one row per case.
pub fn table(results: &[(Case, CaseResult)]) -> String {
    let mut t = String::from(
        "| robot | m [kg] | floor | σ_w [rad/s] | m error | I error | b_w error | R² |\n\
         |---:|---:|---|---:|---:|---:|---:|---:|\n",
    );
    for (c, r) in results {
        let _ = writeln!(
            t,
            "| {} | {:.1} | {} | {} | {:+.2} % | {:+.2} % | {:+.1} % | {:.4} |",
            c.robot_seed,
            r.mass,
            c.floor.name(),
            c.speed_noise,
            100.0 * r.mass_error,
            100.0 * r.yaw_inertia_error,
            100.0 * r.viscous_error,
            r.r_squared
        );
    }
    t
}
