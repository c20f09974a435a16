//! The sensor's white wheel-speed noise: drawn period by period, or read from a table of
//! the same stream computed once (for setups run many times, as a tuning ensemble's).

use crate::noise::SplitMix64;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// White speed noise, independent per wheel and per control period.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeedNoiseConfig {
    /// Standard deviation [rad/s].
    pub std_dev: f64,
    /// Seed of its own SplitMix64 stream (independent of the terrain noise).
    pub seed: u64,
}

/// The noise [rad/s] of periods 0, 1, … of one [`SpeedNoiseConfig`], precomputed.
///
/// A plant given one ([`Plant::with_speed_noise_table`](crate::Plant::with_speed_noise_table))
/// reads period k's noise from it instead of drawing it: the same bits (the table is the
/// very stream the sensor draws), continued by the stream itself after the table's end.
#[derive(Debug, Clone)]
pub struct SpeedNoiseTable {
    config: SpeedNoiseConfig,
    samples: Arc<[[f64; 2]]>,
    /// The generator after the samples.
    tail: SplitMix64,
}

impl SpeedNoiseTable {
    /// The noise of the first `periods` periods of `config`'s stream.
    pub fn new(config: &SpeedNoiseConfig, periods: usize) -> Self {
        let mut stream = Stream::new(config);
        let samples = (0..periods).map(|_| stream.draw()).collect();
        Self {
            config: config.clone(),
            samples,
            tail: stream.rng,
        }
    }

    /// The configuration the table was made for.
    pub fn config(&self) -> &SpeedNoiseConfig {
        &self.config
    }

    /// Number of precomputed periods.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// True when nothing was precomputed.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }
}

/// The stream drawn period by period: a normal pair from SplitMix64, times σ.
#[derive(Debug, Clone)]
struct Stream {
    rng: SplitMix64,
    std_dev: f64,
}

impl Stream {
    fn new(config: &SpeedNoiseConfig) -> Self {
        Self {
            rng: SplitMix64::new(config.seed),
            std_dev: config.std_dev,
        }
    }

    fn draw(&mut self) -> [f64; 2] {
        let std_dev = self.std_dev;
        self.rng.normal_pair().map(|g| std_dev * g)
    }
}

/// Where the sensor's noise comes from, one period after the other.
#[derive(Debug, Clone)]
pub(crate) struct SpeedNoise {
    config: SpeedNoiseConfig,
    /// Periods drawn so far.
    drawn: usize,
    /// The table, when one is read.
    table: Option<Arc<[[f64; 2]]>>,
    /// Drawn from while there is no table or once it is used up.
    stream: Stream,
}

impl SpeedNoise {
    /// `config`'s stream, drawn period by period.
    pub(crate) fn new(config: &SpeedNoiseConfig) -> Self {
        Self {
            config: config.clone(),
            drawn: 0,
            table: None,
            stream: Stream::new(config),
        }
    }

    /// Reads the rest of the stream from `table` when it was made for this configuration
    /// and holds at least the periods drawn so far (which are its first ones); `false`,
    /// and nothing changed, otherwise.
    pub(crate) fn use_table(&mut self, table: &SpeedNoiseTable) -> bool {
        if self.table.is_some() || table.config != self.config || self.drawn > table.len() {
            return false;
        }
        self.table = Some(table.samples.clone());
        self.stream.rng = table.tail.clone();
        true
    }

    /// The next period's noise [rad/s].
    pub(crate) fn next(&mut self) -> [f64; 2] {
        let stored = self.table.as_ref().and_then(|t| t.get(self.drawn).copied());
        self.drawn += 1;
        stored.unwrap_or_else(|| self.stream.draw())
    }
}
