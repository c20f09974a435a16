//! The whole plant configuration, its TOML loading and its validation.

use crate::error::ConfigError;
use crate::motor::MotorConfig;
use crate::robot::RobotConfig;
use crate::sensor::SensorConfig;
use crate::terrain::TerrainConfig;
use crate::toml_source::{line_of, line_of_path, message_of};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Seed of the reference terrain noise (spec §3).
pub const REFERENCE_SEED: u64 = 20_250_930;

/// Everything that defines a simulated plant. `Default` is the spec's reference plant
/// (`paper-figures` robot, three-sector terrain, ideal sensors, torque input, seed 20250930).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlantConfig {
    /// The robot's nominal parameters and the plant/model mismatch factors.
    pub robot: RobotConfig,
    /// Terrain regions and their floor map.
    pub terrain: TerrainConfig,
    /// Wheel-speed sensors.
    pub sensor: SensorConfig,
    /// DC motor + gearbox per wheel; `None`: torque commands act on the wheels directly.
    pub motor: Option<MotorConfig>,
    /// Seed of the terrain noise stream.
    pub seed: u64,
}

impl Default for PlantConfig {
    fn default() -> Self {
        Self {
            robot: RobotConfig::default(),
            terrain: TerrainConfig::default(),
            sensor: SensorConfig::default(),
            motor: None,
            seed: REFERENCE_SEED,
        }
    }
}

impl PlantConfig {
    /// Parses and validates a TOML document; missing fields keep their defaults.
    ///
    /// Errors name the field path and the line: unknown fields, wrong types and every
    /// value `validate()` rejects.
    pub fn from_toml_str(source: &str) -> Result<Self, ConfigError> {
        let deserializer = toml::Deserializer::new(source);
        let config: Self = serde_path_to_error::deserialize(deserializer).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner();
            ConfigError {
                path: if path == "." { String::new() } else { path },
                line: inner.span().map(|s| line_of(source, s.start)),
                message: message_of(source, &inner),
            }
        })?;
        config.validate().map_err(|mut e| {
            e.line = line_of_path(source, &e.path);
            e
        })?;
        Ok(config)
    }

    /// Reads, parses and validates a TOML file (`path` of the error is `file` on I/O failure).
    pub fn from_toml_file(file: &Path) -> Result<Self, ConfigError> {
        let source = std::fs::read_to_string(file)
            .map_err(|e| ConfigError::new("file", format!("{}: {e}", file.display())))?;
        Self::from_toml_str(&source)
    }

    /// Checks every value; the error names the first offending field by its path.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.robot.validate_at("robot")?;
        self.terrain.validate_at("terrain")?;
        self.sensor.validate_at("sensor")?;
        if let Some(motor) = &self.motor {
            motor.validate_at("motor")?;
        }
        Ok(())
    }

    /// The configuration as TOML text (loads back with `from_toml_str`).
    pub fn to_toml_string(&self) -> String {
        // Every field is a plain number, string, list or table: serialisation cannot fail.
        toml::to_string(self).unwrap_or_default()
    }
}
