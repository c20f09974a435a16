//! The delay from a received `/cmd_vel` to the wheel command handed to the board's link.

use std::time::Duration;

/// Recorded delays, bounded (the newest `CAPACITY` are kept).
#[derive(Clone, Debug, Default)]
pub struct Latency {
    samples: Vec<Duration>,
    next: usize,
}

const CAPACITY: usize = 100_000;

/// Median and 99th percentile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    /// Samples.
    pub count: usize,
    /// Median \[µs\].
    pub median_us: f64,
    /// 99th percentile \[µs\].
    pub p99_us: f64,
    /// Largest \[µs\].
    pub max_us: f64,
}

impl Latency {
    /// Records one delay.
    pub fn record(&mut self, d: Duration) {
        if self.samples.len() < CAPACITY {
            self.samples.push(d);
        } else if let Some(slot) = self.samples.get_mut(self.next) {
            *slot = d;
            self.next = (self.next + 1) % CAPACITY;
        }
    }

    /// The summary, `None` before the first sample.
    pub fn summary(&self) -> Option<Summary> {
        let mut s = self.samples.clone();
        if s.is_empty() {
            return None;
        }
        s.sort_unstable();
        let at = |q: f64| {
            #[allow(
                clippy::cast_possible_truncation,
                clippy::cast_sign_loss,
                clippy::cast_precision_loss
            )] // an index within the vector
            let i = ((s.len() - 1) as f64 * q).round() as usize;
            s.get(i).map_or(0.0, |d| d.as_secs_f64() * 1e6)
        };
        Some(Summary {
            count: s.len(),
            median_us: at(0.5),
            p99_us: at(0.99),
            max_us: at(1.0),
        })
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn median_and_p99_of_a_known_spread() {
        let mut l = Latency::default();
        assert!(l.summary().is_none());
        for us in 1..=1000 {
            l.record(Duration::from_micros(us));
        }
        let s = l.summary().unwrap();
        assert_eq!(s.count, 1000);
        assert!((s.median_us - 500.5).abs() <= 1.0, "{s:?}");
        assert!((s.p99_us - 990.0).abs() <= 1.5, "{s:?}");
        assert!((s.max_us - 1000.0).abs() < 1e-6);
    }
}
