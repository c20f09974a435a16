//! The scenario's `known_deviations`, checked against the finding ids the verdicts
//! declare, before anything runs.

use super::agreement;
use super::claims::claim_ids;
use super::soak::CHECK_IDS;
use super::{criteria, rejected};
use crate::scenario::{Scenario, ScenarioError};

/// Every finding id a run of `scenario` can produce, in report order.
pub fn finding_ids(scenario: &Scenario) -> Vec<String> {
    let mut ids = if scenario.paper_claims {
        claim_ids()
    } else {
        Vec::new()
    };
    ids.push(rejected::ID.to_string());
    ids.extend(
        scenario
            .criteria
            .iter()
            .enumerate()
            .map(|(i, c)| criteria::id(i, c)),
    );
    ids.extend(agreement::IDS.iter().map(|id| id.to_string()));
    ids.extend(scenario.faults.iter().map(|f| format!("fault.{}", f.name)));
    ids.push("soak.all_finite".to_string());
    ids.extend(CHECK_IDS.iter().map(|id| format!("soak.{id}")));
    ids
}

/// Checks every `known_deviations` entry: a preset the scenario runs, an id a run can
/// produce, and a reason. Errors name the entry's path (and line, through the scenario).
pub fn validate_known_deviations(scenario: &Scenario) -> Result<(), ScenarioError> {
    let ids = finding_ids(scenario);
    for (i, k) in scenario.known_deviations.iter().enumerate() {
        let err = |field: &str, message: String| {
            scenario.locate(ScenarioError::new(
                format!("known_deviations[{i}].{field}"),
                message,
            ))
        };
        if !scenario.presets.contains(&k.preset) {
            return Err(err(
                "preset",
                format!("`{}` is not one of `presets`", k.preset),
            ));
        }
        if !ids.contains(&k.claim) {
            return Err(err(
                "claim",
                format!("unknown finding `{}`: one of {}", k.claim, ids.join(", ")),
            ));
        }
        if k.reason.trim().is_empty() {
            return Err(err("reason", "must say why the finding fails".to_string()));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(src: &str) -> Result<(), ScenarioError> {
        validate_known_deviations(&Scenario::from_toml_str(src)?)
    }

    #[test]
    fn known_deviations_are_validated_and_default_to_none_in_a_file() {
        let s = Scenario::from_toml_str("presets = [\"paper-table\"]").unwrap();
        assert!(s.known_deviations.is_empty());

        let bad_claim = "paper_claims = true\n[[known_deviations]]\npreset = \"paper-figures\"\nclaim = \"nope\"\nreason = \"x\"\n";
        let e = check(bad_claim).unwrap_err();
        assert_eq!(e.path, "known_deviations[0].claim", "{e}");
        assert!(e.message.contains("smc_ndo_dev_max_below_1mm"), "{e}");
        assert!(e.message.contains("soak.deviation_max"), "{e}");
        assert_eq!(e.line, Some(4), "{e}");
        // Without the paper's claims, a claim id is no finding of the run.
        let e = check("[[known_deviations]]\npreset = \"paper-figures\"\nclaim = \"smc_dev_max_below_20mm\"\nreason = \"x\"\n").unwrap_err();
        assert!(e.message.contains("unknown finding"), "{e}");
        // Every fault case of the scenario is a finding id.
        let fault = "[[faults]]\nname = \"slip\"\nkind = \"traction_loss\"\nstart_s = 10.0\nduration_s = 1.0\nmagnitude = 0.5\nrecovery_s = 5.0\n[[known_deviations]]\npreset = \"paper-figures\"\nclaim = \"fault.slip\"\nreason = \"x\"\n";
        check(fault).unwrap();

        let bad_preset = "presets = [\"paper-table\"]\npaper_claims = true\n[[known_deviations]]\npreset = \"paper-figures\"\nclaim = \"smc_dev_max_below_20mm\"\nreason = \"x\"\n";
        let e = check(bad_preset).unwrap_err();
        assert_eq!(e.path, "known_deviations[0].preset", "{e}");

        let no_reason = "paper_claims = true\n[[known_deviations]]\npreset = \"paper-figures\"\nclaim = \"smc_dev_max_below_20mm\"\nreason = \" \"\n";
        let e = check(no_reason).unwrap_err();
        assert_eq!(e.path, "known_deviations[0].reason", "{e}");
    }
}
