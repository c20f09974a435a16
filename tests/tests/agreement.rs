//! The agreement checks (docs/sil.md, *Agreement checks*) on the reference scenario: f32 vs Q16.16, parallel vs
//! sequential scheduling, and the committed golden traces.

use ndo_smc_sil::controller::Controller;
use ndo_smc_sil::verdict::agreement::{
    self, MAX_DEV_RMS_REL_DIFF, MAX_POSITION_DIFF_M, MAX_TORQUE_RMS_DIFF_NM,
};
use ndo_smc_sil::verdict::golden;
use ndo_smc_tests::{reference_metrics, reference_plan, reference_runs};

#[test]
fn fixed_point_closed_loop_agrees_with_f32() {
    for run in reference_runs() {
        let m = &reference_metrics()[&run.preset];
        let agr = agreement::fixed_vs_f32(
            &run.traces[&Controller::SmcNdo],
            &run.traces[&Controller::SmcNdoFixed],
            m[&Controller::SmcNdo].dev_rms,
            m[&Controller::SmcNdoFixed].dev_rms,
            false,
        );
        assert!(
            agr.max_position_diff <= MAX_POSITION_DIFF_M,
            "{}: {}",
            run.preset,
            agr.detail()
        );
        assert!(
            agr.torque_rms_diff <= MAX_TORQUE_RMS_DIFF_NM,
            "{}: {}",
            run.preset,
            agr.detail()
        );
        assert!(
            agr.dev_rms_rel_diff() <= MAX_DEV_RMS_REL_DIFF,
            "{}: {}",
            run.preset,
            agr.detail()
        );
        // The two builds are different arithmetic: they must not be bit-identical.
        assert!(
            agreement::first_difference(
                &run.traces[&Controller::SmcNdo],
                &run.traces[&Controller::SmcNdoFixed]
            )
            .is_some()
        );
    }
}

#[test]
fn parallel_runs_are_bit_identical_to_sequential_runs() {
    let sequential = reference_plan().run_sequential().expect("valid setup");
    for (p, s) in reference_runs().iter().zip(&sequential) {
        assert_eq!(p.preset, s.preset);
        assert_eq!(p.traces.len(), s.traces.len());
        for (c, t) in &p.traces {
            assert_eq!(
                agreement::first_difference(t, &s.traces[c]),
                None,
                "{}/{c}",
                p.preset
            );
        }
    }
}

#[test]
fn every_run_matches_its_committed_golden_trace() {
    let dir = golden::default_golden_dir();
    for run in reference_runs() {
        for (c, t) in &run.traces {
            let path = golden::golden_path(&dir, &run.preset, c.name());
            let diff = golden::check(&path, t).expect("golden file committed");
            assert!(diff.is_clean(), "{}/{c}:\n{diff}", run.preset);
        }
    }
}

#[test]
fn a_perturbed_run_is_caught_by_the_golden_diff() {
    // The check can fail: nudge one torque sample of a real run past its tolerance.
    let run = &reference_runs()[0];
    let mut t = run.traces[&Controller::SmcNdo].clone();
    t.torque[2500][1] += 2e-3;
    let path = golden::golden_path(&golden::default_golden_dir(), &run.preset, "smc_ndo");
    let diff = golden::check(&path, &t).expect("golden file committed");
    assert_eq!(diff.signals.len(), 1, "{diff}");
    assert_eq!(
        (diff.signals[0].signal, diff.signals[0].first_step),
        ("tau_l_nm", 2500)
    );
}
