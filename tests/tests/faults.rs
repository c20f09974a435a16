//! Faults in the loop (docs/sil.md, *Faults*) on a shorter horizon: 20 s on `paper-figures`, faults at
//! t = 8 s (payload at 10 s), the reference cases' kinds, magnitudes and recovery times.
//!
//! What must hold: no non-finite value and torque within limits for every controller and
//! case; SMC-NDO passes every case (the product claim; on the full 40 s reference run it
//! misses the permanent brown-out in the second pass through the very rough sector, a
//! known deviation that `--check` pins); and every fault visibly acts.

use ndo_smc_sil::controller::Controller;
use ndo_smc_sil::plan::Plan;
use ndo_smc_sil::scenario::FaultKind;
use ndo_smc_sil::scenario::Scenario;
use ndo_smc_sil::scenario::faults::reference_cases;
use ndo_smc_sil::verdict::faults::{FaultOutcome, run_faults};
use std::sync::OnceLock;

fn short_scenario() -> Scenario {
    let mut toml = String::from(
        "presets = [\"paper-figures\"]\ncontrollers = [\"pid\", \"smc\", \"smc_ndo\"]\n\
         [run]\nduration_s = 20.0\n",
    );
    for f in reference_cases() {
        let start = if f.kind == FaultKind::Payload {
            10.0
        } else {
            8.0
        };
        let mut case = f.clone();
        case.start_s = start;
        let entry = toml::to_string(&case).unwrap();
        toml.push_str(&format!("[[faults]]\n{entry}"));
    }
    Scenario::from_toml_str(&toml).unwrap()
}

fn outcomes() -> &'static [FaultOutcome] {
    static OUT: OnceLock<Vec<FaultOutcome>> = OnceLock::new();
    OUT.get_or_init(|| {
        let s = short_scenario();
        let plan = Plan::new(&s, &[], &[]).unwrap();
        run_faults(&plan, &s.fault_controllers).unwrap()
    })
}

fn of(case: &str, c: Controller) -> &'static FaultOutcome {
    outcomes()
        .iter()
        .find(|o| o.spec.name == case && o.controller == c)
        .unwrap()
}

#[test]
fn every_case_runs_for_every_fault_controller() {
    assert_eq!(outcomes().len(), reference_cases().len() * 3);
}

#[test]
fn no_controller_produces_a_non_finite_value_or_a_torque_beyond_its_limits() {
    for o in outcomes() {
        let s = &o.faulted;
        assert!(s.all_finite, "{} {}", o.spec.name, o.controller);
        assert!(
            s.torque_within_limits,
            "{} {}: {s:?}",
            o.spec.name, o.controller
        );
        assert!(s.peak_command_nm <= 3.0 && s.peak_applied_nm <= 3.0);
    }
}

#[test]
fn smc_ndo_recovers_from_every_fault() {
    for o in outcomes()
        .iter()
        .filter(|o| o.controller == Controller::SmcNdo)
    {
        assert!(o.passed(), "{}: {:?}", o.spec.name, o.faulted);
        // Without a fault SMC-NDO meets every criterion, so each pass is not a given.
        assert!(o.clean.passes(o.spec.recovery_s), "{}", o.spec.name);
    }
}

#[test]
fn the_brownout_clips_what_the_terrain_demands_and_the_controller_is_not_told() {
    for c in [Controller::Pid, Controller::Smc, Controller::SmcNdo] {
        let o = of("brownout", c);
        // The fault-free run commands more than the 1.5 N m the actuator now gives …
        assert!(o.clean.peak_command_nm > 1.5, "{c}: {:?}", o.clean);
        // … so the actuator clips and never passes more than 1.5 N m, while the
        // controller, not told, still commands up to its own 3 N m limit.
        assert!(
            o.faulted.clipped > 0 && o.faulted.peak_applied_nm <= 1.5,
            "{c}"
        );
        assert!(o.faulted.peak_command_nm > 1.5, "{c}");
    }
}

#[test]
fn every_fault_acts_on_the_run() {
    for c in [Controller::Pid, Controller::Smc, Controller::SmcNdo] {
        // Beyond the core's 500 rad/s plausibility limit: rejected, exactly once.
        assert_eq!(of("glitch_absurd", c).faulted.flagged_periods, 1, "{c}");
        assert_eq!(of("glitch_plausible", c).faulted.flagged_periods, 0, "{c}");
        assert_eq!(of("overrun", c).faulted.held_periods, 1, "{c}");
        // Reading 0 rad/s for 50 ms at ~16 rad/s makes every law push: larger deviation.
        let z = of("dropout_zero", c);
        assert!(z.faulted.peak_deviation_m > z.clean.peak_deviation_m, "{c}");
        for case in [
            "dropout_frozen",
            "glitch_plausible",
            "traction_loss",
            "payload",
            "noise_ramp",
            "brownout",
        ] {
            let o = of(case, c);
            assert_ne!(o.faulted, o.clean, "{case} {c} left no trace");
        }
    }
}

#[test]
fn the_reference_scenario_lists_exactly_the_documented_fault_and_soak_deviations() {
    let listed: Vec<(String, String)> = Scenario::reference()
        .unwrap()
        .known_deviations
        .into_iter()
        .filter(|k| k.claim.starts_with("fault.") || k.claim.starts_with("soak."))
        .map(|k| (k.preset, k.claim))
        .collect();
    let want = [
        ("paper-figures", "fault.brownout"),
        ("paper-figures", "soak.deviation_max"),
        ("paper-table", "soak.deviation_max"),
    ]
    .map(|(p, c)| (p.to_string(), c.to_string()));
    assert_eq!(listed, want);
}
