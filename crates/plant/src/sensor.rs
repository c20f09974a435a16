//! Wheel-speed sensors: ideal, quadrature encoders, and optional white speed noise.

use crate::encoder::{EdgeCapture, Encoders, PeriodMotion};
use crate::error::{ConfigError, join, non_negative};
use crate::speed_noise::{SpeedNoise, SpeedNoiseConfig, SpeedNoiseTable};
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
    /// RMS displacement of each count's edge from its ideal place [counts], in
    /// [0, [`MAX_EDGE_ERROR`]]: fixed per edge (quadrature phase and line-width error),
    /// drawn once per encoder from the plant's seed (uniform, so at most √3 times this),
    /// the same every revolution. Default [`DEFAULT_EDGE_ERROR`].
    #[serde(default = "default_edge_error")]
    pub edge_error: f64,
    /// Tick rate of the timer that captures the edge times [Hz], > 0. Default
    /// [`DEFAULT_TIMER_HZ`].
    #[serde(default = "default_timer_hz")]
    pub timer_hz: u32,
}

/// The default [`EncoderConfig::edge_error`] [counts RMS]: about 4.5° electrical, between a
/// good optical module's typical and its worst-case state-width error (`docs/sil.md`).
pub const DEFAULT_EDGE_ERROR: f64 = 0.05;
/// The largest [`EncoderConfig::edge_error`] [counts RMS]: edges stay within ±0.43 counts
/// of their place, so they keep their order.
pub const MAX_EDGE_ERROR: f64 = 0.25;
/// The default [`EncoderConfig::timer_hz`] [Hz]: 1 µs ticks.
pub const DEFAULT_TIMER_HZ: u32 = 1_000_000;

fn default_edge_error() -> f64 {
    DEFAULT_EDGE_ERROR
}

fn default_timer_hz() -> u32 {
    DEFAULT_TIMER_HZ
}

impl EncoderConfig {
    /// An encoder of `counts_per_rev` with the default edge error and timer.
    pub fn new(counts_per_rev: u32) -> Self {
        Self {
            counts_per_rev,
            edge_error: DEFAULT_EDGE_ERROR,
            timer_hz: DEFAULT_TIMER_HZ,
        }
    }
}

impl SensorConfig {
    /// Checks every field; `path` is the table's own path (e.g. `sensor`).
    pub fn validate_at(&self, path: &str) -> Result<(), ConfigError> {
        if let Some(encoder) = &self.encoder {
            let at = join(path, "encoder");
            if encoder.counts_per_rev == 0 {
                return Err(ConfigError::new(join(&at, "counts_per_rev"), "must be > 0"));
            }
            non_negative(&at, "edge_error", encoder.edge_error)?;
            if encoder.edge_error > MAX_EDGE_ERROR {
                return Err(ConfigError::new(
                    join(&at, "edge_error"),
                    format!("must be <= {MAX_EDGE_ERROR} counts (RMS)"),
                ));
            }
            if encoder.timer_hz == 0 {
                return Err(ConfigError::new(join(&at, "timer_hz"), "must be > 0"));
            }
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
    /// The encoders, when fitted.
    encoders: Option<Encoders>,
    /// Speed of one count per period [rad/s].
    count_speed: f64,
    /// Encoder counts at the start of the previous period.
    previous_counts: [f64; 2],
    /// The white speed noise, when configured.
    noise: Option<SpeedNoise>,
    /// The noise of the current period, drawn once so that repeated reads agree.
    current_noise: [f64; 2],
}

impl Sensor {
    /// A sensor for period `period_s` [s] whose wheels start at angles `angles` [rad];
    /// the encoders' edge offsets are drawn from `seed`.
    pub(crate) fn new(config: &SensorConfig, period_s: f64, angles: [f64; 2], seed: u64) -> Self {
        let counts_per_rad = config
            .encoder
            .as_ref()
            .map(|e| f64::from(e.counts_per_rev) / TAU);
        let count_speed = counts_per_rad.map_or(0.0, |c| 1.0 / (c * period_s));
        let encoders = config
            .encoder
            .as_ref()
            .map(|e| Encoders::new(e.counts_per_rev, e.edge_error, e.timer_hz, period_s, seed));
        let mut sensor = Self {
            encoders,
            count_speed,
            previous_counts: [0.0; 2],
            noise: config.speed_noise.as_ref().map(SpeedNoise::new),
            current_noise: [0.0; 2],
        };
        sensor.previous_counts = sensor.counts(angles);
        sensor.draw_noise();
        sensor
    }

    /// Whole encoder counts at wheel angles `angles` [rad].
    fn counts(&self, angles: [f64; 2]) -> [f64; 2] {
        match &self.encoders {
            Some(e) => [0, 1].map(|i| e.count(i, angles[i]) as f64),
            None => [0.0; 2],
        }
    }

    fn draw_noise(&mut self) {
        if let Some(noise) = &mut self.noise {
            self.current_noise = noise.next();
        }
    }

    /// Reads the speed noise from `table` from now on, when it was made for this
    /// sensor's noise (see [`SpeedNoise::use_table`]); whether it does.
    pub(crate) fn use_speed_noise_table(&mut self, table: &SpeedNoiseTable) -> bool {
        self.noise.as_mut().is_some_and(|n| n.use_table(table))
    }

    /// Called when period `motion.k` ends: remembers the counts at its start, latches
    /// the encoders' edge times of the move, draws new noise.
    pub(crate) fn end_period(&mut self, motion: &PeriodMotion) {
        self.previous_counts = self.counts(motion.start);
        if let Some(e) = &mut self.encoders {
            e.end_period(motion);
        }
        self.draw_noise();
    }

    /// The encoder counters at wheel angles `angles` [rad], as a 32-bit timer register
    /// holds them (the whole count, wrapping), when an encoder is fitted.
    pub(crate) fn counter(&self, angles: [f64; 2]) -> Option<[u32; 2]> {
        self.encoders.as_ref().map(|e| e.counter(angles))
    }

    /// The capture timer at the start of period `k`, when an encoder is fitted.
    pub(crate) fn edge_times(&self, k: usize) -> Option<EdgeCapture> {
        self.encoders.as_ref().map(|e| e.times(k))
    }

    /// The reading at the start of the current period [rad/s].
    ///
    /// With an encoder: (counts now − counts one period ago) / counts per rad / T_s, which
    /// is 0 in the first period (no earlier count) and lags the true speed by T_s/2.
    pub(crate) fn read(&self, speeds: [f64; 2], angles: [f64; 2]) -> [f64; 2] {
        let base = match self.encoders {
            Some(_) => {
                let now = self.counts(angles);
                [0, 1].map(|i| (now[i] - self.previous_counts[i]) * self.count_speed)
            }
            None => speeds,
        };
        [0, 1].map(|i| base[i] + self.current_noise[i])
    }
}
