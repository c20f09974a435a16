//! The terrain noise of spec §3: SplitMix64 → uniforms → Box–Muller → two first-order sections.

use std::f64::consts::TAU;
use std::sync::Arc;

/// SplitMix64's state increment per output (the golden ratio's 64-bit fraction).
const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64 pseudo-random generator (Steele, Lea & Flood 2014), exactly as in spec §3.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator whose first output is derived from `seed`.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64-bit output.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(GAMMA);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Skips `outputs` outputs: the generator then gives what it would after that many
    /// [`next_u64`](Self::next_u64) calls (its state moves by a fixed step per output, so
    /// any position of the stream is reached at once).
    pub fn advance(&mut self, outputs: u64) {
        self.state = self.state.wrapping_add(outputs.wrapping_mul(GAMMA));
    }

    /// A uniform sample in (0, 1]: ((out >> 11) + 1)·2⁻⁵³, never 0 so that ln is finite.
    pub fn uniform(&mut self) -> f64 {
        const TWO_POW_MINUS_53: f64 = 1.0 / 9_007_199_254_740_992.0;
        ((self.next_u64() >> 11) + 1) as f64 * TWO_POW_MINUS_53
    }

    /// Two independent standard normal samples by Box–Muller: u1 then u2,
    /// ρ = sqrt(−2 ln u1), returns [ρ cos 2πu2, ρ sin 2πu2].
    pub fn normal_pair(&mut self) -> [f64; 2] {
        let u1 = self.uniform();
        let u2 = self.uniform();
        let rho = libm::sqrt(-2.0 * libm::log(u1));
        let phase = TAU * u2;
        [rho * libm::cos(phase), rho * libm::sin(phase)]
    }
}

/// Unit-variance band-limited noise pair (n_R, n_L), one sample per control period.
///
/// Each white normal sample passes x1 ← α x1 + (1−α) G g, then x2 ← α x2 + (1−α) x1,
/// n = x2, with α = exp(−8 T_s) (corner ≈ 8 rad/s) and G chosen so the stationary
/// variance of x2 is exactly 1. States start at 0, so early samples are small.
#[derive(Debug, Clone, PartialEq)]
pub struct TerrainNoise {
    rng: SplitMix64,
    alpha: f64,
    gain: f64,
    first: [f64; 2],
    second: [f64; 2],
}

/// Filter pole rate of both sections [1/s] (spec §3).
pub const NOISE_POLE_RATE: f64 = 8.0;

impl TerrainNoise {
    /// Generator for control period `period_s` [s] (must be > 0; the plant validates it).
    pub fn new(seed: u64, period_s: f64) -> Self {
        let alpha = libm::exp(-NOISE_POLE_RATE * period_s);
        Self {
            rng: SplitMix64::new(seed),
            alpha,
            gain: Self::unit_variance_gain(alpha),
            first: [0.0; 2],
            second: [0.0; 2],
        }
    }

    /// G = [(1−α)⁴(1+α²)/(1−α²)³]^(−1/2): the input gain that makes Var(x2) = 1.
    pub fn unit_variance_gain(alpha: f64) -> f64 {
        let one_minus = 1.0 - alpha;
        let one_minus_sq = 1.0 - alpha * alpha;
        let variance_per_unit_gain =
            one_minus * one_minus * one_minus * one_minus * (1.0 + alpha * alpha)
                / (one_minus_sq * one_minus_sq * one_minus_sq);
        1.0 / libm::sqrt(variance_per_unit_gain)
    }

    /// Filter coefficient α = exp(−8 T_s) [-].
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// Input gain G [-].
    pub fn gain(&self) -> f64 {
        self.gain
    }

    /// The next noise pair [n_R, n_L] [-].
    #[allow(clippy::should_implement_trait)] // an infinite stream; the spec calls it `next`
    pub fn next(&mut self) -> [f64; 2] {
        let white = self.rng.normal_pair();
        let a = self.alpha;
        for ((first, second), g) in self.first.iter_mut().zip(&mut self.second).zip(white) {
            *first = a * *first + (1.0 - a) * self.gain * g;
            *second = a * *second + (1.0 - a) * *first;
        }
        self.second
    }
}

/// Terrain noise precomputed for a run, cheap to clone and share between controllers.
///
/// Holds `len()` samples plus the generator state after them, so a plant that runs
/// longer than planned continues the very same stream instead of failing.
#[derive(Debug, Clone)]
pub struct NoiseTable {
    samples: Arc<[[f64; 2]]>,
    tail: TerrainNoise,
}

/// Most samples a [`NoiseTable`] precomputes: 2²² (70 min at 1 ms, 64 MiB). A plant that
/// runs longer draws the rest from the table's generator, the same stream; so a huge
/// `steps` costs time, not an allocation the machine may not have.
pub const MAX_PRECOMPUTED: usize = 1 << 22;

impl NoiseTable {
    /// The first `steps` samples of `TerrainNoise::new(seed, period_s)`, at most
    /// [`MAX_PRECOMPUTED`] of them (the stream continues after the table either way).
    pub fn new(seed: u64, period_s: f64, steps: usize) -> Self {
        let mut tail = TerrainNoise::new(seed, period_s);
        let samples: Arc<[[f64; 2]]> = (0..steps.min(MAX_PRECOMPUTED))
            .map(|_| tail.next())
            .collect();
        Self { samples, tail }
    }

    /// Number of precomputed samples.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// True when nothing was precomputed.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// The precomputed samples, index k = control period.
    pub fn samples(&self) -> &[[f64; 2]] {
        &self.samples
    }

    /// A generator positioned right after the precomputed samples.
    pub(crate) fn tail(&self) -> TerrainNoise {
        self.tail.clone()
    }
}
