//! Correction gains of the tracking estimators, by pole placement (f64, once per build).
//!
//! The estimators work in counts and periods, so the model is the same for every encoder
//! and period: the chain angle → speed (→ acceleration) with A = [[1, 1, ½], [0, 1, 1],
//! [0, 0, 1]] (or [[1, 1], [0, 1]]) and the measured angle y = C·x, C = [1, 0, 0]. The
//! estimator predicts x⁻ = A·x and corrects x = x⁻ + L·(y − C·x⁻), so its error obeys
//! e_{k+1} = (I − L·C)·A·e_k. Ackermann's formula for the pair (A, C·A) places every
//! eigenvalue of that matrix at z = exp(−ω₀·T_s): L = φ(A)·O⁻¹·eₙ with φ(A) = (A − z·I)ⁿ
//! and O = [C·A; C·A²; …; C·Aⁿ], here in closed form (the tests check it against the
//! matrices).

/// [l_angle, l_speed] of the two-state tracking loop (angle, speed) with a double pole
/// at `z` (per period: l_angle dimensionless, l_speed per period): Ackermann's formula
/// in closed form, l = [1 − z², (1 − z)²].
pub(crate) fn two_state(z: f64) -> Option<[f64; 2]> {
    let w = 1.0 - z;
    Some([1.0 - z * z, w * w])
}

/// [l_angle, l_speed, l_accel] of the three-state observer (angle, speed, disturbance
/// acceleration) with a triple pole at `z`: Ackermann's formula in closed form,
/// l = [1 − z³, 3/2·(1 − z)²·(1 + z), (1 − z)³].
pub(crate) fn three_state(z: f64) -> Option<[f64; 3]> {
    let w = 1.0 - z;
    Some([1.0 - z * z * z, 1.5 * w * w * (1.0 + z), w * w * w])
}

#[cfg(test)]
mod tests {
    // f64 matrix products of a test: nalgebra's operators on floats cannot overflow.
    #![allow(clippy::arithmetic_side_effects)]

    use super::*;
    use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};

    /// Ackermann's formula as matrices, the closed forms' reference.
    fn ackermann_two(z: f64) -> Option<[f64; 2]> {
        let a = Matrix2::new(1.0, 1.0, 0.0, 1.0);
        let shifted = a - Matrix2::identity() * z;
        let c = |m: Matrix2<f64>| m.row(0).into_owned();
        let o = Matrix2::from_rows(&[c(a), c(a * a)]);
        let l = shifted * shifted * o.try_inverse()? * Vector2::new(0.0, 1.0);
        Some([l.x, l.y])
    }

    fn ackermann_three(z: f64) -> Option<[f64; 3]> {
        let a = Matrix3::new(1.0, 1.0, 0.5, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0);
        let shifted = a - Matrix3::identity() * z;
        let c = |m: Matrix3<f64>| m.row(0).into_owned();
        let a2 = a * a;
        let o = Matrix3::from_rows(&[c(a), c(a2), c(a2 * a)]);
        let l = shifted * shifted * shifted * o.try_inverse()? * Vector3::new(0.0, 0.0, 1.0);
        Some([l.x, l.y, l.z])
    }

    /// The closed forms give the matrix formula's gains as the estimators hold them: the
    /// same f32 and Q16.16 coefficients at every bandwidth from 1 to 2000 rad/s in steps
    /// of 1 rad/s, at 10 kHz, 1 kHz and 100 Hz (where ω₀·T_s ≤ 2).
    #[test]
    fn the_closed_forms_quantise_like_the_matrix_formula() {
        use crate::scalar::quantise;
        use crate::{Field, I16F16};
        let f = Field::EstimatorBandwidth;
        let same = |a: f64, b: f64| {
            assert!((a - b).abs() <= 1e-12 * (1.0 + a.abs()), "{a} {b}");
            assert_eq!(
                quantise::<f32>(a, f).ok(),
                quantise::<f32>(b, f).ok(),
                "{a} {b}"
            );
            assert_eq!(
                quantise::<I16F16>(a, f).ok(),
                quantise::<I16F16>(b, f).ok(),
                "{a} {b}"
            );
        };
        for ts in [1.0e-4f64, 1.0e-3, 1.0e-2] {
            for bw in 1..=2000 {
                let x = f64::from(bw) * ts;
                if x > 2.0 {
                    break;
                }
                let z = libm::exp(-x);
                for (a, b) in three_state(z)
                    .unwrap()
                    .iter()
                    .zip(ackermann_three(z).unwrap())
                {
                    same(*a, b);
                }
                for (a, b) in two_state(z).unwrap().iter().zip(ackermann_two(z).unwrap()) {
                    same(*a, b);
                }
            }
        }
    }

    /// Cayley–Hamilton: the error matrix has every eigenvalue at z iff (M − z·I)ⁿ = 0.
    #[test]
    fn the_error_dynamics_have_their_poles_where_placed() {
        for z in [0.0, 0.5, 0.9, 0.99] {
            let [l0, l1, l2] = three_state(z).unwrap();
            let a = Matrix3::new(1.0, 1.0, 0.5, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0);
            let lc = Matrix3::new(l0, 0.0, 0.0, l1, 0.0, 0.0, l2, 0.0, 0.0);
            let m = (Matrix3::identity() - lc) * a - Matrix3::identity() * z;
            assert!((m * m * m).norm() < 1e-9, "z = {z}: {}", (m * m * m).norm());

            let [k0, k1] = two_state(z).unwrap();
            let a = Matrix2::new(1.0, 1.0, 0.0, 1.0);
            let lc = Matrix2::new(k0, 0.0, k1, 0.0);
            let m = (Matrix2::identity() - lc) * a - Matrix2::identity() * z;
            assert!((m * m).norm() < 1e-9, "z = {z}");
        }
    }

    /// A pole near 1 (a low bandwidth) gives small gains, the disturbance's smallest.
    #[test]
    fn a_slow_pole_gives_small_gains() {
        let [l0, l1, l2] = three_state(0.99).unwrap();
        // (1 − z)³ is the disturbance gain's order of magnitude.
        assert!(l2 > 0.0 && l2 < 1e-5, "{l2}");
        assert!(l1 > 0.0 && l1 < 1e-3 && l0 > 0.0 && l0 < 0.1, "{l0} {l1}");
    }
}
