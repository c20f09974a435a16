//! The metrics of spec §5, computed from a recorded [`Trace`].
//!
//! Exact definitions (windows, combination over wheels, the FFT) are in `docs/sil.md`.

use crate::controller::Controller;
use crate::scenario::Scenario;
use crate::sim::trace::{Trace, WHEELS};
use rustfft::{FftPlanner, num_complex::Complex};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The metrics of every controller that ran on one preset.
pub type ControllerMetrics = BTreeMap<Controller, Metrics>;

/// Where the metric windows start and the thresholds that are not in the trace.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MetricsConfig {
    /// Start of the steady-state window \[s\] (spec: 5 s).
    pub window_start_s: f64,
    /// Start of the `ndo_rms` window \[s\] (spec: 1 s).
    pub ndo_start_s: f64,
    /// `hf_u` counts torque power strictly above this frequency \[Hz\] (spec: 50 Hz).
    pub hf_cutoff_hz: f64,
    /// t_conv tests |s| against this Φ \[rad/s\]: the controller's own boundary layer, and
    /// Table 2's 0.1 for a PI, which has none (spec §5; [`Self::for_controller`]).
    pub boundary_layer: f64,
    /// How long |s| must stay within Φ for `t_conv` \[s\] (spec: 1 s).
    pub conv_hold_s: f64,
}

impl Default for MetricsConfig {
    /// The values of spec §4–5.
    fn default() -> Self {
        Self {
            window_start_s: crate::scenario::METRICS_WINDOW_START_S,
            ndo_start_s: 1.0,
            hf_cutoff_hz: 50.0,
            boundary_layer: 0.1,
            conv_hold_s: 1.0,
        }
    }
}

impl MetricsConfig {
    /// This configuration with `t_conv`'s Φ set to `controller`'s boundary layer in
    /// `scenario` (as the controller holds it, in `f32`), or left as it is for a PI.
    pub fn for_controller(&self, scenario: &Scenario, controller: Controller) -> Self {
        match scenario.boundary_layer(controller) {
            Some(phi) => Self {
                boundary_layer: f64::from(phi),
                ..*self
            },
            None => *self,
        }
    }
}

/// Why metrics cannot be computed.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum MetricsError {
    /// A configuration value is not finite / not in range; names the field.
    #[error("metrics config field `{field}` is invalid: {value}")]
    Config {
        /// The offending [`MetricsConfig`] field.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// The trace has fewer than two samples at or after `window_start_s`.
    #[error(
        "trace of {len} samples ends before the metrics window (t ≥ {window_start_s} s) holds two samples"
    )]
    WindowTooShort {
        /// Trace length \[samples\].
        len: usize,
        /// Configured window start \[s\].
        window_start_s: f64,
    },
}

/// The metrics of one run, named exactly as in spec §5, in SI units.
///
/// Serialises to a flat JSON object with these field names. The two optional
/// metrics are omitted from the JSON when absent: `t_conv` when |s| never stays
/// within Φ for the hold time, `ndo_rms` for controllers without an observer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// RMS distance to the reference point over the window \[m\].
    pub dev_rms: f64,
    /// Maximum distance to the reference point over the window \[m\].
    pub dev_max: f64,
    /// Maximum distance to the reference point over the whole run \[m\].
    pub dev_max_all: f64,
    /// Σ|e_x|·T_s over the whole run \[m s\].
    pub iae_ex: f64,
    /// Σ|e_y|·T_s over the whole run \[m s\].
    pub iae_ey: f64,
    /// Σ|e_θ|·T_s over the whole run \[rad s\].
    pub iae_eth: f64,
    /// Torque total variation per second over the window, summed over wheels \[N m/s\].
    pub tv_u: f64,
    /// RMS of the torque above the cutoff, RMS-combined over wheels \[N m\].
    pub hf_u: f64,
    /// RMS of s over the window, both wheels \[rad/s\].
    pub s_rms: f64,
    /// Earliest t₀ after which |s_i| ≤ Φ for the hold time, both wheels \[s\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t_conv: Option<f64>,
    /// RMS(d − d̂) for t ≥ `ndo_start_s`, both wheels \[rad/s²\]; observer controllers only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ndo_rms: Option<f64>,
    /// RMS of the true disturbance d over the window, both wheels \[rad/s²\].
    pub d_rms: f64,
    /// Maximum |d_i| over the window and both wheels \[rad/s²\].
    pub d_peak: f64,
    /// Σ_k Σ_i τ²·T_s over the whole run \[N² m² s\].
    pub energy_u2: f64,
    /// Fraction of (sample, wheel) pairs in the window with the torque at the limit \[1\].
    pub sat_frac: f64,
    /// RMS of the speed the controller read minus the true wheel speed over the window,
    /// both wheels \[rad/s\]: the f32 rounding (≈ 10⁻⁷) with the ideal sensor, the estimator's error with an
    /// encoder. Absent from files written before it existed (read as 0).
    #[serde(default)]
    pub speed_err_rms: f64,
}

/// First sample index with `k·T_s ≥ t0`, tolerant of the rounding in `t0 / T_s`.
fn first_index_at(t0: f64, period_s: f64) -> usize {
    let k = (t0 / period_s - 1e-9).ceil();
    if k <= 0.0 { 0 } else { k as usize }
}

fn rms(sum_sq: f64, n: usize) -> f64 {
    (sum_sq / n as f64).sqrt()
}

impl Metrics {
    /// Computes every metric of `trace`; see `docs/sil.md` for the exact definitions.
    pub fn compute(trace: &Trace, cfg: &MetricsConfig) -> Result<Self, MetricsError> {
        validate(cfg)?;
        let ts = trace.period_s();
        let n = trace.len();
        let k0 = first_index_at(cfg.window_start_s, ts);
        if n < k0 + 2 {
            return Err(MetricsError::WindowTooShort {
                len: n,
                window_start_s: cfg.window_start_s,
            });
        }
        let win = k0..n;
        let nw = n - k0;

        // Every sum and extreme of the rows in two passes (`sums`), the FFT apart.
        let w = sums::window(trace, k0);
        let all = sums::whole(trace);
        let pairs = WHEELS * nw;
        let dev_rms = rms(w.dev_sq, nw);
        let tv_u = w.tv / (nw as f64 * ts);

        let tau = &trace.torque[win];
        let hf_u = {
            let power: f64 = (0..WHEELS)
                .map(|i| power_above(tau.iter().map(|t| t[i]), ts, cfg.hf_cutoff_hz))
                .sum();
            (power / WHEELS as f64).sqrt()
        };

        let t_conv = convergence_time(trace, cfg);

        let ndo_rms = trace.has_observer().then(|| {
            let k1 = first_index_at(cfg.ndo_start_s, ts).min(n);
            let sum_sq = trace.d[k1..]
                .iter()
                .zip(&trace.d_hat[k1..])
                .flat_map(|(d, h)| [d[0] - h[0], d[1] - h[1]])
                .map(|x| x * x)
                .sum::<f64>();
            rms(sum_sq, WHEELS * (n - k1))
        });

        let [iae_ex, iae_ey, iae_eth] = all.abs_error.map(|sum| sum * ts);
        Ok(Self {
            dev_rms,
            dev_max: w.dev_max,
            dev_max_all: all.dev_max,
            iae_ex,
            iae_ey,
            iae_eth,
            tv_u,
            hf_u,
            s_rms: rms(w.s_sq, pairs),
            t_conv,
            ndo_rms,
            d_rms: rms(w.d_sq, pairs),
            d_peak: w.d_peak,
            energy_u2: all.torque_sq * ts,
            sat_frac: w.saturated as f64 / pairs as f64,
            speed_err_rms: rms(w.speed_err_sq, pairs),
        })
    }
}

fn validate(cfg: &MetricsConfig) -> Result<(), MetricsError> {
    let checks = [
        (
            "window_start_s",
            cfg.window_start_s,
            cfg.window_start_s >= 0.0,
        ),
        ("ndo_start_s", cfg.ndo_start_s, cfg.ndo_start_s >= 0.0),
        ("hf_cutoff_hz", cfg.hf_cutoff_hz, cfg.hf_cutoff_hz >= 0.0),
        (
            "boundary_layer",
            cfg.boundary_layer,
            cfg.boundary_layer > 0.0,
        ),
        ("conv_hold_s", cfg.conv_hold_s, cfg.conv_hold_s > 0.0),
    ];
    for (field, value, ok) in checks {
        if !(ok && value.is_finite()) {
            return Err(MetricsError::Config { field, value });
        }
    }
    Ok(())
}

/// Mean power of `x` (mean removed) in the bins strictly above `cutoff_hz`.
///
/// Parseval for the unnormalised DFT X of N samples: (1/N)·Σ x² = (1/N²)·Σ |X_j|²;
/// bin j has frequency min(j, N − j)/(N·T_s), so both halves of the spectrum count.
fn power_above(
    x: impl ExactSizeIterator<Item = f64> + Clone,
    period_s: f64,
    cutoff_hz: f64,
) -> f64 {
    /// One per thread: the planner caches plans by length (every run of a scenario has
    /// the same window length, so sweeps plan the FFT once per thread), and the signal
    /// and scratch buffers keep their memory from run to run.
    struct Fft {
        planner: FftPlanner<f64>,
        buffer: Vec<Complex<f64>>,
        scratch: Vec<Complex<f64>>,
    }
    thread_local! {
        static FFT: std::cell::RefCell<Fft> = std::cell::RefCell::new(Fft {
            planner: FftPlanner::new(),
            buffer: Vec::new(),
            scratch: Vec::new(),
        });
    }
    let n = x.len();
    let mean = x.clone().sum::<f64>() / n as f64;
    let spectrum_power = |fft: &mut Fft| {
        let Fft {
            planner,
            buffer,
            scratch,
        } = fft;
        buffer.clear();
        buffer.extend(x.map(|v| Complex::new(v - mean, 0.0)));
        let plan = planner.plan_fft_forward(n);
        // Zeroed, as `process` allocates it every call: the very same computation.
        scratch.clear();
        scratch.resize(plan.get_inplace_scratch_len(), Complex::default());
        plan.process_with_scratch(buffer, scratch);
        let df = 1.0 / (n as f64 * period_s);
        buffer
            .iter()
            .enumerate()
            .filter(|(j, _)| (*j).min(n - j) as f64 * df > cutoff_hz)
            .map(|(_, c)| c.norm_sqr())
            .sum::<f64>()
    };
    let power = FFT.with(|fft| spectrum_power(&mut fft.borrow_mut()));
    power / (n as f64 * n as f64)
}

/// Earliest `t₀ = k₀·T_s` with both |s_i| ≤ Φ at every sample of [t₀, t₀ + hold).
///
/// The hold spans `H = round(hold / T_s)` samples, all of which must be in the trace.
fn convergence_time(trace: &Trace, cfg: &MetricsConfig) -> Option<f64> {
    let hold = ((cfg.conv_hold_s / trace.period_s()).round() as usize).max(1);
    let phi = cfg.boundary_layer;
    let mut run = 0usize;
    for (k, s) in trace.s.iter().enumerate() {
        if s.iter().all(|v| v.abs() <= phi) {
            run += 1;
            if run == hold {
                return Some(trace.t[k + 1 - hold]);
            }
        } else {
            run = 0;
        }
    }
    None
}

mod sums;
#[cfg(test)]
mod tests;
