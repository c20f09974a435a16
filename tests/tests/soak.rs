//! A five-minute soak (three windows of six laps, 94.248 s: the d̂ mean depends on the
//! terrain mix, so short windows hold whole laps; docs/sil.md) of the reference loop with white speed noise
//! σ = 0.005 rad/s: nothing non-finite, and every first-vs-last check of `soak` holds
//! for SMC-NDO and the PI baseline (the hour-long run is `cargo xtask sil --soak`).

use ndo_smc_sil::controller::Controller;
use ndo_smc_sil::plan::Plan;
use ndo_smc_sil::scenario::Scenario;
use ndo_smc_sil::scenario::SoakSection;
use ndo_smc_sil::verdict::soak::run_soak;

#[test]
fn a_five_minute_soak_is_stable() {
    let scenario = Scenario::reference().unwrap();
    let plan = Plan::new(&scenario, &["paper-figures".into()], &[]).unwrap();
    let section = SoakSection {
        duration_s: 282.744,
        window_s: 94.248,
        controllers: vec![Controller::SmcNdo, Controller::Pid],
        ..SoakSection::default()
    };
    let report = run_soak(&plan, &section).unwrap().unwrap();
    assert_eq!(report.preset, "paper-figures");
    assert_eq!(report.runs.len(), 2);
    for run in &report.runs {
        assert!(run.all_finite, "{}", run.controller);
        assert_eq!(run.windows.len(), 3);
        // The first window skips the 5 s start transient (spec §5's metrics window).
        assert_eq!(run.windows[0].samples, 94_248 - 5_000);
        assert!(run.windows[1..].iter().all(|w| w.samples == 94_248));
        for c in &run.checks {
            assert!(c.passed(), "{} {}: {}", run.controller, c.id, c.detail);
        }
    }
    let ndo = &report.runs[0];
    assert_eq!(ndo.controller, Controller::SmcNdo);
    assert_eq!(
        ndo.checks.len(),
        ndo_smc_sil::verdict::soak::CHECK_IDS.len()
    );
    // The observer tracks d: its error is a small fraction of d̂'s own size in every window.
    for w in &ndo.windows {
        assert!(w.ndo_error_rms < 0.2 * w.d_hat_rms[0], "{w:?}");
    }
    assert!(ndo_smc_sil::verdict::unexpected(&report.findings(), &[]).is_empty());
}
