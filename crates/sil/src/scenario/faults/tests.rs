//! `[[faults]]` entries: timing in periods, and every rule rejected with path and line.

use super::*;
use crate::scenario::Scenario;

fn spec(kind: FaultKind) -> FaultSpec {
    FaultSpec {
        name: "x".into(),
        kind,
        start_s: 15.0,
        duration_s: None,
        wheel: None,
        magnitude: None,
        recovery_s: 1.0,
        seed: None,
    }
}

#[test]
fn timing_in_periods_per_kind() {
    let t = |f: FaultSpec| f.timing(1e-3);
    let f = FaultSpec {
        duration_s: Some(0.05),
        ..spec(FaultKind::EncoderFreeze)
    };
    assert_eq!(
        t(f),
        FaultTiming {
            start_k: 15_000,
            end_k: 15_050,
            to_the_end: false
        }
    );
    // A glitch and a default overrun last one period.
    assert_eq!(t(spec(FaultKind::EncoderGlitch)).end_k, 15_001);
    assert_eq!(t(spec(FaultKind::Overrun)).end_k, 15_001);
    // A brown-out without duration lasts to the end; recovery counts from its onset.
    let b = t(spec(FaultKind::TorqueLimit));
    assert!(b.to_the_end && b.end_k == 15_000);
    // The noise ramp ends at the top of the ramp and the noise stays on.
    let n = t(FaultSpec {
        duration_s: Some(10.0),
        ..spec(FaultKind::NoiseRamp)
    });
    assert!(n.to_the_end && n.end_k == 25_000);
}

#[test]
fn reference_cases_are_valid_and_named_uniquely() {
    let cases = reference_cases();
    assert_eq!(cases.len(), 10);
    validate_all(&cases, 40.0, 1e-3).unwrap();
    let mut twice = cases.clone();
    twice.push(cases[0].clone());
    let e = validate_all(&twice, 40.0, 1e-3).unwrap_err();
    assert_eq!(e.path, "faults[10].name");
}

fn err(entry: &str) -> String {
    let src = format!(
        "presets = [\"paper-figures\"]\n[[faults]]\nname = \"f\"\nrecovery_s = 1.0\n{entry}"
    );
    Scenario::from_toml_str(&src).unwrap_err().to_string()
}

#[test]
fn bad_entries_name_the_field_and_line() {
    let cases = [
        (
            "kind = \"encoder_freeze\"\nstart_s = 15.0\n",
            "faults[0].duration_s (line 2): required for encoder_freeze",
        ),
        (
            "kind = \"encoder_glitch\"\nstart_s = 15.0\nduration_s = 0.1\nmagnitude = 5.0\n",
            "faults[0].duration_s (line 7): not used by encoder_glitch (one period)",
        ),
        (
            "kind = \"encoder_zero\"\nstart_s = 15.0\nduration_s = 0.05\nmagnitude = 1.0\n",
            "faults[0].magnitude (line 8): not used by encoder_zero",
        ),
        (
            "kind = \"torque_limit\"\nstart_s = 15.0\n",
            "faults[0].magnitude (line 2): required for torque_limit",
        ),
        (
            "kind = \"torque_limit\"\nstart_s = 15.0\nmagnitude = -0.5\n",
            "faults[0].magnitude (line 7): must be a finite number > 0",
        ),
        (
            "kind = \"payload\"\nstart_s = 15.0\nmagnitude = 1.5\nwheel = \"left\"\n",
            "faults[0].wheel (line 8): not used by payload (it acts on the whole robot)",
        ),
        (
            "kind = \"overrun\"\nstart_s = 0.0\n",
            "faults[0].start_s (line 6): must be a finite time >= one period (0.001 s)",
        ),
        (
            "kind = \"overrun\"\nstart_s = 39.8\n",
            "faults[0].recovery_s (line 4): the fault ends at 39.801 s; + recovery_s = 40.801 s \
             is past the run's end (40 s)",
        ),
        // Found by fuzzing: a start or length this far out overflowed the period count.
        (
            "kind = \"overrun\"\nstart_s = 1e300\n",
            "faults[0].start_s (line 6): is after the run's end (40 s)",
        ),
        (
            "kind = \"encoder_zero\"\nstart_s = 15.0\nduration_s = 1e300\n",
            "faults[0].duration_s (line 7): is longer than the run (40 s)",
        ),
        (
            "kind = \"overrun\"\nstart_s = 15.0\nseed = 3\n",
            "faults[0].seed (line 7): only used by noise_ramp, not overrun",
        ),
    ];
    for (entry, want) in cases {
        assert_eq!(err(entry), want, "{entry}");
    }
    // Parse errors come from serde with path and line too.
    let e = err("kind = \"meteor\"\nstart_s = 15.0\n");
    assert!(
        e.starts_with("faults[0].kind (line 5): unknown variant `meteor`"),
        "{e}"
    );
    let e = err("kind = \"overrun\"\nstart_s = 15.0\nwheel = \"middle\"\n");
    assert!(
        e.starts_with("faults[0].wheel (line 7): unknown variant `middle`"),
        "{e}"
    );
}

#[test]
fn a_user_scenario_without_faults_has_none() {
    let s = Scenario::from_toml_str("presets = [\"paper-figures\"]\n").unwrap();
    assert!(s.faults.is_empty());
    assert_eq!(Scenario::reference().unwrap().faults, reference_cases());
}
