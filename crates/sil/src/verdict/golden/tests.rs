//! Golden files: decimation, round trip, and diffs that point at the moved signal.

use super::*;
use crate::sim::trace::TraceRow;
use crate::test_util::{scratch_dir, synthetic};

fn run(observer: bool, bump_tau_l_from: Option<usize>) -> Trace {
    synthetic(1e-3, 6000, observer, |k, t| TraceRow {
        x: 4.0 - 0.01 * t,
        y: 2.0 + 0.8 * t,
        theta: 1.5 + 0.1 * t,
        w: [16.0 * t.min(1.0), 15.0 * t.min(1.0)],
        torque: [
            0.4 + 0.1 * (3.0 * t).sin(),
            0.3 + if bump_tau_l_from.is_some_and(|k0| k >= k0) {
                // A triangle peaking at 2e-3 N m at k = 2500, above the 1e-3 N m
                // tolerance for |k − 2500| < 495: kept step 2000 is at 0.99e-3, 2010 at 1.01e-3.
                2e-3 * (1.0 - (k as f64 - 2500.0).abs() / 990.0).max(0.0)
            } else {
                0.0
            },
        ],
        s: [0.01, -0.02],
        d: [30.0 * t.sin(), -20.0],
        d_hat: [29.0, -19.0],
        ..TraceRow::default()
    })
}

#[test]
fn keeps_every_10th_step_of_the_first_5_s() {
    let g = Golden::from_trace(&run(true, None));
    assert_eq!(g.steps.len(), 500);
    assert_eq!(g.steps[..3], [0, 10, 20]);
    assert_eq!(*g.steps.last().unwrap(), 4990);
    assert_eq!(g.values.len(), SIGNALS.len());
    assert!((g.t[1] - 0.01).abs() < 1e-15);
}

#[test]
fn csv_round_trips_bit_for_bit_including_missing_d_hat() {
    let dir = scratch_dir("golden-roundtrip");
    for observer in [true, false] {
        let tr = run(observer, None);
        let path = golden_path(
            &dir,
            "paper-figures",
            if observer { "smc_ndo" } else { "smc" },
        );
        bless(&path, &tr).unwrap();
        let back = read(&path).unwrap();
        let orig = Golden::from_trace(&tr);
        assert_eq!(back.steps, orig.steps);
        assert_eq!(back.t, orig.t);
        for (a, b) in back.values.iter().zip(&orig.values) {
            for (x, y) in a.iter().zip(b) {
                assert!(x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()));
            }
        }
        assert_eq!(back.values[11][0].is_nan(), !observer);
        assert!(check(&path, &tr).unwrap().is_clean());
    }
}

#[test]
fn diff_names_the_signal_its_first_step_and_peak() {
    let dir = scratch_dir("golden-diff");
    let path = golden_path(&dir, "p", "smc");
    bless(&path, &run(false, None)).unwrap();
    let diff = check(&path, &run(false, Some(1500))).unwrap();
    assert!(diff.structural.is_empty());
    assert_eq!(diff.signals.len(), 1, "{diff}");
    let d = &diff.signals[0];
    assert_eq!(d.signal, "tau_l_nm");
    // The first kept step beyond tolerance is 2010; the peak is at k = 2500.
    assert_eq!(d.first_step, 2010);
    assert!((d.first_t - 2.01).abs() < 1e-12);
    assert!((d.max_abs_diff - 2e-3).abs() < 1e-12);
    assert!((d.max_at_t - 2.5).abs() < 1e-12);
    let text = diff.to_string();
    assert!(
        text.contains("tau_l_nm moved from step 2010 (t = 2.010 s)"),
        "{text}"
    );
}

#[test]
fn nan_against_a_number_is_a_difference() {
    let golden = Golden::from_trace(&run(false, None));
    let observed = Golden::from_trace(&run(true, None));
    let diff = compare(&observed, &golden);
    let names: Vec<_> = diff.signals.iter().map(|d| d.signal).collect();
    assert_eq!(names, ["d_hat_r_rad_s2", "d_hat_l_rad_s2"]);
    assert_eq!(diff.signals[0].max_abs_diff, f64::INFINITY);
}

#[test]
fn shorter_run_is_a_structural_difference() {
    let golden = Golden::from_trace(&run(false, None));
    let short = Golden::from_trace(&synthetic(1e-3, 3000, false, |_, _| TraceRow::default()));
    let diff = compare(&short, &golden);
    assert_eq!(diff.structural.len(), 1);
    assert!(!diff.is_clean());
}

#[test]
fn missing_and_malformed_files_get_typed_errors() {
    let dir = scratch_dir("golden-errors");
    let missing = dir.join("none.csv");
    assert!(matches!(read(&missing), Err(GoldenError::Missing(p)) if p == missing));

    let bad = dir.join("bad.csv");
    let mut text =
        String::from_utf8(Golden::from_trace(&run(true, None)).to_csv_bytes().unwrap()).unwrap();
    text = text.replacen("\n10,", "\n10,zz", 1);
    std::fs::write(&bad, text).unwrap();
    let e = read(&bad).unwrap_err();
    match &e {
        GoldenError::Parse { line, message, .. } => {
            assert_eq!(*line, 3);
            assert!(message.contains("t_s"), "{message}");
        }
        other => panic!("unexpected {other}"),
    }

    std::fs::write(&bad, "k,t_s,x_m\n0,0,4\n").unwrap();
    assert!(matches!(
        read(&bad),
        Err(GoldenError::Parse { line: 1, .. })
    ));
}

#[test]
fn golden_files_are_named_by_preset_and_controller() {
    let p = golden_path(&default_golden_dir(), "paper-table", "smc_ndo_fixed");
    assert!(
        p.ends_with("crates/sil/golden/paper-table-smc_ndo_fixed.csv"),
        "{}",
        p.display()
    );
}
