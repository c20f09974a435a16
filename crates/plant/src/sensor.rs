//! Wheel-speed sensors: ideal, quadrature encoders, and optional white speed noise.

use crate::error::{ConfigError, join, non_negative};
use crate::noise::SplitMix64;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// How wheel speeds are measured. Default: ideal (the true speed, no noise).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorConfig {
    /// Quadrature encoders; `None` reads the true wheel speed.
    pub encoder: Option<EncoderConfig>,
    /// White Gaussian noise added to the reading; `None` adds nothing.
    pub speed_noise: Option<SpeedNoiseConfig>,
}

/// Incremental encoder on each wheel; speed = count difference over one control period.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EncoderConfig {
    /// Counts per wheel revolution, after quadrature decoding (4 × lines × gear ratio) [1/rev].
    pub counts_per_rev: u32,
}

/// White speed noise, independent per wheel and per control period.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeedNoiseConfig {
    /// Standard deviation [rad/s].
    pub std_dev: f64,
    /// Seed of its own SplitMix64 stream (independent of the terrain noise).
    pub seed: u64,
}

impl SensorConfig {
    /// Checks every field; `path` is the table's own path (e.g. `sensor`).
    pub fn validate_at(&self, path: &str) -> Result<(), ConfigError> {
        if let Some(encoder) = &self.encoder
            && encoder.counts_per_rev == 0
        {
            return Err(ConfigError::new(
                join(path, "encoder.counts_per_rev"),
                "must be > 0",
            ));
        }
        if let Some(noise) = &self.speed_noise {
            non_negative(&join(path, "speed_noise"), "std_dev", noise.std_dev)?;
        }
        Ok(())
    }
}

/// Sensor state carried between control periods.
#[derive(Debug, Clone)]
pub(crate) struct Sensor {
    /// Counts per radian of wheel angle, when an encoder is fitted [1/rad].
    counts_per_rad: Option<f64>,
    /// Speed of one count per period [rad/s].
    count_speed: f64,
    /// Encoder counts at the start of the previous period.
    previous_counts: [f64; 2],
    noise: Option<(SplitMix64, f64)>,
    /// The noise of the current period, drawn once so that repeated reads agree.
    current_noise: [f64; 2],
}

impl Sensor {
    /// A sensor for period `period_s` [s] whose wheels start at angles `angles` [rad].
    pub(crate) fn new(config: &SensorConfig, period_s: f64, angles: [f64; 2]) -> Self {
        let counts_per_rad = config
            .encoder
            .as_ref()
            .map(|e| f64::from(e.counts_per_rev) / TAU);
        let count_speed = counts_per_rad.map_or(0.0, |c| 1.0 / (c * period_s));
        let mut sensor = Self {
            counts_per_rad,
            count_speed,
            previous_counts: [0.0; 2],
            noise: config
                .speed_noise
                .as_ref()
                .map(|n| (SplitMix64::new(n.seed), n.std_dev)),
            current_noise: [0.0; 2],
        };
        sensor.previous_counts = sensor.counts(angles);
        sensor.draw_noise();
        sensor
    }

    /// Whole encoder counts at wheel angles `angles` [rad].
    fn counts(&self, angles: [f64; 2]) -> [f64; 2] {
        let c = self.counts_per_rad.unwrap_or(0.0);
        angles.map(|a| libm::floor(a * c))
    }

    fn draw_noise(&mut self) {
        if let Some((rng, std_dev)) = &mut self.noise {
            let std_dev = *std_dev;
            self.current_noise = rng.normal_pair().map(|g| std_dev * g);
        }
    }

    /// Called when a period ends: remembers the counts at its start, draws new noise.
    pub(crate) fn end_period(&mut self, start_angles: [f64; 2]) {
        self.previous_counts = self.counts(start_angles);
        self.draw_noise();
    }

    /// The encoder counters at wheel angles `angles` [rad], as a 32-bit timer register
    /// holds them (the whole count, wrapping), when an encoder is fitted.
    pub(crate) fn counter(&self, angles: [f64; 2]) -> Option<[u32; 2]> {
        self.counts_per_rad?;
        // floor(angle · counts/rad) fits i64 for any angle a run reaches; the register
        // keeps its low 32 bits.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        Some(self.counts(angles).map(|c| c as i64 as u32))
    }

    /// The reading at the start of the current period [rad/s].
    ///
    /// With an encoder: (counts now − counts one period ago) / counts per rad / T_s, which
    /// is 0 in the first period (no earlier count) and lags the true speed by T_s/2.
    pub(crate) fn read(&self, speeds: [f64; 2], angles: [f64; 2]) -> [f64; 2] {
        let base = match self.counts_per_rad {
            Some(_) => {
                let now = self.counts(angles);
                [0, 1].map(|i| (now[i] - self.previous_counts[i]) * self.count_speed)
            }
            None => speeds,
        };
        [0, 1].map(|i| base[i] + self.current_noise[i])
    }
}
