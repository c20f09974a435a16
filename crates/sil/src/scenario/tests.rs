//! Scenario loading: the shipped reference file is the spec's scenario, and bad files
//! are rejected with the field path and line before anything runs.

use super::*;

#[test]
fn shipped_reference_file_is_the_spec_scenario() {
    // Default is written from the spec independently of scenarios/paper.toml.
    assert_eq!(Scenario::reference().unwrap(), Scenario::default());
}
