//! The estimators on a simulated wheel pair: counts from the floor of the true angle.

use super::*;
use crate::RobotParams;
use core::f64::consts::TAU;

const TS: f32 = 1.0e-3;

fn model() -> NominalModel {
    NominalModel::new(&RobotParams::paper_figures()).unwrap()
}

fn estimator(kind: EstimatorKind, bandwidth: f32, counts_per_rev: u32) -> SpeedEstimator<f32> {
    let params = EstimatorParams {
        kind,
        bandwidth,
        counts_per_rev,
        timer_hz: DEFAULT_TIMER_HZ,
    };
    SpeedEstimator::new(&model(), &params, TS).unwrap()
}

/// The counter reading of a wheel at angle `theta` [rad] (u32, wrapping like a timer).
fn count(theta: f64, counts_per_rev: u32) -> u32 {
    let c = libm::floor(theta * f64::from(counts_per_rev) / TAU) as i64;
    c as u32
}

/// Runs `est` on both wheels at angles `theta(k)` [rad] with zero torque; returns the
/// (true speed, estimate) pairs of the right wheel, from the finite difference of θ.
fn run(
    est: &SpeedEstimator<f32>,
    counts_per_rev: u32,
    steps: usize,
    theta: impl Fn(f64) -> f64,
) -> std::vec::Vec<(f64, f64)> {
    let t = |k: usize| k as f64 * f64::from(TS);
    let c = |k: usize| Wheels::splat(count(theta(t(k)), counts_per_rev));
    let mut state = est.reset(c(0));
    (1..steps)
        .map(|k| {
            let e = est.step(&mut state, c(k), Wheels::splat(0.0));
            let h = 1e-6;
            let w = (theta(t(k) + h) - theta(t(k) - h)) / (2.0 * h);
            (w, f64::from(e.w.right))
        })
        .collect()
}

fn rms_error(pairs: &[(f64, f64)]) -> f64 {
    let n = pairs.len() as f64;
    libm::sqrt(pairs.iter().map(|(w, e)| (w - e) * (w - e)).sum::<f64>() / n)
}

extern crate std;

#[test]
fn the_difference_is_the_count_change_over_the_period() {
    let est = estimator(EstimatorKind::Difference, 0.0, 4096);
    let mut state = est.reset(Wheels::new(10u16, 65_530));
    let e = est.step(&mut state, Wheels::new(13u16, 4), Wheels::splat(0.0));
    let q = TAU / 4096.0 / 1e-3;
    assert_eq!(e.counts_moved, Wheels::new(3, 10));
    assert!((f64::from(e.w.right) - 3.0 * q).abs() < 1e-3 * q);
    assert!((f64::from(e.w.left) - 10.0 * q).abs() < 1e-3 * q);
}

#[test]
fn tracking_estimators_beat_the_difference_at_constant_speed() {
    let theta = |t: f64| 3.3 * t;
    let q = TAU / 4096.0 / 1e-3;
    let diff = run(
        &estimator(EstimatorKind::Difference, 0.0, 4096),
        4096,
        3000,
        theta,
    );
    let d = rms_error(&diff[1000..]);
    assert!(d > 0.2 * q, "the difference flickers by a count: {d}");
    for kind in [EstimatorKind::Pll, EstimatorKind::Observer] {
        let pairs = run(&estimator(kind, 100.0, 4096), 4096, 3000, theta);
        let e = rms_error(&pairs[1000..]);
        assert!(
            e < 0.1 * d,
            "{kind:?}: {e} rad/s against the difference's {d}"
        );
    }
}

#[test]
fn a_count_flickering_at_standstill_leaves_the_estimate_at_rest() {
    for kind in [EstimatorKind::Pll, EstimatorKind::Observer] {
        let est = estimator(kind, 100.0, 4096);
        let mut state = est.reset(Wheels::splat(100u32));
        let mut worst = 0.0f32;
        for k in 0..4000u32 {
            // An edge the wheel rests on: the count toggles every period.
            let c = 100 + (k % 2);
            let e = est.step(&mut state, Wheels::splat(c), Wheels::splat(0.0));
            if k > 2000 {
                worst = worst.max(e.w.right.abs());
            }
        }
        assert!(
            f64::from(worst) < 1e-3,
            "{kind:?}: ŵ moves by {worst} rad/s on a flickering count"
        );
    }
}

#[test]
fn a_reversal_is_followed_in_both_directions() {
    // ±6 rad/s at 1 Hz: through zero twice a second.
    let theta = |t: f64| 6.0 / TAU * (1.0 - libm::cos(TAU * t));
    let pairs = run(
        &estimator(EstimatorKind::Observer, 100.0, 4096),
        4096,
        4000,
        theta,
    );
    let e = rms_error(&pairs[500..]);
    assert!(e < 0.2, "{e} rad/s");
    // The kinematic loop lags a changing speed (≈ 2·ẇ/ω₀ at its peak): bounded, not small.
    let pll = rms_error(
        &run(
            &estimator(EstimatorKind::Pll, 100.0, 4096),
            4096,
            4000,
            theta,
        )[500..],
    );
    assert!(pll < 1.0 && pll > e, "pll {pll} rad/s, observer {e} rad/s");
}

#[test]
fn a_wrapping_16_bit_counter_reads_like_an_unwrapped_32_bit_one() {
    let est = estimator(EstimatorKind::Observer, 100.0, 4096);
    let start = 65_500u32;
    let mut wide = est.reset(Wheels::splat(start));
    let mut narrow = est.reset(Wheels::splat(start as u16));
    for k in 0..500u32 {
        let c = start + 3 * k; // crosses 65 535 → 0 for the u16 counter
        let a = est.step(&mut wide, Wheels::splat(c), Wheels::splat(0.1));
        let b = est.step(&mut narrow, Wheels::splat(c as u16), Wheels::splat(0.1));
        assert_eq!(a, b, "period {k}");
    }
}

#[test]
fn under_a_load_the_observer_has_no_lag_the_pll_has() {
    // A wheel pair driven by a torque through the nominal model, a load step at 1 s.
    let m = model();
    let inv = m.inertia_inv_f64();
    let b = f64::from(m.params().viscous_friction);
    let cpr = 4096;
    let mut errors = [0.0f64; 2];
    for (i, kind) in [EstimatorKind::Pll, EstimatorKind::Observer]
        .into_iter()
        .enumerate()
    {
        let est = estimator(kind, 100.0, cpr);
        let (mut w, mut th) = ([0.0f64; 2], [0.0f64; 2]);
        let c = |th: [f64; 2]| Wheels::new(count(th[0], cpr), count(th[1], cpr));
        let mut state = est.reset(c(th));
        let mut sum = 0.0;
        let mut tau = [0.0f64; 2];
        for k in 0..2000 {
            let e = est.step(&mut state, c(th), Wheels::new(tau[0] as f32, tau[1] as f32));
            if k > 1300 {
                sum += (f64::from(e.w.right) - w[0]).powi(2);
            }
            // A constant drive torque, and from 1 s a load of −40 rad/s² on each wheel.
            tau = [1.0, 0.8];
            let d = if k >= 1000 { -40.0 } else { 0.0 };
            for _ in 0..10 {
                let h = f64::from(TS) / 10.0;
                let f = [tau[0] - b * w[0], tau[1] - b * w[1]];
                let a = [
                    inv[0][0] * f[0] + inv[0][1] * f[1] + d,
                    inv[1][0] * f[0] + inv[1][1] * f[1] + d,
                ];
                for j in 0..2 {
                    th[j] += h * w[j] + 0.5 * h * h * a[j];
                    w[j] += h * a[j];
                }
            }
        }
        errors[i] = libm::sqrt(sum / 699.0);
        // The observer reads the load as its disturbance; the PLL has none.
        let d = est.disturbance(&state);
        match kind {
            EstimatorKind::Observer => assert!(
                (d.right + 40.0).abs() < 4.0 && (d.left + 40.0).abs() < 4.0,
                "observer's d̂ {d:?} rad/s², load −40"
            ),
            _ => assert_eq!(d, Wheels::splat(0.0)),
        }
    }
    assert!(
        errors[1] < 0.5 * errors[0],
        "under the load: observer {} rad/s, pll {} rad/s",
        errors[1],
        errors[0]
    );
}

#[test]
fn bad_settings_are_refused_by_name() {
    let m = model();
    let p = |kind, bandwidth, counts_per_rev| EstimatorParams {
        kind,
        bandwidth,
        counts_per_rev,
        timer_hz: DEFAULT_TIMER_HZ,
    };
    let build = |p: EstimatorParams| SpeedEstimator::<f32>::new(&m, &p, TS);
    assert_eq!(
        build(p(EstimatorKind::Observer, 100.0, 0)),
        Err(ConfigError::NonPositive(Field::CountsPerRev))
    );
    assert_eq!(
        build(p(EstimatorKind::Pll, -1.0, 4096)),
        Err(ConfigError::NonPositive(Field::EstimatorBandwidth))
    );
    assert_eq!(
        build(p(EstimatorKind::Observer, f32::NAN, 4096)),
        Err(ConfigError::NonFinite(Field::EstimatorBandwidth))
    );
    assert_eq!(
        build(p(EstimatorKind::Observer, 2500.0, 4096)),
        Err(ConfigError::Unstable(Field::EstimatorBandwidth))
    );
    // The difference has no bandwidth to check.
    assert!(build(p(EstimatorKind::Difference, f32::NAN, 4096)).is_ok());
}

/// A 32-bit counter can jump further in one period than Q16.16 holds: the step reads
/// at most 2¹⁵ − 1 counts forwards and 2¹⁵ backwards, in f32 as in Q16.16, and reports
/// the counts that really moved.
#[cfg(feature = "fixed-point")]
#[test]
fn a_jump_beyond_q16_16s_range_is_read_at_its_bound_in_both_scalars() {
    use crate::I16F16;
    let params = EstimatorParams {
        kind: EstimatorKind::Difference,
        bandwidth: 0.0,
        counts_per_rev: 4096,
        timer_hz: DEFAULT_TIMER_HZ,
    };
    let float = SpeedEstimator::<f32>::new(&model(), &params, TS).unwrap();
    let fixed = SpeedEstimator::<I16F16>::new(&model(), &params, TS).unwrap();
    let start = Wheels::new(5u32, 5);
    let jump = Wheels::new(5u32 + 40_000, 5u32.wrapping_sub(50_000));
    let (mut sf, mut sx) = (float.reset(start), fixed.reset(start));
    let a = float.step(&mut sf, jump, Wheels::splat(0.0));
    let b = fixed.step(&mut sx, jump, Wheels::splat(I16F16::ZERO));
    assert_eq!(a.counts_moved, Wheels::new(40_000, -50_000));
    assert_eq!(b.counts_moved, a.counts_moved);
    let q = float.count_speed();
    assert_eq!(a.w, Wheels::new(32_767.0 * q, -32_768.0 * q));
    let qx = fixed.count_speed();
    let bound = |n: i32| I16F16::from_num(n).saturating_mul(qx);
    assert_eq!(b.w, Wheels::new(bound(32_767), bound(-32_768)));
}

#[cfg(feature = "fixed-point")]
#[test]
fn q16_16_tracks_like_f32() {
    use crate::I16F16;
    let m = model();
    let params = EstimatorParams::recommended(4096, TS);
    let fixed = SpeedEstimator::<I16F16>::new(&m, &params, TS).unwrap();
    let float = SpeedEstimator::<f32>::new(&m, &params, TS).unwrap();
    let theta = |t: f64| 2.0 * t + 0.3 * libm::sin(5.0 * t);
    let c = |k: u32| Wheels::splat(count(theta(f64::from(k) * 1e-3), 4096) as u16);
    let (mut sf, mut sx) = (float.reset(c(0)), fixed.reset(c(0)));
    let mut worst = 0.0f32;
    for k in 1..3000 {
        let a = float.step(&mut sf, c(k), Wheels::splat(0.0));
        let b = fixed.step(&mut sx, c(k), Wheels::splat(I16F16::ZERO));
        if k > 500 {
            worst = worst.max((a.w.right - b.w.right.to_f32()).abs());
        }
    }
    assert!(worst < 0.05, "Q16.16 off f32 by {worst} rad/s");
}

#[test]
fn the_recommended_bandwidth_follows_the_resolution_within_its_bounds() {
    let bw = |cpr, ts| EstimatorParams::recommended(cpr, ts).bandwidth;
    assert!((bw(4096, TS) - 96.0).abs() < 1.0, "{}", bw(4096, TS));
    assert!(bw(1440, TS) < bw(4096, TS) && bw(4096, TS) < bw(16_384, TS));
    assert_eq!(bw(163_840, 1e-4), MAX_RECOMMENDED_BANDWIDTH);
    assert!(
        (bw(163_840, TS) - 500.0).abs() < 1e-3,
        "ω₀·T_s = ½ at 1 kHz"
    );
    assert_eq!(bw(16, TS), MIN_RECOMMENDED_BANDWIDTH);
    // A slow loop caps it at ω₀·T_s = ½, so the builder accepts it.
    assert!((bw(163_840, 0.01) - 50.0).abs() < 1e-4);
    let m = model();
    for (cpr, ts) in [(16, 0.1), (163_840, 0.01), (1440, 1e-4), (4096, TS)] {
        let p = EstimatorParams::recommended(cpr, ts);
        assert!(
            SpeedEstimator::<f32>::new(&m, &p, ts).is_ok(),
            "{cpr} at {ts} s"
        );
    }
}
