//! Puts one fault case into a closed-loop run, as a [`LoopHook`].

use super::closed_loop::LoopHook;
use crate::scenario::{FaultKind, FaultSpec, FaultTiming};
use ndo_smc_plant::{Plant, SplitMix64};

/// Injects one validated [`FaultSpec`] into a run at control period `period_s`.
///
/// Plant faults (traction, torque limit, payload) are set at the fault's first period and
/// undone at its end; sensor faults rewrite the reading the controller sees; an overrun
/// keeps the controller from running.
#[derive(Debug, Clone)]
pub struct FaultInjector {
    spec: FaultSpec,
    timing: FaultTiming,
    period_s: f64,
    /// The last reading before a freeze \[rad/s\].
    last_good: [f64; 2],
    /// Encoder counts per rad/s held for one period (counts_per_rev · T_s / 2π), when the
    /// controllers read counts: the sensor faults then act on the counter.
    counts_per_speed: Option<f64>,
    /// The last counter reading before the fault, and the change over its last period.
    last_counts: [u32; 2],
    last_moved: [u32; 2],
    noise: SplitMix64,
    /// What the plant had before a plant fault, restored at its end.
    saved: Saved,
}

#[derive(Debug, Clone, Copy, Default)]
struct Saved {
    torque_limit: f64,
    mass_factors: [f64; 2],
}

impl FaultInjector {
    /// The injector of `spec` (validated) at period `period_s` \[s\].
    pub fn new(spec: &FaultSpec, period_s: f64) -> Self {
        Self {
            spec: spec.clone(),
            timing: spec.timing(period_s),
            period_s,
            last_good: [0.0; 2],
            counts_per_speed: None,
            last_counts: [0; 2],
            last_moved: [0; 2],
            noise: SplitMix64::new(spec.seed.unwrap_or(1)),
            saved: Saved::default(),
        }
    }

    /// The same injector for a plant with an encoder of `counts_per_rev` counts per wheel
    /// revolution, whose counts the controllers read: a freeze holds the counter's last
    /// rate, a zero stops it, a glitch offsets it for the fault's periods by the counts of
    /// its magnitude over one period, a noise ramp adds the angle of its speed noise.
    pub fn on_encoder(self, counts_per_rev: Option<u32>) -> Self {
        let period_s = self.period_s;
        Self {
            counts_per_speed: counts_per_rev
                .map(|c| f64::from(c) * period_s / std::f64::consts::TAU),
            ..self
        }
    }

    /// Whether the fault acts in period k.
    pub fn active(&self, k: usize) -> bool {
        k >= self.timing.start_k && (self.timing.to_the_end || k < self.timing.end_k)
    }

    fn per_wheel(&self, w: [f64; 2], f: impl Fn(f64) -> f64) -> [f64; 2] {
        let wheel = self.spec.wheel();
        [0, 1].map(|i| if wheel.hits(i) { f(w[i]) } else { w[i] })
    }
}

// The plant methods only fail on values that `FaultSpec::validate` already refused, so
// their results are ignored here: a step has no error path.
impl LoopHook for FaultInjector {
    fn before_period(&mut self, k: usize, plant: &mut Plant) {
        let (start, end) = (self.timing.start_k, self.timing.end_k);
        let m = self.spec.magnitude_or(1.0);
        let onset = k == start;
        let over = k == end && !self.timing.to_the_end && end > start;
        match self.spec.kind {
            FaultKind::TractionLoss if onset => {
                let wheel = self.spec.wheel();
                let _ =
                    plant.set_traction_scale([0, 1].map(|i| if wheel.hits(i) { m } else { 1.0 }));
            }
            FaultKind::TractionLoss if over => {
                let _ = plant.set_traction_scale([1.0, 1.0]);
            }
            FaultKind::TorqueLimit if onset => {
                self.saved.torque_limit = plant.torque_limit();
                let _ = plant.set_torque_limit(m * self.saved.torque_limit);
            }
            FaultKind::TorqueLimit if over => {
                let _ = plant.set_torque_limit(self.saved.torque_limit);
            }
            FaultKind::Payload if onset => {
                let r = plant.robot();
                self.saved.mass_factors = [r.mass_factor, r.inertia_factor];
                let [fm, fi] = self.saved.mass_factors;
                let _ = plant.set_mass_factors(m * fm, m * fi);
            }
            FaultKind::Payload if over => {
                let [fm, fi] = self.saved.mass_factors;
                let _ = plant.set_mass_factors(fm, fi);
            }
            _ => {}
        }
    }

    fn measurement(&mut self, k: usize, w: [f64; 2]) -> [f64; 2] {
        if !self.active(k) {
            self.last_good = w;
            return w;
        }
        let m = self.spec.magnitude_or(0.0);
        match self.spec.kind {
            FaultKind::EncoderFreeze => {
                let held = self.last_good;
                let wheel = self.spec.wheel();
                [0, 1].map(|i| if wheel.hits(i) { held[i] } else { w[i] })
            }
            FaultKind::EncoderZero => self.per_wheel(w, |_| 0.0),
            FaultKind::EncoderGlitch => self.per_wheel(w, |x| x + m),
            FaultKind::NoiseRamp => {
                let (start, end) = (self.timing.start_k, self.timing.end_k);
                let ramp = ((k - start) as f64 / (end - start) as f64).min(1.0);
                let g = self.noise.normal_pair();
                let sigma = m * ramp;
                let wheel = self.spec.wheel();
                [0, 1].map(|i| {
                    if wheel.hits(i) {
                        w[i] + sigma * g[i]
                    } else {
                        w[i]
                    }
                })
            }
            _ => w,
        }
    }

    fn counts(&mut self, k: usize, counts: [u32; 2]) -> [u32; 2] {
        let Some(per_speed) = self.counts_per_speed else {
            return counts;
        };
        if !self.active(k) {
            self.last_moved = [0, 1].map(|i| counts[i].wrapping_sub(self.last_counts[i]));
            self.last_counts = counts;
            return counts;
        }
        let wheel = self.spec.wheel();
        // Whole counts of an angle offset (a speed held for one period), wrapping like the register.
        let offset = |speed: f64| (speed * per_speed).round() as i64 as u32;
        let m = self.spec.magnitude_or(0.0);
        let out = match self.spec.kind {
            FaultKind::EncoderFreeze => {
                let moved = self.last_moved;
                self.last_counts = [0, 1].map(|i| self.last_counts[i].wrapping_add(moved[i]));
                self.last_counts
            }
            FaultKind::EncoderZero => self.last_counts,
            FaultKind::EncoderGlitch => counts.map(|c| c.wrapping_add(offset(m))),
            FaultKind::NoiseRamp => {
                let (start, end) = (self.timing.start_k, self.timing.end_k);
                let ramp = ((k - start) as f64 / (end - start) as f64).min(1.0);
                let g = self.noise.normal_pair();
                [0, 1].map(|i| counts[i].wrapping_add(offset(m * ramp * g[i])))
            }
            _ => counts,
        };
        [0, 1].map(|i| if wheel.hits(i) { out[i] } else { counts[i] })
    }

    fn controller_runs(&mut self, k: usize) -> bool {
        !(self.spec.kind == FaultKind::Overrun && self.active(k))
    }
}
