//! The gains to evaluate from a file: a `gains.toml` as `ndo-smc-sil tune` writes it,
//! read as the scenario reads its own gains (a scenario file with one table), and held
//! to setting that one controller's table only.

use crate::controller::Controller;
use crate::scenario::{LawConfig, Scenario, ScenarioError};
use std::path::Path;

/// The gains of `controller` in the gains file `file`.
///
/// The file is parsed and checked as a scenario ([`Scenario::from_file`]: an unknown key
/// or a value out of range is named with its line); then it must set the table
/// `[controller]` and nothing else, since any other value would be left unused.
///
/// # Errors
/// A file that cannot be read or parsed, an unknown or invalid key, a key other than
/// `[controller]`, or no `[controller]` table (gains of another controller).
pub fn from_file(file: &Path, controller: Controller) -> Result<LawConfig, ScenarioError> {
    let scenario = Scenario::from_file(file)?;
    let source = std::fs::read_to_string(file).map_err(|e| ScenarioError {
        file: Some(file.to_path_buf()),
        ..ScenarioError::new("", format!("cannot read: {e}"))
    })?;
    // Parsed already by `from_file`: this only lists the top-level keys.
    let table: toml::Table = toml::from_str(&source).map_err(|e| ScenarioError {
        file: Some(file.to_path_buf()),
        ..ScenarioError::new("", e.message().to_string())
    })?;
    let wanted = controller.name();
    if !table.contains_key(wanted) {
        let e = ScenarioError {
            file: Some(file.to_path_buf()),
            ..ScenarioError::new(
                wanted,
                format!("the gains file has no [{wanted}] table (gains of another controller?)"),
            )
        };
        return Err(e);
    }
    if let Some(other) = table.keys().find(|k| k.as_str() != wanted) {
        let e = ScenarioError::new(
            other.as_str(),
            format!(
                "a gains file for {wanted} sets only its [{wanted}] table; `{other}` would be left unused"
            ),
        );
        return Err(scenario.locate(e));
    }
    Ok(scenario.law_config(controller))
}
