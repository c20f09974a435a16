//! The rough fit of one wheel's open-loop response: J and b of J·ω̇ = τ − b·ω.

use ndo_smc_protocol::link::MotorWire;

/// The response fitted to J·ω̇ = τ − b·ω ([`fit`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fit {
    /// Inertia the wheel's torque sees J [kg m²] (with the robot on the ground, the
    /// robot's share seen by this wheel).
    pub inertia: f64,
    /// Damping b [N m s/rad]: viscous friction and the motor's back-EMF at the fixed
    /// duty.
    pub damping: f64,
    /// `damping` less the motor's back-EMF damping from the motor parameters,
    /// k_t·k_e·N²·η/R: the viscous friction b_w [N m s/rad].
    pub viscous_friction: f64,
    /// Samples used.
    pub samples: usize,
}

/// The motor's damping at the wheel at a fixed duty, k_t·k_e·N²·η/R [N m s/rad].
pub fn back_emf_damping(m: &MotorWire) -> f64 {
    let n = f64::from(m.gear_ratio);
    f64::from(m.torque_constant)
        * f64::from(m.back_emf_constant)
        * n
        * n
        * f64::from(m.gear_efficiency)
        / f64::from(m.resistance)
}

/// J and b from the angle log `(t [s], θ [rad])` of a wheel under a constant torque
/// `torque` \[N m\], by least squares on ω̇ = (τ − b·ω)/J. ω and ω̇ are central
/// differences of the logged angle over the uneven sample times (ω at the midpoints,
/// ω̇ between them); with τ constant the model is a line, ω̇ = a − c·ω, a = τ/J and
/// c = b/J, fitted by ordinary least squares over every sample. Rough: the samples
/// come at the telemetry rate, the count is quantised, and a robot on the ground loads
/// the wheel with its share of the robot's inertia. A fit whose slope does not come
/// out positive (the wheel never slowed its acceleration: too short a test for the
/// damping to show) reports the inertia from the mean acceleration and zero damping.
pub fn fit(angle: &[(f64, f64)], torque: f64) -> Fit {
    let speeds: Vec<(f64, f64)> = angle
        .windows(2)
        .filter_map(|w| {
            let [(t0, a0), (t1, a1)] = [w[0], w[1]];
            let dt = t1 - t0;
            (dt > 0.0).then(|| (0.5 * (t0 + t1), (a1 - a0) / dt))
        })
        .collect();
    let pairs: Vec<(f64, f64)> = speeds
        .windows(2)
        .filter_map(|w| {
            let [(t0, w0), (t1, w1)] = [w[0], w[1]];
            let dt = t1 - t0;
            (dt > 0.0).then(|| (0.5 * (w0 + w1), (w1 - w0) / dt))
        })
        .collect();
    #[allow(clippy::cast_precision_loss)] // a sample count
    let n = pairs.len() as f64;
    let empty = Fit {
        inertia: f64::NAN,
        damping: f64::NAN,
        viscous_friction: f64::NAN,
        samples: pairs.len(),
    };
    if pairs.len() < 2 {
        return empty;
    }
    let mean_w = pairs.iter().map(|p| p.0).sum::<f64>() / n;
    let mean_a = pairs.iter().map(|p| p.1).sum::<f64>() / n;
    let sww: f64 = pairs.iter().map(|p| (p.0 - mean_w).powi(2)).sum();
    let swa: f64 = pairs.iter().map(|p| (p.0 - mean_w) * (p.1 - mean_a)).sum();
    let slope = if sww > 0.0 { swa / sww } else { 0.0 };
    let (a, c) = if slope < 0.0 {
        (mean_a - slope * mean_w, -slope)
    } else {
        (mean_a, 0.0)
    };
    if a <= 0.0 {
        return empty;
    }
    let inertia = torque / a;
    Fit {
        inertia,
        damping: c * inertia,
        viscous_friction: f64::NAN,
        samples: pairs.len(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// θ(t) of J·ω̇ = τ − b·ω from rest: ω = (τ/b)(1 − e^(−t·b/J)).
    fn response(j: f64, b: f64, torque: f64, rate_hz: f64, n: usize) -> Vec<(f64, f64)> {
        let tau_s = j / b;
        (0..n)
            .map(|k| {
                #[allow(clippy::cast_precision_loss)]
                let t = k as f64 / rate_hz;
                let theta = torque / b * (t - tau_s * (1.0 - (-t / tau_s).exp()));
                (t, theta)
            })
            .collect()
    }

    #[test]
    fn the_fit_recovers_inertia_and_damping_from_a_spin_up() {
        let f = fit(&response(0.3, 0.8, 0.3, 50.0, 75), 0.3);
        assert!((f.inertia - 0.3).abs() < 0.03, "{f:?}");
        assert!((f.damping - 0.8).abs() < 0.08, "{f:?}");
        assert_eq!(f.samples, 73);
        // Too short for the damping to show: the mean acceleration, no damping.
        let f = fit(&response(0.3, 1e-6, 0.3, 50.0, 20), 0.3);
        assert!((f.inertia - 0.3).abs() < 0.01 && f.damping == 0.0, "{f:?}");
        // Nothing to fit.
        assert!(fit(&[(0.0, 0.0), (0.02, 0.0)], 0.3).inertia.is_nan());
    }
}
