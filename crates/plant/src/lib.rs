#![doc = include_str!("../README.md")]

mod config;
mod dynamics;
mod encoder;
mod error;
mod geometry;
mod map;
mod motor;
mod noise;
mod plant;
mod region_lookup;
mod robot;
mod sensor;
mod speed_noise;
mod terrain;
pub mod toml_source;

pub use config::{PlantConfig, REFERENCE_SEED};
pub use encoder::EdgeCapture;
pub use error::ConfigError;
pub use map::{GridMap, Polygon, PolygonMap, RegionMap, SectorMap, UniformMap};
pub use motor::MotorConfig;
pub use noise::{MAX_PRECOMPUTED, NOISE_POLE_RATE, NoiseTable, SplitMix64, TerrainNoise};
pub use plant::{Plant, RobotState, StepInfo};
pub use robot::{Preset, RobotConfig};
pub use sensor::{
    DEFAULT_EDGE_ERROR, DEFAULT_TIMER_HZ, EncoderConfig, MAX_EDGE_ERROR, SensorConfig,
};
pub use speed_noise::{SpeedNoiseConfig, SpeedNoiseTable};
pub use terrain::{COULOMB_SMOOTHING_SPEED, GRAVITY, TerrainConfig, TerrainRegion};
