//! The zero-phase low-pass applied alike to every column of the regression.
//!
//! A second-order Butterworth run forward and then backward (4th order, no phase lag, gain
//! 1/2 at the cutoff). Filtering every column of y = A·θ with the same linear filter keeps
//! the equation exact row by row (each filtered row is one linear combination of the
//! rows), so the filter removes noise without biasing the fit.

use biquad::{Biquad, Coefficients, DirectForm2Transposed, Q_BUTTERWORTH_F64, Type};

/// Why a filter cannot be built.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum FilterError {
    /// The cutoff must be finite, > 0 and below a quarter of the sample rate.
    #[error(
        "cutoff_hz: must be > 0 and < {limit_hz:.3} Hz (a quarter of the log's {sample_hz:.3} Hz sample rate), got {cutoff_hz}"
    )]
    Cutoff {
        /// The cutoff asked for \[Hz\].
        cutoff_hz: f64,
        /// The log's sample rate \[Hz\].
        sample_hz: f64,
        /// The highest cutoff allowed \[Hz\].
        limit_hz: f64,
    },
}

/// A zero-phase Butterworth low-pass for one sample rate.
#[derive(Debug, Clone, Copy)]
pub struct ZeroPhaseLowPass {
    coefficients: Coefficients<f64>,
}

impl ZeroPhaseLowPass {
    /// The filter with cutoff `cutoff_hz` \[Hz\] for samples at `sample_hz` \[Hz\].
    ///
    /// # Errors
    /// [`FilterError::Cutoff`] unless 0 < cutoff < sample_hz / 4.
    pub fn new(cutoff_hz: f64, sample_hz: f64) -> Result<Self, FilterError> {
        let limit_hz = sample_hz / 4.0;
        let bad = FilterError::Cutoff {
            cutoff_hz,
            sample_hz,
            limit_hz,
        };
        if !(cutoff_hz.is_finite() && cutoff_hz > 0.0 && cutoff_hz < limit_hz) {
            return Err(bad);
        }
        // Normalised to the Nyquist frequency (`from_params` of biquad 0.5 divides by 2·fs).
        let coefficients = Coefficients::<f64>::from_normalized_params(
            Type::LowPass,
            2.0 * cutoff_hz / sample_hz,
            Q_BUTTERWORTH_F64,
        )
        .map_err(|_| bad)?;
        Ok(Self { coefficients })
    }

    /// `x` filtered forward, then backward.
    pub fn apply(&self, x: &[f64]) -> Vec<f64> {
        let mut forward = DirectForm2Transposed::<f64>::new(self.coefficients);
        let mut y: Vec<f64> = x.iter().map(|&v| forward.run(v)).collect();
        let mut backward = DirectForm2Transposed::<f64>::new(self.coefficients);
        for v in y.iter_mut().rev() {
            *v = backward.run(*v);
        }
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gain_at(f: f64, fc: f64, fs: f64) -> f64 {
        let lp = ZeroPhaseLowPass::new(fc, fs).unwrap();
        let n = 20_000;
        let x: Vec<f64> = (0..n)
            .map(|k| (std::f64::consts::TAU * f * k as f64 / fs).sin())
            .collect();
        let y = lp.apply(&x);
        // Amplitude in the middle, away from the edges.
        let mid = &y[n / 4..3 * n / 4];
        mid.iter().fold(0.0_f64, |a, v| a.max(v.abs()))
    }

    #[test]
    fn the_cutoff_is_where_it_is_asked_for_and_the_passband_is_flat() {
        let (fc, fs) = (10.0, 1000.0);
        assert!((gain_at(fc, fc, fs) - 0.5).abs() < 0.01);
        assert!((gain_at(1.0, fc, fs) - 1.0).abs() < 1e-3);
        assert!(gain_at(100.0, fc, fs) < 1e-3);
    }

    #[test]
    fn there_is_no_phase_lag() {
        let (fc, fs) = (10.0, 1000.0);
        let lp = ZeroPhaseLowPass::new(fc, fs).unwrap();
        let x: Vec<f64> = (0..10_000)
            .map(|k| (std::f64::consts::TAU * 2.0 * k as f64 / fs).sin())
            .collect();
        let y = lp.apply(&x);
        let err = (2000..8000)
            .map(|k| (y[k] - x[k]).abs())
            .fold(0.0, f64::max);
        assert!(err < 5e-3, "{err}");
    }

    #[test]
    fn cutoffs_outside_the_band_are_rejected() {
        for fc in [0.0, -1.0, 250.0, f64::NAN] {
            let e = ZeroPhaseLowPass::new(fc, 1000.0).unwrap_err();
            assert!(e.to_string().contains("cutoff_hz"), "{e}");
        }
    }
}
