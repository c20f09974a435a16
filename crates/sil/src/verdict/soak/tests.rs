//! Soak statistics and checks on hand-made windows; scenario validation of `[soak]`.

use super::*;
use crate::scenario::Scenario;
use crate::scenario::{KnownDeviation, SoakSection};

fn window(dev_rms: f64, dev_max: f64, d_hat_mean: f64, s_max: f64) -> WindowStats {
    WindowStats {
        dev_rms,
        dev_max,
        d_hat_mean: [d_hat_mean; 2],
        d_hat_rms: [10.0; 2],
        w_max: 16.0,
        d_hat_max: 60.0,
        s_max,
        torque_unsat_max: 3.0,
        e_theta_max: 1e-3,
        ..WindowStats::default()
    }
}

fn failing(first: &WindowStats, last: &WindowStats) -> Vec<String> {
    checks(first, last, true)
        .into_iter()
        .filter(|c| !c.passed())
        .map(|c| c.id.trim_start_matches("soak.").to_string())
        .collect()
}

#[test]
fn stable_windows_pass_every_check_and_the_ids_are_complete() {
    let a = window(5e-5, 4e-4, -7.6, 0.26);
    let b = window(5.5e-5, 5e-4, -7.0, 0.3);
    assert!(failing(&a, &b).is_empty());
    let ids: Vec<String> = checks(&a, &b, true)
        .into_iter()
        .map(|c| c.id.trim_start_matches("soak.").to_string())
        .collect();
    assert_eq!(ids, CHECK_IDS);
    // Without an observer the d̂ checks are left out.
    assert_eq!(checks(&a, &b, false).len(), CHECK_IDS.len() - 5);
}

#[test]
fn drift_and_growth_fail_the_check_they_belong_to() {
    let a = window(5e-5, 4e-4, -7.6, 0.26);
    // RMS up 25 % (> 1.2×) fails; down to 80 % is an improvement, not a failure.
    assert_eq!(
        failing(&a, &window(6.25e-5, 4e-4, -7.6, 0.26)),
        ["deviation_rms"]
    );
    assert!(failing(&a, &window(4e-5, 3e-4, -7.6, 0.26)).is_empty());
    // Max up 1.6×.
    assert_eq!(
        failing(&a, &window(5e-5, 6.4e-4, -7.6, 0.26)),
        ["deviation_max"]
    );
    // d̂ mean moved by 1.1 > 0.1 × 10 rad/s² on both wheels.
    assert_eq!(
        failing(&a, &window(5e-5, 4e-4, -6.5, 0.26)),
        ["d_hat_mean_right", "d_hat_mean_left"]
    );
    // |s| grew 2×: growth; shrinking is not growth.
    assert_eq!(
        failing(&a, &window(5e-5, 4e-4, -7.6, 0.52)),
        ["s_max_growth"]
    );
    assert!(failing(&a, &window(5e-5, 4e-4, -7.6, 0.1)).is_empty());
    // A NaN statistic fails.
    assert_eq!(
        failing(&a, &window(f64::NAN, 4e-4, -7.6, 0.26)),
        ["deviation_rms"]
    );
}

#[test]
fn window_sums_give_the_hand_computed_statistics() {
    let mut s = Sums::default();
    for (dev, d_hat) in [(3e-4, 2.0), (4e-4, -4.0)] {
        s.n += 1;
        s.dev2 += dev * dev;
        s.d_hat[0] += d_hat;
        s.d_hat2[0] += d_hat * d_hat;
        s.err2 += 1.0;
        s.sat += 1;
    }
    let w = s.finish();
    // RMS(3e-4, 4e-4) = sqrt(12.5e-8); mean(2, −4) = −1; RMS = sqrt(10).
    assert!((w.dev_rms - 12.5e-8f64.sqrt()).abs() < 1e-15);
    assert_eq!(w.d_hat_mean[0], -1.0);
    assert!((w.d_hat_rms[0] - 10f64.sqrt()).abs() < 1e-12);
    // Two periods, two wheels: err RMS sqrt(2/4), sat share 2/4.
    assert!((w.ndo_error_rms - 0.5f64.sqrt()).abs() < 1e-12);
    assert_eq!(w.sat_frac, 0.5);
}

#[test]
fn known_deviations_must_match_the_verdicts_both_ways() {
    let run = |passed: bool| SoakRun {
        controller: Controller::SmcNdo,
        windows: Vec::new(),
        all_finite: true,
        wall_s: 0.0,
        checks: vec![
            Finding::new("soak.deviation_max", "deviation max", passed)
                .on("p")
                .of(Controller::SmcNdo),
        ],
    };
    let report = |passed| SoakReport {
        preset: "p".into(),
        section: SoakSection::default(),
        period_s: 1e-3,
        runs: vec![run(passed)],
        wall_s: 0.0,
    };
    let listed = [KnownDeviation {
        preset: "p".into(),
        claim: "soak.deviation_max".into(),
        reason: "r".into(),
    }];
    let unexpected = |passed, known: &[KnownDeviation]| {
        crate::verdict::unexpected(&report(passed).findings(), known)
    };
    assert_eq!(unexpected(false, &[]).len(), 1);
    assert!(unexpected(false, &listed).is_empty());
    assert!(unexpected(true, &[]).is_empty());
    assert!(unexpected(true, &listed)[0].contains("now holds"));
    // The same failing check of a baseline is reported, not enforced.
    let mut baseline = report(false);
    baseline.runs[0].controller = Controller::Smc;
    assert!(crate::verdict::unexpected(&baseline.findings(), &[]).is_empty());
}

#[test]
fn bad_soak_tables_name_the_field_and_line() {
    let err = |t: &str| {
        Scenario::from_toml_str(&format!("presets = [\"paper-figures\"]\n[soak]\n{t}"))
            .unwrap_err()
            .to_string()
    };
    assert_eq!(
        err("duration_s = 1000.0\n"),
        "soak.duration_s (line 3): must be a whole number (>= 2) of soak.window_s = 600 s windows"
    );
    assert_eq!(
        err("window_s = 3.0\n"),
        "soak.window_s (line 3): must reach past the 5 s start transient by two periods"
    );
    assert_eq!(
        err("noise_std_dev = -1.0\n"),
        "soak.noise_std_dev (line 3): must be >= 0"
    );
    assert_eq!(
        err("controllers = [\"smc\", \"smc\"]\n"),
        "soak.controllers[1] (line 3): `smc` is listed twice"
    );
    assert!(
        err("controllers = [\"lqr\"]\n")
            .starts_with("soak.controllers[0] (line 3): unknown variant")
    );
}
