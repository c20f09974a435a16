//! Quadrature counts → wheel speed: the core's speed estimator on the board's counters.

use ndo_smc::{ConfigError, EstimatorState, Field, NominalModel, Scalar, SpeedEstimator, Wheels};

use crate::{AppError, AppField, EncoderParams};

/// The validated encoders: the estimator in the law's scalar, the mounting and the
/// over-speed limit on the raw count change.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Encoder<S> {
    estimator: SpeedEstimator<S>,
    params: EncoderParams,
    /// One count per period [rad/s] (f64 from the parameters, rounded once).
    count_speed: f32,
}

impl<S: Scalar> Encoder<S> {
    /// Builds the estimator for `model` at period `period_s` \[s\] (already validated).
    ///
    /// # Errors
    /// `encoder.counts_per_rev` zero, or so fine or coarse that a coefficient leaves
    /// `S`'s range; `encoder.bandwidth` not finite, not positive or above the
    /// estimator's stable range.
    pub(crate) fn new(
        p: &EncoderParams,
        model: &NominalModel,
        period_s: f32,
    ) -> Result<Self, AppError> {
        let estimator =
            SpeedEstimator::new(model, &p.estimator_params(), period_s).map_err(estimator_error)?;
        let per_count =
            core::f64::consts::TAU / (f64::from(p.counts_per_rev) * f64::from(period_s));
        #[allow(clippy::cast_possible_truncation)] // rounding to f32 is the intent
        let count_speed = per_count as f32;
        Ok(Self {
            estimator,
            params: *p,
            count_speed,
        })
    }

    /// The counter readings as the estimator takes them: mirrored encoders negated
    /// (still a wrapping 16-bit counter), so that forwards counts up on both wheels.
    pub(crate) fn forward(&self, counts: Wheels<u16>) -> Wheels<u16> {
        counts.zip_with(Wheels::from(self.params.invert), |c, invert| {
            if invert { c.wrapping_neg() } else { c }
        })
    }

    /// A state at rest at the raw counter readings `counts`.
    pub(crate) fn reset(&self, counts: Wheels<u16>) -> EstimatorState<S, u16> {
        self.estimator.reset(self.forward(counts))
    }

    /// `true` if a state of `other` means the same here (same kind, resolution and
    /// mounting: only the bandwidth or the model may differ).
    pub(crate) fn same_state_as(&self, other: &Self) -> bool {
        let (a, b) = (&self.params, &other.params);
        a.estimator == b.estimator && a.counts_per_rev == b.counts_per_rev && a.invert == b.invert
    }

    /// The estimator.
    pub fn estimator(&self) -> &SpeedEstimator<S> {
        &self.estimator
    }

    /// Speed resolution of the count difference: one count per period [rad/s].
    pub fn count_speed(&self) -> f32 {
        self.count_speed
    }
}

/// The estimator's error as the board's field: the bandwidth, or else the resolution
/// (every other coefficient scales with the counts per revolution).
fn estimator_error(e: ConfigError) -> AppError {
    let field = match e.field() {
        Field::EstimatorBandwidth => AppField::EstimatorBandwidth,
        _ => AppField::CountsPerRev,
    };
    match e {
        ConfigError::NonFinite(_) => AppError::NonFinite(field),
        ConfigError::NonPositive(_) => AppError::NonPositive(field),
        _ => AppError::OutOfRange(field),
    }
}
