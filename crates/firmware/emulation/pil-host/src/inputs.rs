//! Deterministic replay inputs that reach the step's awkward corners: signed
//! zeros, subnormals, huge magnitudes (the core's clamp to ±10⁶, saturation, the
//! large-argument path of `sincosf`), and plain values. All finite: NaN payloads
//! produced by invalid operations differ between x86 SSE, the Cortex-M4 FPU and
//! soft float, so they cannot be compared bit for bit; the real controller's
//! inputs are finite by construction.

use ndo_smc::{Pose, ReferenceState, Wheels};
use ndo_smc_pil_kernel::Input;
use ndo_smc_plant::SplitMix64;

const SPECIAL: [f32; 10] = [
    0.0,
    -0.0,
    1.0e-45,        // smallest subnormal
    -1.1754942e-38, // largest negative subnormal
    f32::MIN_POSITIVE,
    f32::MAX,
    -f32::MAX,
    1.0,
    -1.0,
    core::f32::consts::PI,
];

fn value(rng: &mut SplitMix64) -> f32 {
    let r = rng.next_u64();
    match r % 10 {
        // Any finite bit pattern (uniform over encodings, so heavy on extremes).
        0 => {
            let bits = (r >> 32) as u32;
            let f = f32::from_bits(bits);
            if f.is_finite() {
                f
            } else {
                f32::from_bits(bits & 0xBF7F_FFFF)
            }
        }
        1 => SPECIAL[((r >> 32) % SPECIAL.len() as u64) as usize],
        // Uniform in [-8, 8): the range a wheel-speed controller lives in.
        _ => ((r >> 40) as f32 / (1u64 << 24) as f32) * 16.0 - 8.0,
    }
}

/// `n` input records from `seed`.
pub fn generate(n: usize, seed: u64) -> Vec<Input> {
    let mut rng = SplitMix64::new(seed);
    (0..n)
        .map(|_| {
            let mut v = || value(&mut rng);
            Input {
                reference: ReferenceState {
                    pose: Pose {
                        x: v(),
                        y: v(),
                        theta: v(),
                    },
                    v: v(),
                    omega: v(),
                    v_dot: 0.0,
                    omega_dot: 0.0,
                },
                pose: Pose {
                    x: v(),
                    y: v(),
                    theta: v(),
                },
                w: Wheels::new(v(), v()),
                counts: Wheels::splat(0),
            }
        })
        .collect()
}

/// Every value of a record, in wire order.
#[cfg(test)]
fn values(x: &Input) -> [f32; 10] {
    let r = &x.reference;
    [
        r.pose.x,
        r.pose.y,
        r.pose.theta,
        r.v,
        r.omega,
        x.pose.x,
        x.pose.y,
        x.pose.theta,
        x.w.right,
        x.w.left,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_matches_published_vector() {
        // First outputs for seed 20250930, as listed in the project's scenario spec.
        let mut r = SplitMix64::new(20_250_930);
        assert_eq!(r.next_u64(), 0xfe04_c17d_365f_2adf);
        assert_eq!(r.next_u64(), 0xcb07_fb34_70ac_7fc0);
    }

    #[test]
    fn inputs_are_finite_and_cover_the_corners() {
        let xs = generate(20_000, 1);
        let all: Vec<f32> = xs.iter().flat_map(values).collect();
        assert!(all.iter().all(|v| v.is_finite()));
        assert!(all.iter().any(|v| v.is_subnormal()));
        assert!(all.iter().any(|v| *v == 0.0 && v.is_sign_negative()));
        assert!(all.iter().any(|v| v.abs() > 1.0e30));
    }
}
