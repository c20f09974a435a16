//! Study machinery on functions with known answers.

use super::*;

fn metrics(dev_rms: f64) -> Metrics {
    Metrics {
        dev_rms,
        ..crate::test_util::zero_metrics()
    }
}

#[test]
fn bisection_finds_the_smallest_gain_to_one_percent() {
    // dev_rms = 1/(1 + K): ≤ 0.1 exactly from K = 9.
    let (k, m, n) = smallest_gain(|k| Ok(metrics(1.0 / (1.0 + f64::from(k)))), 0.1, 200.0).unwrap();
    let k = k.unwrap();
    assert!((9.0..=9.0 * 1.011).contains(&k), "{k}");
    assert!(m.dev_rms <= 0.1);
    assert!(n > 5 && n < 30, "{n}");
}

#[test]
fn bisection_edge_cases() {
    let (k, _, n) = smallest_gain(|_| Ok(metrics(0.01)), 0.1, 200.0).unwrap();
    assert_eq!((k, n), (Some(0.0), 1));
    let (k, m, n) = smallest_gain(|_| Ok(metrics(1.0)), 0.1, 200.0).unwrap();
    assert_eq!((k, m.dev_rms, n), (None, 1.0, 2));
    let (k, _, _) = smallest_gain(|_| Ok(metrics(f64::NAN)), 0.1, 200.0).unwrap();
    assert_eq!(k, None, "NaN never reaches the target");
}

#[test]
fn quantiles_by_nearest_rank() {
    let v: Vec<f64> = (1..=20).rev().map(f64::from).collect();
    assert_eq!(quantile(&v, 0.95), 19.0);
    assert_eq!(quantile(&v, 0.5), 10.5);
    assert_eq!(quantile(&v, 1.0), 20.0);
    assert_eq!(quantile(&[3.0, 1.0, 2.0], 0.5), 2.0);
    assert!(quantile(&[], 0.5).is_nan());
}

#[test]
fn sweep_draws_are_deterministic_and_in_range() {
    let s = crate::scenario::SweepSection::default();
    let a = sweep_draws(&s, 500);
    assert_eq!(a, sweep_draws(&s, 500));
    assert_eq!(a[..10], sweep_draws(&s, 10)[..]);
    for d in &a {
        assert!((0.8..=1.3).contains(&d.mass_factor));
        assert!((0.8..=1.3).contains(&d.inertia_factor));
        assert!((0.0..=0.01).contains(&d.noise_std_dev));
        assert_ne!(d.terrain_seed, d.sensor_seed);
    }
    // Uniform draws cover the range: some below 0.85 and some above 1.25.
    assert!(a.iter().any(|d| d.mass_factor < 0.85) && a.iter().any(|d| d.mass_factor > 1.25));
    let seeds: std::collections::BTreeSet<u64> = a.iter().map(|d| d.terrain_seed).collect();
    assert_eq!(seeds.len(), 500);
}

#[test]
fn a_range_of_draws_is_that_slice_of_the_whole_sequence() {
    let s = crate::scenario::SweepSection::default();
    let all = sweep_draws(&s, 50);
    for range in [0..0, 0..7, 7..8, 13..50, 49..50] {
        assert_eq!(
            sweep_draws_in(&s, range.clone()),
            all[range.clone()],
            "{range:?}"
        );
    }
}
