//! Spec §6 on the reference scenario (both presets, all controllers, the full 40 s).
//!
//! One claim is known to fail on `paper-figures` (`pid_fwd` deviates far more than
//! "of the order of 0.1 m": a limit cycle, not a steady offset; docs/results.md). The
//! test pins that state: if the claim starts to hold, or another one fails, it fails.

use ndo_smc_sil::controller::Controller;
use ndo_smc_sil::verdict::{Verdict, claims};
use ndo_smc_tests::reference_metrics;

/// (preset, claim id) pairs that fail on the reference run, as reported in docs/results.md
/// and listed in the reference scenario's `known_deviations`.
const KNOWN_FAILURES: [(&str, &str); 1] =
    [("paper-figures", "pid_fwd_steady_deviation_order_0_1m")];

#[test]
fn the_reference_scenario_lists_exactly_the_documented_deviations() {
    let listed: Vec<(String, String)> = ndo_smc_sil::scenario::Scenario::reference()
        .unwrap()
        .known_deviations
        .into_iter()
        // Fault cases and soak checks have their own list (tests/tests/faults.rs).
        .filter(|k| !k.claim.starts_with("fault.") && !k.claim.starts_with("soak."))
        .map(|k| (k.preset, k.claim))
        .collect();
    let want: Vec<(String, String)> = KNOWN_FAILURES
        .iter()
        .map(|(p, c)| ((*p).to_owned(), (*c).to_owned()))
        .collect();
    assert_eq!(listed, want);
}

#[test]
fn every_claim_of_spec_6_is_evaluated_and_holds_except_the_documented_one() {
    let metrics = reference_metrics();
    assert_eq!(
        metrics.keys().map(String::as_str).collect::<Vec<_>>(),
        ["paper-figures", "paper-table"]
    );
    for (preset, m) in metrics {
        assert_eq!(m.len(), Controller::ALL.len());
        let results = claims::evaluate(preset, m);
        assert_eq!(results.len(), 10);
        for c in &results {
            let known = KNOWN_FAILURES.contains(&(preset.as_str(), c.id.as_str()));
            let want = if known {
                Verdict::Fails
            } else {
                Verdict::Holds
            };
            assert_eq!(c.verdict, want, "{preset}: {} — {}", c.statement, c.detail);
        }
    }
}

#[test]
fn the_headline_numbers_are_in_the_spec_bands() {
    // Direct checks of the spec's numbers, independent of claims.rs' wording.
    for (preset, m) in reference_metrics() {
        let smc = &m[&Controller::Smc];
        let ndo = &m[&Controller::SmcNdo];
        assert!(ndo.dev_rms < smc.dev_rms / 10.0, "{preset}");
        assert!(ndo.dev_max < 1e-3, "{preset}: {}", ndo.dev_max);
        assert!(smc.dev_max < 20e-3, "{preset}: {}", smc.dev_max);
        assert!(
            ndo.t_conv.is_some_and(|t| t < 1.0),
            "{preset}: {:?}",
            ndo.t_conv
        );
        assert!(
            smc.t_conv.is_none_or(|t| t > 3.0),
            "{preset}: {:?}",
            smc.t_conv
        );
        let ndo_rms = ndo.ndo_rms.expect("observer controller");
        assert!(
            ndo_rms < 0.2 * ndo.d_rms,
            "{preset}: {ndo_rms} vs {}",
            ndo.d_rms
        );
        assert!(
            (40.0..=70.0).contains(&ndo.d_peak),
            "{preset}: {}",
            ndo.d_peak
        );
        assert!(ndo.hf_u < smc.hf_u, "{preset}");
        for c in [Controller::Pid, Controller::Smc, Controller::SmcNdo] {
            assert_eq!(m[&c].sat_frac, 0.0, "{preset}/{c}");
        }
        // Controllers without an observer report no ndo_rms.
        assert!(smc.ndo_rms.is_none() && m[&Controller::Pid].ndo_rms.is_none());
    }
}
