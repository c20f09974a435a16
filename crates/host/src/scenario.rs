//! A SIL scenario file as the board's parameters: `ndo-smc-ctl load my.toml` takes the
//! scenario's robot (the controller's nominal model) and its `[smc_ndo]` gains, the
//! same tables `ndo-smc-sil board-params` writes (`ndo_smc_sil::export::board`).

use std::path::Path;

use ndo_smc_sil::export::board::BoardParams;
use ndo_smc_sil::scenario::Scenario;

/// Whether a parsed TOML file is a scenario rather than a board parameter file: it has
/// the scenario's `presets` or `[robots.NAME]`, which no parameter group is called.
pub fn is_scenario(doc: &toml::Table) -> bool {
    doc.contains_key("presets") || doc.contains_key("robots")
}

/// The board tables (robot, gains, observer) of `file`'s robot `preset` (default the
/// scenario's first).
///
/// # Errors
/// The scenario's own error (file, field, line), or an unknown preset, as text.
pub fn board_tables(file: &Path, preset: Option<&str>) -> Result<toml::Table, String> {
    let scenario = Scenario::from_file(file).map_err(|e| e.to_string())?;
    let preset = match preset {
        Some(p) => p.to_owned(),
        None => scenario
            .presets
            .first()
            .cloned()
            .ok_or_else(|| "the scenario lists no presets (give --preset NAME)".to_owned())?,
    };
    let params = BoardParams::of(&scenario, &preset).map_err(|e| e.to_string())?;
    toml::Table::try_from(params).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::load;

    #[test]
    fn a_scenario_gives_its_robot_and_gains_as_the_board_file_does() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("bot.toml");
        std::fs::write(
            &file,
            "presets = [\"bot\"]\ncontrollers = [\"smc_ndo\"]\n\
             [robots.bot]\nmass = 12.0\nyaw_inertia = 0.12\nwheel_radius = 0.05\ntrack_width = 0.3\n\
             [smc_ndo]\nlambda = 30.0\nlaw = \"sign\"\n",
        )
        .unwrap();
        let doc: toml::Table = toml::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
        assert!(is_scenario(&doc));
        let tables = board_tables(&file, None).unwrap();
        let groups = load::groups(&tables).unwrap();
        assert_eq!(groups.len(), 3);
        assert_eq!(tables["robot"]["mass"].as_float(), Some(12.0));
        assert_eq!(tables["gains"]["lambda"].as_float(), Some(30.0));
        assert_eq!(tables["gains"]["law"].as_str(), Some("sign"));
        let e = board_tables(&file, Some("other")).unwrap_err();
        assert!(e.contains("--preset other"), "{e}");
        let board: toml::Table = toml::from_str("[gains]\nlambda = 1.0\n").unwrap();
        assert!(!is_scenario(&board));
    }
}
