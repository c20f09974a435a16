//! The agreement measures on hand-made traces with known differences.

use super::*;
use crate::sim::trace::TraceRow;
use crate::test_util::synthetic;

fn base(k: usize, t: f64) -> TraceRow {
    TraceRow {
        x: 4.0 + t,
        y: 2.0,
        torque: [0.5, -0.25 + 1e-3 * k as f64],
        d: [1.0, -1.0],
        ..TraceRow::default()
    }
}

#[test]
fn fixed_vs_f32_measures_position_and_torque_differences() {
    let a = synthetic(1e-3, 100, true, base);
    // 3-4-5: (3e-5, 4e-5) m offset is 5e-5 m; one wheel off by 0.01 N m on every step:
    // RMS over (k, wheel) pairs = sqrt(0.01²/2).
    let b = synthetic(1e-3, 100, true, |k, t| {
        let mut r = base(k, t);
        r.x += 3e-5;
        r.y += 4e-5;
        r.torque[1] += 0.01;
        r
    });
    let agr = fixed_vs_f32(&a, &b, 1.0e-4, 1.05e-4, false);
    assert!((agr.max_position_diff - 5e-5).abs() < 1e-12);
    assert!((agr.torque_rms_diff - 0.01 / 2f64.sqrt()).abs() < 1e-12);
    assert!((agr.dev_rms_rel_diff() - 0.05).abs() < 1e-9);
    assert!(agr.passed(), "{}", agr.detail());
}

#[test]
fn fixed_vs_f32_fails_on_each_bound() {
    let a = synthetic(1e-3, 10, true, base);
    let far = synthetic(1e-3, 10, true, |k, t| TraceRow {
        x: 4.0 + t + 2e-4,
        ..base(k, t)
    });
    assert!(!fixed_vs_f32(&a, &far, 1.0, 1.0, false).passed());
    let loud = synthetic(1e-3, 10, true, |k, t| {
        let mut r = base(k, t);
        r.torque = [r.torque[0] + 0.03, r.torque[1] - 0.03];
        r
    });
    assert!(!fixed_vs_f32(&a, &loud, 1.0, 1.0, false).passed());
    assert!(!fixed_vs_f32(&a, &a, 1.0, 1.11, false).passed());
    assert!(fixed_vs_f32(&a, &a, 1.0, 1.09, false).passed());
    assert!(!fixed_vs_f32(&a, &a, 1.0, f64::NAN, false).passed());
    // On counts the torque is not bounded, the position within a millimetre is.
    assert!(fixed_vs_f32(&a, &loud, 1.0, 1.0, true).passed());
    assert!(fixed_vs_f32(&a, &far, 1.0, 1.0, true).passed());
    let farther = synthetic(1e-3, 10, true, |k, t| TraceRow {
        x: 4.0 + t + 2e-3,
        ..base(k, t)
    });
    assert!(!fixed_vs_f32(&a, &farther, 1.0, 1.0, true).passed());
    assert!(!fixed_vs_f32(&a, &a, 1.0, 1.11, true).passed());
}

#[test]
fn first_difference_names_the_signal_and_step() {
    let a = synthetic(1e-3, 20, true, base);
    assert_eq!(first_difference(&a, &a.clone()), None);
    let mut b = a.clone();
    b.d[7][1] = f64::from_bits(b.d[7][1].to_bits() ^ 1);
    assert_eq!(first_difference(&a, &b).as_deref(), Some("d at k = 7"));
    let mut c = a.clone();
    c.x[3] = -0.0 + c.x[3] * (1.0 + f64::EPSILON);
    assert_eq!(first_difference(&a, &c).as_deref(), Some("x at k = 3"));
    let short = synthetic(1e-3, 19, true, base);
    assert_eq!(
        first_difference(&a, &short).as_deref(),
        Some("length 20 vs 19")
    );
    // Signed zero differs in bits though == holds.
    let z = synthetic(1e-3, 2, false, |_, _| TraceRow::default());
    let mut nz = z.clone();
    nz.s[1][0] = -0.0;
    assert_eq!(first_difference(&z, &nz).as_deref(), Some("s at k = 1"));
}
